"""``rotorpy.sensors.external_mocap``: RotorPy's motion capture, :class:`rotorfmu.sensors.MotionCapture`."""

from . import MotionCapture

__all__ = ["MotionCapture"]
