"""``rotorpy.vehicles.crazyflie_params``: a re-export of :mod:`rotorfmu.parameters.crazyflie_params`."""

from ..parameters.crazyflie_params import quad_params

__all__ = ["quad_params"]
