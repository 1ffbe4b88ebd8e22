"""The book's trim as mavsim computes it: scipy's SLSQP on the chapter-5 cost, over the 13-element state.

Beard & McLain's companion simulator (mavsim_python's ``models/trim.py``, the cost as its
chapter-5 assignment asks it) minimises

    J(x, u) = | x_dot* - f(x, u) |^2   over the rows pd, u, v, w, the quaternion, p, q, r

(x_dot* = 0 but dpd/dt = -Va sin(gamma)) for the 13-element quaternion state x and the
inputs u, with the equality constraints |v| = Va, v = 0, |q| = 1, e1 = e3 = 0 (wings
level, heading north) and p = q = r = 0, from the state at rest in attitude and speed
(u = Va) and the inputs (0, 0, 0, 0.5); ``ftol`` 1e-10. Here f is our
:func:`rotorfmu.models.fixed_wing.derivatives` (quaternion scalar last, so mavsim's e1, e3
are our qx, qz).
"""

import math
import warnings

import numpy as np
from scipy.optimize import minimize

from rotorfmu.models import fixed_wing


def book_trim(p, Va=25.0, gamma=0.0):
    """(state, inputs) of SLSQP on the book's cost for the aircraft ``p`` (FixedWingParams)."""
    target = np.zeros(13)
    target[2] = -Va * math.sin(gamma)

    def cost(x):
        try:
            f = np.array(fixed_wing.derivatives(p, x[:13], tuple(x[13:17])))
        except ValueError:  # a line-search trial beyond the motor's model (no real Omega): numpy gives nan
            return math.nan
        return float(np.sum((target - f)[2:13] ** 2))

    def constraints(x):
        u, v, w = x[3:6]
        return np.array([u * u + v * v + w * w - Va * Va, v, x[6:10] @ x[6:10] - 1.0, x[6], x[8], *x[10:13]])

    start = [0.0, 0.0, -100.0, Va, 0.0, 0.0, 0.0, math.sin(gamma / 2), 0.0, math.cos(gamma / 2), 0, 0, 0, 0, 0, 0, 0.5]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        result = minimize(
            cost, start, method="SLSQP", constraints={"type": "eq", "fun": constraints}, options={"ftol": 1e-10}
        )
    assert result.success, result.message
    return result.x[:13], result.x[13:17]
