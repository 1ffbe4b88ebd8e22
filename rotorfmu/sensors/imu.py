"""``rotorpy.sensors.imu``: RotorPy's IMU, :class:`rotorfmu.sensors.Imu`."""

from ..batch.imu import BatchedImu
from . import Imu

__all__ = ["Imu", "BatchedImu"]
