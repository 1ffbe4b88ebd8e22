"""``rotorpy.wind.batched_wind``: RotorPy's ``BatchedWind`` (:mod:`rotorfmu.batch.wind`)."""

from ..batch.wind import BatchedWind

__all__ = ["BatchedWind"]
