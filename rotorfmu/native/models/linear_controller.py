"""The native LinearController: :mod:`rotorfmu.models.linear_control` on the twin's symbols.

Two functions of the values and the time t: ``LinearController_outputs`` (the rotor
commands u0 - K e - Kc xc, all :data:`MAX_ROTORS` rows) and ``LinearController_advance``
(xc one step on, all :data:`MAX_STATES` rows); the model file keeps the rows the
parameters use. Both are built for the largest sizes: each state-error entry past
``num_states``, each controller-state entry past ``num_controller_states`` and each
gain column past them is replaced by 0 (casadi ``if_else``, so nothing unused, even
an infinite gain the checks never look at, reaches a sum), and every sum is the
twin's left-to-right sum followed by exact zeros.
"""

import casadi as ca

from ...models.checks import MAX_ROTORS
from ...models.linear_control import MAX_STATES, RIGID, advanced, command, minimal_state, state_error
from ..symbolic import function

IDENTIFIER = "LinearController"
MODEL_FILE = "linear_controller_model.c"


def _first(entries, count):
    """``entries`` with those at index >= ``count`` (a symbol) replaced by 0."""
    return [ca.if_else(count > j, e, 0) for j, e in enumerate(entries)]


def _rows(V, name, rows, count):
    """The first ``rows`` rows of the MAX_STATES-column matrix ``name``, columns past ``count`` 0."""
    flat = V(name)
    return [_first(flat[i * MAX_STATES : (i + 1) * MAX_STATES], count) for i in range(rows)]


def _law(V, t):
    m, nc = V("num_states"), V("num_controller_states")
    speeds = V("rotor_speeds")[: MAX_STATES - RIGID]
    s = minimal_state(V("x"), V("v"), V("q"), V("w"), speeds)
    error = _first(state_error(s, V("s0"), V("s0_dot"), t), m)
    xc = _first(V("controller_state"), nc)
    u = command(V("u0"), _rows(V, "K", MAX_ROTORS, m), _rows(V, "Kc", MAX_ROTORS, nc), error, xc)
    xc_next = advanced(_rows(V, "Ad", MAX_STATES, nc), _rows(V, "Bd", MAX_STATES, m), xc, error)
    return u, xc_next


def functions(V):
    t = ca.SX.sym("t")
    u, xc_next = _law(V, t)
    return [
        function("LinearController_outputs", [V.symbol, t], [u], ["v", "t"], ["cmd_motor_speeds"]),
        function("LinearController_advance", [V.symbol, t], [xc_next], ["v", "t"], ["controller_state"]),
    ]


def constants(V):
    """The sizes the model file's checks use."""
    return {"RF_MAX_STATES": MAX_STATES, "RF_RIGID": RIGID}
