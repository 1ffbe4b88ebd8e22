"""``rotorpy.trajectories.circular_traj``: RotorPy's circle, :class:`rotorfmu.trajectories.ThreeDCircularTraj`."""

from . import ThreeDCircularTraj

__all__ = ["ThreeDCircularTraj"]
