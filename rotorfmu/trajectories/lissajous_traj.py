"""``rotorpy.trajectories.lissajous_traj``: RotorPy's Lissajous curve, :class:`rotorfmu.trajectories.TwoDLissajous`."""

from . import TwoDLissajous

__all__ = ["TwoDLissajous"]
