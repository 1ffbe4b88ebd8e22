"""Estimators for :class:`rotorfmu.Environment`.

Only the null estimator runs today: ``results['state_estimate']`` then holds empty
``filter_state`` and ``covariance`` arrays of shape (N, 0), as RotorPy's. An estimator
that runs in the simulation will be an FMU (a wind UKF is planned); the extension
point is :meth:`NullEstimator.fmu_component`: an estimator returns the component it
adds to the system (None for none) and the results it contributes.
"""

import numpy as np

from .errors import UserError


class NullEstimator:
    """The estimator that estimates nothing (RotorPy's default)."""

    component = None

    def fmu_component(self):
        """The FMU component this estimator adds to the system: None."""
        return None

    def state_estimate(self, n_points):
        """``{'filter_state': (N, 0), 'covariance': (N, 0)}``."""
        return {"filter_state": np.zeros((n_points, 0)), "covariance": np.zeros((n_points, 0))}


def resolve(estimator):
    """The estimator to use for ``estimator=`` (None or a null estimator), else a UserError."""
    if estimator is None or isinstance(estimator, NullEstimator):
        return estimator or NullEstimator()
    if type(estimator).__name__ == "NullEstimator":  # rotorpy.estimators.nullestimator.NullEstimator
        return NullEstimator()
    raise UserError(f"estimator={type(estimator).__name__}: rotorfmu runs only the null estimator so far "
                    "(estimator=None or rotorfmu.estimators.NullEstimator())")


__all__ = ["NullEstimator"]
