"""``rotorpy.trajectories.batched_traj``: RotorPy's ``BatchedTrajectory`` (:mod:`rotorfmu.batch.trajectories`)."""

from ..batch.trajectories import BatchedTrajectory

__all__ = ["BatchedTrajectory"]
