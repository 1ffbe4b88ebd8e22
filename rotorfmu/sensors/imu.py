"""``rotorpy.sensors.imu``: RotorPy's IMU, :class:`rotorfmu.sensors.Imu`."""

from . import Imu

__all__ = ["Imu"]
