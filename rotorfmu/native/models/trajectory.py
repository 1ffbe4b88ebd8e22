"""The native Trajectory: :mod:`rotorfmu.models.trajectories`' hover, circle and Lissajous on symbols.

One function of the parameters and the time, the kind chosen at run time. The
constant-speed and minimum-snap kinds and the forward yaw are evaluated on floats by
the equations (branches on time, a linear solve at preparation, a heading held
between calls), so the native Trajectory refuses them by name; the pythonfmu twin
flies them.
"""

import casadi as ca

from ...models.trajectories import PI, Circle3D, FlatOutput, Hover, Lissajous2D
from ..symbolic import block, function

IDENTIFIER = "Trajectory"
MODEL_FILE = "trajectory_model.c"
HOVER, CIRCLE, LISSAJOUS = 0, 1, 2


def _circle(V):
    c = object.__new__(Circle3D)
    c.center, c.radius, c.freq = tuple(V("center")), tuple(V("radius")), tuple(V("freq"))
    c.omega = tuple(2 * PI * f for f in c.freq)
    c.yaw_bool = True
    return c


def _lissajous(V):
    c = object.__new__(Lissajous2D)
    c.A, c.B, c.a, c.b, c.delta = V("A"), V("B"), V("a"), V("b"), V("delta")
    c.x_offset, c.y_offset, c.height = V("x_offset"), V("y_offset"), V("height")
    c.yaw_bool = True
    return c


def _flat_list(flat, yaw_on):
    values = []
    for name, value in zip(FlatOutput._fields, flat):
        if name.startswith("yaw"):
            value = ca.if_else(yaw_on != 0, value, 0.0)
        values += list(value) if isinstance(value, tuple) else [value]
    return values


def flat(V, t):
    """The 18 flat outputs at time t, by ``kind``."""
    hover = Hover.__new__(Hover)
    hover.x0 = tuple(V("x0"))
    kinds = {
        HOVER: _flat_list(hover.evaluate(t), 0.0),
        CIRCLE: _flat_list(_circle(V).evaluate(t), V("yaw_bool")),
        LISSAJOUS: _flat_list(_lissajous(V).evaluate(t), V("yaw_bool")),
    }
    kind = V("kind")
    return [
        ca.if_else(
            kind == CIRCLE, kinds[CIRCLE][i], ca.if_else(kind == LISSAJOUS, kinds[LISSAJOUS][i], kinds[HOVER][i])
        )
        for i in range(18)
    ]


def _outputs(V, t):
    values = flat(V, t)
    assignments, k = {}, 0
    for name, n in (
        ("x", 3),
        ("x_dot", 3),
        ("x_ddot", 3),
        ("x_dddot", 3),
        ("x_ddddot", 3),
        ("yaw", 1),
        ("yaw_dot", 1),
        ("yaw_ddot", 1),
    ):
        assignments[name] = values[k : k + n]
        k += n
    return block(V, assignments)


def functions(V):
    t = ca.SX.sym("t")
    _, expressions = _outputs(V, t)
    return [function("Trajectory_flat", [V.symbol, t], [expressions], ["v", "t"], ["flat"])]


def constants(V):
    first, expressions = _outputs(V, ca.SX.sym("t"))
    return {"RF_OUTPUT_FIRST": first, "RF_OUTPUT_COUNT": len(expressions)}
