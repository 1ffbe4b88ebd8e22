"""The aircraft's equations linearised about a trim, and the book's longitudinal/lateral split.

The 12-state model is the Jacobian of :func:`rotorfmu.models.fixed_wing.derivatives_euler`
(casadi, exact) in the book's Euler state. Its two decoupled parts, Beard & McLain
(5.43) and (5.50):

    longitudinal  x_lon = (u, w, q, theta, h),   u_lon = (elevator, throttle)
    lateral       x_lat = (v, p, r, phi, psi),   u_lat = (aileron, rudder)

with the altitude h = -pd. Every signal is a deviation from the trim.
"""

import casadi as ca
import control
import numpy as np

from ...models import fixed_wing
from .trim import aircraft

STATES = ("pn", "pe", "pd", "u", "v", "w", "phi", "theta", "psi", "p", "q", "r")
INPUTS = ("elevator", "aileron", "rudder", "throttle")

_LONGITUDINAL = (("u", 1.0), ("w", 1.0), ("q", 1.0), ("theta", 1.0), ("pd", -1.0))
_LATERAL = (("v", 1.0), ("p", 1.0), ("r", 1.0), ("phi", 1.0), ("psi", 1.0))


def jacobians(vehicle, op):
    """(A, B) of the 12-state model at the operating point ``op``, as numpy arrays."""
    p, _ = aircraft(vehicle)
    x = ca.SX.sym("x", 12)
    u = ca.SX.sym("u", 4)
    f = ca.vertcat(*fixed_wing.derivatives_euler(p, [x[i] for i in range(12)], [u[i] for i in range(4)]))
    jac = ca.Function("aircraft_jacobians", [x, u], [ca.jacobian(f, x), ca.jacobian(f, u)])
    A, B = jac(list(op.state), list(op.inputs))
    return np.array(A), np.array(B)


def linearize(vehicle, op):
    """The 12-state linear model about ``op`` (states :data:`STATES`, inputs :data:`INPUTS`).

    Parameters
    ----------
    vehicle : str or dict
        Aircraft name or parameter dict.
    op : AircraftOperatingPoint
        From :func:`rotorfmu.linear.aircraft.trim`.

    Returns
    -------
    control.StateSpace
        Outputs are the states.
    """
    A, B = jacobians(vehicle, op)
    return control.ss(
        A, B, np.eye(12), np.zeros((12, 4)), states=list(STATES), inputs=list(INPUTS), outputs=list(STATES)
    )


def _part(sys_, rows, inputs):
    index = {name: i for i, name in enumerate(sys_.state_labels)}
    columns = {name: i for i, name in enumerate(sys_.input_labels)}
    idx = [index[name] for name, _ in rows]
    sign = np.array([s for _, s in rows])
    A = np.asarray(sys_.A)[np.ix_(idx, idx)] * np.outer(sign, sign)
    B = np.asarray(sys_.B)[np.ix_(idx, [columns[c] for c in inputs])] * sign[:, None]
    names = ["h" if name == "pd" else name for name, _ in rows]
    n = len(names)
    return control.ss(A, B, np.eye(n), np.zeros((n, len(inputs))), states=names, inputs=list(inputs), outputs=names)


def longitudinal(sys_):
    """The book's (A_lon, B_lon) of the 12-state model: states u, w, q, theta, h; inputs elevator, throttle."""
    return _part(sys_, _LONGITUDINAL, ("elevator", "throttle"))


def lateral(sys_):
    """The book's (A_lat, B_lat) of the 12-state model: states v, p, r, phi, psi; inputs aileron, rudder."""
    return _part(sys_, _LATERAL, ("aileron", "rudder"))
