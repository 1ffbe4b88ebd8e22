"""Trajectories against RotorPy 3.0.0, and yaw derivatives against finite differences."""

import casadi as ca
import numpy as np
import pytest
from rotorpy.trajectories.circular_traj import ThreeDCircularTraj
from rotorpy.trajectories.hover_traj import HoverTraj
from rotorpy.trajectories.lissajous_traj import TwoDLissajous
from rotorpy.trajectories.speed_traj import ConstantSpeed as RotorPyConstantSpeed

from rotorfmu.models.trajectories import Circle3D, ConstantSpeed, FlatOutput, Hover, Lissajous2D

KEYS = FlatOutput._fields
POSITION_KEYS = KEYS[:5]
TIMES = np.concatenate([[0.0], np.linspace(0.013, 12.7, 97)])

CIRCLE = dict(center=np.array([0.3, -0.2, 1.0]), radius=np.array([1.5, 1.2, 0.4]), freq=np.array([0.265, 0.21, 0.5]))
LISSAJOUS = dict(A=1.3, B=0.7, a=1.1, b=2.3, delta=0.4, x_offset=0.2, y_offset=-0.5, height=1.5)


def cases():
    return [
        ("hover", HoverTraj(x0=np.array([0.5, -1.0, 2.0])), Hover((0.5, -1.0, 2.0))),
        ("circle", ThreeDCircularTraj(**CIRCLE), Circle3D(**CIRCLE)),
        ("circle-yaw", ThreeDCircularTraj(**CIRCLE, yaw_bool=True), Circle3D(**CIRCLE, yaw_bool=True)),
        ("lissajous", TwoDLissajous(**LISSAJOUS), Lissajous2D(**LISSAJOUS)),
        ("lissajous-yaw", TwoDLissajous(**LISSAJOUS, yaw_bool=True), Lissajous2D(**LISSAJOUS, yaw_bool=True)),
        (
            "speed",
            RotorPyConstantSpeed(np.array([0.1, 0.2, 0.3]), dist=2.5, speed=0.7, axis=1),
            ConstantSpeed((0.1, 0.2, 0.3), dist=2.5, speed=0.7, axis=1),
        ),
        (
            "speed-z",
            RotorPyConstantSpeed(np.array([0.0, 0.0, 1.0]), dist=1.0, speed=2.0, axis=2),
            ConstantSpeed((0.0, 0.0, 1.0), dist=1.0, speed=2.0, axis=2),
        ),
    ]


@pytest.mark.parametrize("name,oracle,ours", cases(), ids=[c[0] for c in cases()])
def test_equals_rotorpy_where_rotorpy_is_right(name, oracle, ours):
    """Every output to 1e-12, except yaw_ddot of the yawing circle and Lissajous and the circle's z jerk."""
    times = np.sort(np.concatenate([TIMES, [getattr(ours, "t_width", 1.0)]]))
    for t in times:
        expected, got = oracle.update(t), ours.evaluate(t)._asdict()
        for key in KEYS:
            if key == "yaw_ddot" and name.endswith("-yaw"):
                continue
            if key == "x_dddot" and name.startswith("circle"):  # RotorPy's z jerk has the wrong sign
                np.testing.assert_allclose(got[key][:2], expected[key][:2], rtol=1e-12, atol=1e-12)
                np.testing.assert_allclose(got[key][2], -expected[key][2], rtol=1e-12, atol=1e-12)
                continue
            np.testing.assert_allclose(
                np.asarray(got[key], float), expected[key], rtol=1e-12, atol=1e-12, err_msg=f"{name} {key} t={t}"
            )


def finite_difference(f, t, h=1e-5):
    return (f(t + h) - f(t - h)) / (2 * h)


@pytest.mark.parametrize("cls,kwargs", [(Circle3D, CIRCLE), (Lissajous2D, LISSAJOUS)])
def test_derivatives_are_derivatives(cls, kwargs):
    """Each output is the time derivative of the one before (central differences)."""
    traj = cls(**kwargs, yaw_bool=True)
    chain = [
        ("x", "x_dot"),
        ("x_dot", "x_ddot"),
        ("x_ddot", "x_dddot"),
        ("x_dddot", "x_ddddot"),
        ("yaw", "yaw_dot"),
        ("yaw_dot", "yaw_ddot"),
    ]
    for t in TIMES[1:]:
        for low, high in chain:
            numeric = finite_difference(lambda s, low=low: np.asarray(getattr(traj.evaluate(s), low), float), t)
            exact = np.asarray(getattr(traj.evaluate(t), high), float)
            np.testing.assert_allclose(
                numeric, exact, rtol=1e-6, atol=1e-6 * (1 + np.abs(exact).max()), err_msg=f"d{low}/dt at t={t}"
            )


@pytest.mark.parametrize(
    "oracle_cls,cls,kwargs", [(ThreeDCircularTraj, Circle3D, CIRCLE), (TwoDLissajous, Lissajous2D, LISSAJOUS)]
)
def test_rotorpy_yaw_ddot_is_wrong(oracle_cls, cls, kwargs):
    """Documents the difference: RotorPy's yaw_ddot is not d(yaw_dot)/dt, ours is.

    Circle: RotorPy returns +2.5 pi sin 2.5t, the derivative is -2.5 pi sin 2.5t.
    Lissajous: RotorPy returns pi^3/4 cos pi t, the derivative is -pi^3/4 sin pi t.
    """
    oracle, ours = oracle_cls(**kwargs, yaw_bool=True), cls(**kwargs, yaw_bool=True)
    worst_rotorpy = worst_ours = 0.0
    for t in TIMES[1:]:
        numeric = finite_difference(lambda s: oracle.update(s)["yaw_dot"], t)
        assert numeric == pytest.approx(finite_difference(lambda s: ours.evaluate(s).yaw_dot, t), rel=1e-9, abs=1e-9)
        worst_rotorpy = max(worst_rotorpy, abs(oracle.update(t)["yaw_ddot"] - numeric))
        worst_ours = max(worst_ours, abs(ours.evaluate(t).yaw_ddot - numeric))
    assert worst_ours < 1e-6
    assert worst_rotorpy > 5.0  # rad/s^2: amplitudes 2.5 pi = 7.85 and pi^3/4 = 7.75


