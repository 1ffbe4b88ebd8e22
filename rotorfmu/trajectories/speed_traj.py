"""``rotorpy.trajectories.speed_traj``: RotorPy's velocity step, :class:`rotorfmu.trajectories.ConstantSpeed`."""

from . import ConstantSpeed

__all__ = ["ConstantSpeed"]
