"""``rotorpy.trajectories.hover_traj``: RotorPy's hovering trajectory, :class:`rotorfmu.trajectories.HoverTraj`."""

from . import HoverTraj

__all__ = ["HoverTraj"]
