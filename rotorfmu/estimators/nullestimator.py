"""``rotorpy.estimators.nullestimator``: the estimator that estimates nothing.

:class:`rotorfmu.estimators.NullEstimator`.
"""

from . import NullEstimator

__all__ = ["NullEstimator"]
