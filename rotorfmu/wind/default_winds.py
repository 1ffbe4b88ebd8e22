"""``rotorpy.wind.default_winds``: RotorPy's still, steady, sinusoid and ladder winds (:mod:`rotorfmu.wind`)."""

from . import ConstantWind, LadderWind, NoWind, SinusoidWind

__all__ = ["NoWind", "ConstantWind", "SinusoidWind", "LadderWind"]
