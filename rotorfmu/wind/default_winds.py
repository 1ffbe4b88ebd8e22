"""``rotorpy.wind.default_winds``: RotorPy's still, steady, sinusoid and ladder winds (:mod:`rotorfmu.wind`)."""

from ..batch.wind import BatchedConstantWind, BatchedLadderWind, BatchedNoWind, BatchedSinusoidWind
from . import ConstantWind, LadderWind, NoWind, SinusoidWind

__all__ = [
    "NoWind",
    "ConstantWind",
    "SinusoidWind",
    "LadderWind",
    "BatchedNoWind",
    "BatchedConstantWind",
    "BatchedSinusoidWind",
    "BatchedLadderWind",
]
