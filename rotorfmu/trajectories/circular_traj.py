"""``rotorpy.trajectories.circular_traj``: RotorPy's circle, :class:`rotorfmu.trajectories.ThreeDCircularTraj`."""

from ..batch.trajectories import BatchedThreeDCircularTraj
from . import ThreeDCircularTraj

__all__ = ["ThreeDCircularTraj", "BatchedThreeDCircularTraj"]
