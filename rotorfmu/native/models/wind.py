"""The native Wind: the sinusoid of :mod:`rotorfmu.models.wind` on symbols, and the output sum.

``Wind_profile(v, t)`` is the sinusoid at time t (zero for other kinds) and
``Wind_outputs(v, profile)`` the output (``mean`` + profile; zero for kind none). The
ladder, Dryden and tunnel kinds branch and loop on numbers (timers and levels, a series
evaluated to convergence, a branch on the position), which casadi cannot trace: the
model file ``c/wind_model.c`` restates them from the equations.
"""

import casadi as ca

from ...models.wind import sinusoid_wind
from ..symbolic import function

IDENTIFIER = "Wind"
MODEL_FILE = "wind_model.c"
NONE, CONSTANT, SINUSOID = 0, 1, 2


def functions(V):
    t = ca.SX.sym("t")
    profile = ca.SX.sym("profile", 3)
    kind = V("kind")
    wave = sinusoid_wind(t + V("lead_time"), V("amplitudes"), V("frequencies"), V("phase"))
    profile_now = [ca.if_else(kind == SINUSOID, c, 0.0) for c in wave]
    wind = [ca.if_else(kind == NONE, 0.0, m + profile[i]) for i, m in enumerate(V("mean"))]
    return [
        function("Wind_profile", [V.symbol, t], [profile_now], ["v", "t"], ["profile"]),
        function("Wind_outputs", [V.symbol, profile], [wind], ["v", "profile"], ["wind"]),
    ]
