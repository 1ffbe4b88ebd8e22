"""The native Autopilot: :mod:`rotorfmu.models.autopilot` on the twin's (``fmus/autopilot_fmu.py``) symbols.

Three functions of the values and the time t: ``Autopilot_references`` (the commands
Va_c, h_c, chi_c with their steps at ``step_time``), ``Autopilot_outputs`` (the surfaces,
the throttle and the inner loops' references at t) and ``Autopilot_advance`` (the
integrators after a step of h from t, by the errors at t).
"""

import casadi as ca

from ...models.autopilot import GAINS, commands, integrate
from ..symbolic import function

IDENTIFIER = "Autopilot"
MODEL_FILE = "autopilot_model.c"
STATE_VARIABLES = ()
_COMMANDS = ("airspeed", "altitude", "course")  # the twin's COMMANDS, in its order


def _reference(V, t):
    stepped = t >= V("step_time")
    return [V(f"{name}_command") + ca.if_else(stepped, V(f"{name}_step"), 0.0) for name in _COMMANDS]


def functions(V):
    t, h = ca.SX.sym("t"), ca.SX.sym("h")
    gains = {name: V(name) for name in GAINS}
    measured = (*(V(name) for name in ("Va", "altitude", "chi", "phi", "theta", "beta")), *V("rates"))
    reference = _reference(V, t)
    integrators = V("integrators")
    return [
        function("Autopilot_references", [V.symbol, t], [reference], ["v", "t"], ["references"]),
        function(
            "Autopilot_outputs", [V.symbol, t], [commands(gains, measured, reference, integrators)], ["v", "t"], ["out"]
        ),
        function(
            "Autopilot_advance",
            [V.symbol, t, h],
            [integrate(gains, measured, reference, integrators, h)],
            ["v", "t", "h"],
            ["integrators"],
        ),
    ]
