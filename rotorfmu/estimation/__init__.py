"""Wind estimation: drag calibration and the wind-UKF Monte Carlo study.

:func:`calibrate` flies a calibration trajectory and fits the drag model
(:func:`fit_drag`); :func:`run_study` runs seeded trials on dask;
:func:`wind_ukf_trial` is one trial of the paper's protocol, :class:`WindUkfTrial` the
study's trial function (a worker's share of trials flown as fleets on the native FMUs).
See README.md here.
"""

from .calibrate import CalibrationError, calibrate
from .fit import COEFFICIENTS, fit_drag
from .montecarlo import run_study
from .wind_batch import WindUkfTrial, wind_ukf_trials
from .wind_study import TrialFailed, wind_ukf_trial

__all__ = [
    "COEFFICIENTS",
    "CalibrationError",
    "TrialFailed",
    "WindUkfTrial",
    "calibrate",
    "fit_drag",
    "run_study",
    "wind_ukf_trial",
    "wind_ukf_trials",
]
