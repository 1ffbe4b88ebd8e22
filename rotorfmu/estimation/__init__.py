"""Wind estimation: drag calibration and the wind-UKF Monte Carlo study."""

from .fit import COEFFICIENTS, fit_drag

__all__ = ["COEFFICIENTS", "fit_drag"]
