"""``rotorpy.vehicles.multirotor``: a re-export of :mod:`rotorfmu.frontend.multirotor`."""

from ..frontend.multirotor import Multirotor, quat_dot

__all__ = ["Multirotor", "quat_dot"]