def test_rotorpy_circle_z_jerk_is_wrong():
    """RotorPy's circle returns +r w^3 cos(w t) as the z jerk; the derivative of its own x_ddot is minus that."""
    oracle = ThreeDCircularTraj(**CIRCLE)
    for t in TIMES[1:]:
        numeric = finite_difference(lambda s: oracle.update(s)["x_ddot"][2], t)
        assert numeric == pytest.approx(-oracle.update(t)["x_dddot"][2], rel=1e-6, abs=1e-6)
        assert numeric == pytest.approx(Circle3D(**CIRCLE).evaluate(t).x_dddot[2], rel=1e-6, abs=1e-6)


def test_constant_speed_step():
    traj = ConstantSpeed((1.0, 2.0, 3.0), dist=2.0, speed=0.5, axis=0)
    assert traj.evaluate(4.0).x == (3.0, 2.0, 3.0) and traj.evaluate(4.0).x_dot == (0.5, 0.0, 0.0)
    assert traj.evaluate(4.0 + 1e-9).x_dot == (0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="axis"):
        ConstantSpeed((0, 0, 0), axis=3)


@pytest.mark.parametrize("cls,kwargs", [(Circle3D, CIRCLE), (Lissajous2D, LISSAJOUS)])
def test_smooth_trajectories_on_symbols(cls, kwargs):
    traj = cls(**kwargs, yaw_bool=True)
    t = ca.SX.sym("t")
    flat = traj.evaluate(t)
    fun = ca.Function("flat", [t], [ca.vertcat(*[ca.vertcat(*v) if isinstance(v, tuple) else v for v in flat])])
    for s in TIMES:
        expected = np.concatenate([np.atleast_1d(v) for v in traj.evaluate(float(s))])
        np.testing.assert_allclose(np.array(fun(s)).ravel(), expected, rtol=1e-14, atol=1e-14)
    # yaw_ddot is the symbolic derivative of yaw_dot.
    d = ca.Function("d", [t], [ca.jacobian(flat.yaw_dot, t) - flat.yaw_ddot])
    assert max(abs(float(d(s))) for s in TIMES) < 1e-12


def test_as_dict_has_rotorpy_keys():
    assert set(Hover().evaluate(0.0).as_dict()) == set(HoverTraj().update(0.0))


def test_forward_yaw_backward_difference_equals_rotorpys():
    """RotorPy 3.0.0's ForwardYaw, call by call: heading along the velocity, held when slow, differenced rate."""
    from rotorpy.trajectories.yaw_controllers import ForwardYaw as RotorPyForwardYaw

    from rotorfmu.models.trajectories import Circle3D, ForwardYaw

    circle = Circle3D((0.0, 0.0, 0.0), (1.5, 1.0, 0.0), (0.3, 0.3, 0.0), False)
    ours, theirs = ForwardYaw(), RotorPyForwardYaw()
    for k in range(400):
        t = 0.01 * k
        flat = circle.evaluate(t)
        mine = ours.apply(flat, t)
        expected = theirs.update(t, np.array(flat.x_dot))
        assert mine.yaw == pytest.approx(expected["yaw"], abs=1e-14)
        assert mine.yaw_dot == pytest.approx(expected["yaw_dot"], abs=1e-9)
        assert mine.yaw_ddot == expected["yaw_ddot"] == 0.0


def test_forward_yaw_exact_derivatives_match_finite_differences():
    from rotorfmu.models.trajectories import ForwardYaw, Lissajous2D

    curve = Lissajous2D(1.0, 0.5, 1.2, 2.4, 0.3, 0.0, 0.0, 1.0, False)
    exact = ForwardYaw(exact=True)
    h = 1e-5
    for t in np.linspace(0.1, 5.0, 40):
        yaws = [exact.apply(curve.evaluate(s), s).yaw for s in (t - h, t + h)]
        mid = exact.apply(curve.evaluate(t), t)
        rate = np.angle(np.exp(1j * (yaws[1] - yaws[0]))) / (2 * h)
        assert mid.yaw_dot == pytest.approx(rate, rel=1e-5, abs=1e-6)
        rates = [exact.apply(curve.evaluate(s), s).yaw_dot for s in (t - h, t + h)]
        assert mid.yaw_ddot == pytest.approx((rates[1] - rates[0]) / (2 * h), rel=1e-4, abs=1e-4)


def test_forward_yaw_holds_the_heading_when_slow():
    from rotorfmu.models.trajectories import ConstantSpeed, ForwardYaw

    line = ConstantSpeed((0.0, 0.0, 0.0), 1.0, 1.0, 1)  # along y for 1 s, then still
    forward = ForwardYaw(exact=True)
    assert forward.apply(line.evaluate(0.5), 0.5).yaw == pytest.approx(np.pi / 2)
    held = forward.apply(line.evaluate(3.0), 3.0)
    assert held.yaw == pytest.approx(np.pi / 2) and held.yaw_dot == 0.0
