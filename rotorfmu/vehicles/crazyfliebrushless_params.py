"""``rotorpy.vehicles.crazyfliebrushless_params``: the brushless Crazyflie's ``quad_params``
(:mod:`.crazyflie_brushless_params`)."""

from .crazyflie_brushless_params import quad_params

__all__ = ["quad_params"]
