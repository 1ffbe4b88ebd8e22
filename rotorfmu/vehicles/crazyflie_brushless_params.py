"""``rotorpy.vehicles.crazyflie_brushless_params``: re-exports :mod:`rotorfmu.parameters.crazyflie_brushless_params`."""

from ..parameters.crazyflie_brushless_params import quad_params

__all__ = ["quad_params"]
