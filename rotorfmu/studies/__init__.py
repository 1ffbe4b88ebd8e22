"""Studies: many independent runs of a system on dask, one table row per run.

:func:`run_trials` is the one engine (failures and dead workers recorded, the study
going on, a progress bar, Ctrl-C keeping the finished rows); :func:`sweep` varies
parameters of an SSP system over a grid or a Latin hypercube on it, and the wind-UKF
Monte Carlo study (:func:`rotorfmu.estimation.run_study`) is another of its users.
"""

from .engine import ProgressBar, StudyFailed, StudyInterrupted, connect, run_share, run_trials
from .parameter_sweep import metrics, sweep

__all__ = [
    "ProgressBar",
    "StudyFailed",
    "StudyInterrupted",
    "connect",
    "metrics",
    "run_share",
    "run_trials",
    "sweep",
]
