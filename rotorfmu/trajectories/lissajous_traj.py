"""``rotorpy.trajectories.lissajous_traj``: RotorPy's Lissajous curve, :class:`rotorfmu.trajectories.TwoDLissajous`."""

from ..batch.trajectories import BatchedTwoDLissajous
from . import TwoDLissajous

__all__ = ["TwoDLissajous", "BatchedTwoDLissajous"]
