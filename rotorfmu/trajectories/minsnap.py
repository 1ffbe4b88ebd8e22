"""``rotorpy.trajectories.minsnap``: RotorPy's minimum-snap trajectory, :class:`rotorfmu.trajectories.MinSnap`."""

from ..batch.trajectories import BatchedMinSnap
from . import MinSnap

__all__ = ["MinSnap", "BatchedMinSnap"]
