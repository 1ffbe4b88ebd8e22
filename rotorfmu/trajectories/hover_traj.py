"""``rotorpy.trajectories.hover_traj``: RotorPy's hovering trajectory, :class:`rotorfmu.trajectories.HoverTraj`."""

from ..batch.trajectories import BatchedHoverTraj
from . import HoverTraj

__all__ = ["HoverTraj", "BatchedHoverTraj"]
