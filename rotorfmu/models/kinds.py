"""The kinds of trajectory and wind the Trajectory and Wind FMUs offer, in one registry each.

An FMU that switches on an Integer parameter ``kind`` holds no ``if``/``elif``: kind
number i is entry i of :data:`TRAJECTORIES` or :data:`WINDS`. An entry names the kind,
checks the parameters it reads and makes the model from them; ``value(name)`` reads a
parameter (a number, or a list for a vector) under the FMU's own variable names, which
are RotorPy's constructor arguments.

A new kind is one class (its equations, in :mod:`.trajectories` / :mod:`.wind`), one
entry appended here and its parameters appended to the FMU's variable table.
"""

from collections import namedtuple

from . import checks
from .minsnap import MinSnapTrajectory
from .trajectories import Circle3D, ConstantSpeed, Hover, Lissajous2D
from .wind import (
    ConstantWindProfile,
    DrydenTurbulence,
    DrydenWindProfile,
    LadderWind,
    LadderWindProfile,
    NoWindProfile,
    SinusoidWindProfile,
    WindTunnelProfile,
)

Kind = namedtuple("Kind", "name check make")
Kind.__doc__ = """One kind: ``check(value)`` raises ParameterError; ``make(value)`` builds it (wind kinds:
``make(value, rng)``, ``rng`` the FMU's seeded generator)."""

DRYDEN_STEP = 0.01  # s, the turbulence filter's nominal step (each doStep discretises over its own h)


def numbered(registry):
    """``"0 hover, 1 circle, ..."``: the kinds as the ``kind`` parameter's description lists them."""
    return ", ".join(f"{i} {kind.name}" for i, kind in enumerate(registry))


def _nothing(value):
    """No parameters of its own to check."""


def _finite(*names):
    def check(value):
        checks.each(checks.finite, value, *names)

    return check


# --- trajectories ------------------------------------------------------------------


def _check_constant_speed(value):
    checks.each(checks.finite, value, "init_pos")
    checks.positive("dist", value("dist"))
    checks.positive("speed", value("speed"))
    checks.integer_between("axis", value("axis"), 0, 2)


def _check_min_snap(value):
    n = checks.integer_between("num_waypoints", value("num_waypoints"), 1, len(value("yaw_angles")))
    points = value("waypoints")
    for i in range(3 * n):
        checks.finite(f"waypoints[{i // 3 + 1},{i % 3 + 1}]", points[i])
    for i, yaw in enumerate(value("yaw_angles")[:n], start=1):
        checks.finite(f"yaw_angles[{i}]", yaw)
    checks.each(checks.finite, value, "v_start", "v_end")
    for name in ("v_avg", "v_max", "yaw_rate_max"):
        checks.positive(name, value(name))


def _min_snap(value):
    n, points = value("num_waypoints"), value("waypoints")
    try:
        return MinSnapTrajectory(
            [points[3 * i : 3 * i + 3] for i in range(n)],
            value("yaw_angles")[:n],
            value("v_avg"),
            value("v_start"),
            value("v_end"),
            value("v_max"),
            value("yaw_rate_max"),
        )
    except RuntimeError as error:
        raise checks.ParameterError(
            "v_max", value("v_max"), f"a trajectory through the waypoints within the rate bounds ({error})"
        ) from None


TRAJECTORIES = (
    Kind("hover", _finite("x0"), lambda v: Hover(v("x0"))),
    Kind(
        "circle",
        _finite("center", "radius", "freq"),
        lambda v: Circle3D(v("center"), v("radius"), v("freq"), v("yaw_bool")),
    ),
    Kind(
        "Lissajous",
        _finite("A", "B", "a", "b", "delta", "x_offset", "y_offset", "height"),
        lambda v: Lissajous2D(
            v("A"), v("B"), v("a"), v("b"), v("delta"), v("x_offset"), v("y_offset"), v("height"), v("yaw_bool")
        ),
    ),
    Kind(
        "constant speed",
        _check_constant_speed,
        lambda v: ConstantSpeed(v("init_pos"), v("dist"), v("speed"), v("axis")),
    ),
    Kind("minimum snap", _check_min_snap, _min_snap),
)


# --- wind ----------------------------------------------------------------------------


def _check_ladder(value):
    checks.each(checks.finite, value, "min", "max")
    checks.each(checks.positive, value, "duration")
    for i, (low, high) in enumerate(zip(value("min"), value("max")), start=1):
        if high < low:
            raise checks.ParameterError(f"max[{i}]", high, f"max[{i}] >= min[{i}] = {low!r}")
    for i, n in enumerate(value("nsteps"), start=1):
        checks.integer_between(f"nsteps[{i}]", n, 1, 1000000)


def _ladder(value, rng):
    jump = rng.randrange if value("random_flag") else None
    return LadderWindProfile(LadderWind(value("min"), value("max"), value("duration"), value("nsteps"), jump))


def _check_dryden(value):
    checks.each(checks.non_negative, value, "sigma")
    checks.positive("airspeed", value("airspeed"))
    checks.positive("altitude", value("altitude"))
    checks.finite("heading", value("heading"))


def _dryden(value, rng):
    gauss = rng.gauss
    return DrydenWindProfile(
        DrydenTurbulence(
            value("sigma"),
            value("airspeed"),
            value("altitude"),
            DRYDEN_STEP,
            lambda: gauss(0.0, 1.0),
            heading=value("heading"),
        )
    )


def _check_tunnel(value):
    checks.finite("mag", value("mag"))
    checks.each(checks.finite, value, "direction")
    if not any(value("direction")):
        raise checks.ParameterError("direction", value("direction"), "direction is a nonzero vector")
    checks.non_negative("radius", value("radius"))


WINDS = (
    Kind("none", _nothing, lambda v, rng: NoWindProfile()),
    Kind("constant", _nothing, lambda v, rng: ConstantWindProfile()),
    Kind(
        "sinusoid",
        _finite("amplitudes", "frequencies", "phase"),
        lambda v, rng: SinusoidWindProfile(v("amplitudes"), v("frequencies"), v("phase")),
    ),
    Kind("ladder", _check_ladder, _ladder),
    Kind("Dryden", _check_dryden, _dryden),
    Kind("wind tunnel", _check_tunnel, lambda v, rng: WindTunnelProfile(v("mag"), v("direction"), v("radius"))),
)
