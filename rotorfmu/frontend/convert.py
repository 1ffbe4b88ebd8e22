"""Master results -> RotorPy's results dict: kept for its old import path; see :mod:`rotorfmu.systems.results`."""

from ..systems.results import rotorpy_results

__all__ = ["rotorpy_results"]
