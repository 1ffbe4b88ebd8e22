"""``rotorpy.trajectories.minsnap``: RotorPy's minimum-snap trajectory, :class:`rotorfmu.trajectories.MinSnap`."""

from . import MinSnap

__all__ = ["MinSnap"]
