"""The native Trajectory: :mod:`rotorfmu.models.trajectories` and :mod:`rotorfmu.models.minsnap` on symbols.

Four generated functions:

- ``Trajectory_flat(v, t)``: the 18 flat outputs of hover, circle, Lissajous and
  constant speed at time t, the kind chosen at run time;
- ``Trajectory_minsnap_element(T)``: one minimum-snap segment of duration T, its snap
  cost ``Q`` (8 x 8, row-major), the weights of its midpoint rate and of its snap at
  both ends in its knot derivatives (:func:`~rotorfmu.models.minsnap.segment_cost`,
  :func:`~rotorfmu.models.minsnap.midpoint_rate_weights`,
  :func:`~rotorfmu.models.minsnap.snap_weights`);
- ``Trajectory_minsnap_segment(knots, T, tau)``: the flat outputs of one segment at local
  time tau from the knot derivatives (p, v, a, j in t) of x, y, z, yaw at its start
  and end (Hermite coefficients, their derivatives, Horner);
- ``Trajectory_forward(flat)``: the heading of travel and its exact rates
  (:func:`~rotorfmu.models.trajectories.travel_heading`).

What casadi cannot trace is in ``c/trajectory_model.c``: the minimum-snap preparation
(waypoints dropped by distance, the segment times, the assembly of the knot system,
the active-set loop on the midpoint rate bounds, each step a Gaussian elimination with
partial pivoting as :func:`rotorfmu.models.linalg.solve`), the segment found by time,
and the forward yaw's held heading and backward-difference rate.
"""

import casadi as ca

from ...models import minsnap
from ...models.kinds import TRAJECTORIES
from ...models.trajectories import (
    FLAT_LAYOUT,
    PI,
    Circle3D,
    ConstantSpeed,
    FlatOutput,
    Hover,
    Lissajous2D,
    travel_heading,
)
from ..symbolic import block, function

IDENTIFIER = "Trajectory"
MODEL_FILE = "trajectory_model.c"
HOVER, CIRCLE, LISSAJOUS, CONSTANT_SPEED, MINIMUM_SNAP = (
    [kind.name for kind in TRAJECTORIES].index(name)
    for name in ("hover", "circle", "Lissajous", "constant speed", "minimum snap")
)
AXES = 4  # x, y, z, yaw
KNOT = 4  # p, v, a, j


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


def _constant_speed(V):
    """ConstantSpeed's constructor with the axis a symbol: e_k as if_else(axis == k)."""
    c = object.__new__(ConstantSpeed)
    c.p1, c.speed, axis = tuple(V("init_pos")), V("speed"), V("axis")
    c.t_width = V("dist") / c.speed
    e = [ca.if_else(axis == k, 1.0, 0.0) for k in range(3)]
    c.velocity = tuple(c.speed * ek for ek in e)
    c.p2 = tuple(p + c.speed * c.t_width * ek for p, ek in zip(c.p1, e))
    return c


def _flat_list(flat, yaw_on):
    values = []
    for name, value in zip(FlatOutput._fields, flat):
        if name.startswith("yaw"):
            value = ca.if_else(yaw_on != 0, value, 0.0)
        values += list(value) if isinstance(value, tuple) else [value]
    return values


def flat(V, t):
    """The 18 flat outputs at time t, by ``kind`` (hover for minimum snap: the C evaluates it)."""
    hover = Hover.__new__(Hover)
    hover.x0 = tuple(V("x0"))
    kinds = {
        CIRCLE: _flat_list(_circle(V).evaluate(t), V("yaw_bool")),
        LISSAJOUS: _flat_list(_lissajous(V).evaluate(t), V("yaw_bool")),
        CONSTANT_SPEED: _flat_list(_constant_speed(V).evaluate(t), 0.0),
    }
    kind = V("kind")
    out = _flat_list(hover.evaluate(t), 0.0)
    for number, values in kinds.items():
        out = [ca.if_else(kind == number, a, b) for a, b in zip(values, out)]
    return out


def segment_flat(knots, T, tau):
    """The 18 flat outputs of one minimum-snap segment, as ``MinSnapTrajectory.evaluate``.

    ``knots``: 32 values, at the segment's start then its end, for x, y, z, yaw, the
    knot derivatives p, v, a, j (in t).
    """

    def axis_derivatives(axis, orders):
        start = knots[axis * KNOT : axis * KNOT + KNOT]
        end = knots[AXES * KNOT + axis * KNOT : AXES * KNOT + axis * KNOT + KNOT]
        c = minsnap.segment_polynomial(start, end, T)
        return [minsnap.horner(k, tau) for k in minsnap.derivative_polynomials(c, T, orders)]

    axes = [axis_derivatives(axis, 5) for axis in range(3)]
    return [axes[a][r] for r in range(5) for a in range(3)] + axis_derivatives(3, 3)


def _outputs(V, t):
    values = flat(V, t)
    assignments, k = {}, 0
    for name, n, _ in FLAT_LAYOUT:
        assignments[name] = values[k : k + n]
        k += n
    return block(V, assignments)


def _as_flat_output(values):
    return FlatOutput(*(tuple(values[3 * r : 3 * r + 3]) for r in range(5)), *values[15:18])


def functions(V):
    t, T, tau = ca.SX.sym("t"), ca.SX.sym("T"), ca.SX.sym("tau")
    _, expressions = _outputs(V, t)
    Q = minsnap.segment_cost(T)
    rate = minsnap.midpoint_rate_weights(T)
    snap_end, snap_start = minsnap.snap_weights(T)
    knots = ca.SX.sym("knots", 2 * AXES * KNOT)
    flat_in = ca.SX.sym("flat", 18)
    heading = travel_heading(_as_flat_output([flat_in[i] for i in range(18)]))
    return [
        function("Trajectory_flat", [V.symbol, t], [expressions], ["v", "t"], ["flat"]),
        function(
            "Trajectory_minsnap_element",
            [T],
            [[q for row in Q for q in row], rate, snap_end, snap_start],
            ["T"],
            ["Q", "rate", "snap_end", "snap_start"],
        ),
        function(
            "Trajectory_minsnap_segment",
            [knots, T, tau],
            [segment_flat([knots[i] for i in range(2 * AXES * KNOT)], T, tau)],
            ["knots", "T", "tau"],
            ["flat"],
        ),
        function("Trajectory_forward", [flat_in], [list(heading)], ["flat"], ["heading"]),
    ]


def constants(V):
    first, expressions = _outputs(V, ca.SX.sym("t"))
    return {
        "RF_OUTPUT_FIRST": first,
        "RF_OUTPUT_COUNT": len(expressions),
        "RF_MINIMUM_SNAP": MINIMUM_SNAP,
        "RF_MIN_SEGMENT_LENGTH": repr(minsnap.MIN_SEGMENT_LENGTH),
    }
