"""The native Aerosonde: RK4 sub-steps, Model Exchange derivative, outputs of :mod:`rotorfmu.models.fixed_wing`.

The equations are evaluated on the symbols of the twin's (``fmus/aerosonde_fmu.py``)
parameters, inputs and state: a :class:`~rotorfmu.models.fixed_wing.FixedWingParams`
whose attributes are symbols, the controls, the wind (the Wind FMU's frame, turned to
NED as the twin does) and the body-frame gust read from the value array. The outputs'
air data and specific force take the wind and gust of the last step (``air``: the wind
NED, then the gust), the twin's hidden state.
"""

import casadi as ca

from ...models import vec3
from ...models.fixed_wing import PARAMETERS, FixedWingParams, air_data, derivatives, specific_force
from ...models.integrators import rk4_step
from ...models.rotation import euler_zyx_from_matrix, normalized, rotation_matrix
from ..symbolic import function

IDENTIFIER = "Aerosonde"
MODEL_FILE = "aerosonde_model.c"
STATE_VARIABLES = ("position", "velocity", "q", "rates")
_N = 13


def params(V):
    """A :class:`FixedWingParams` of the twin's parameter symbols."""
    p = object.__new__(FixedWingParams)
    for name in PARAMETERS:
        setattr(p, name, V(name))
    p.derive()
    return p


def _controls(V):
    return tuple(V(name) for name in ("elevator", "aileron", "rudder", "throttle"))


def _ned(wind):
    return (wind[0], -wind[1], -wind[2])


def functions(V):
    """``Aerosonde_substep``, ``_finish``, ``_derivative`` and ``_outputs``, as the model file calls them."""
    p = params(V)
    controls, wind, gust = _controls(V), _ned(V("wind")), tuple(V("gust"))
    y = ca.SX.sym("y", _N)
    s0, dt = ca.SX.sym("s0"), ca.SX.sym("dt")
    y1 = rk4_step(lambda _, s: derivatives(p, s, controls, wind, gust), s0, [y[i] for i in range(_N)], dt)
    state = [*V("position"), *V("velocity"), *V("q"), *V("rates")]
    y_dot = derivatives(p, state, controls, wind, gust)
    q = normalized([y[6], y[7], y[8], y[9]])
    finished = [*(y[i] for i in range(6)), *q, *(y[i] for i in range(10, _N))]
    air = ca.SX.sym("air", 6)
    air_wind, air_gust = [air[i] for i in range(3)], [air[i] for i in range(3, 6)]
    R = rotation_matrix(V("q"))
    psi, theta, phi = euler_zyx_from_matrix(R)
    north, east, down = V("position")
    ground = vec3.matvec(R, V("velocity"))
    Va, alpha, beta = air_data(V("velocity"), R, air_wind, air_gust)
    force = specific_force(p, R, V("velocity"), V("rates"), controls, air_wind, air_gust)
    outputs = [
        phi,
        theta,
        psi,
        -down,
        ca.atan2(ground[1], ground[0]),
        ca.sqrt(vec3.dot(ground, ground)),
        north,
        -east,
        -down,
        Va,
        alpha,
        beta,
        *force,
    ]
    return [
        function("Aerosonde_substep", [V.symbol, y, s0, dt], [y1], ["v", "y", "s0", "dt"], ["y1"]),
        function("Aerosonde_finish", [y], [finished], ["y"], ["y1"]),
        function("Aerosonde_derivative", [V.symbol], [y_dot], ["v"], ["y_dot"]),
        function("Aerosonde_outputs", [V.symbol, air], [outputs], ["v", "air"], ["outputs"]),
    ]
