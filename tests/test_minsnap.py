"""Minimum-snap trajectories: the optimality conditions, and RotorPy 3.0.0's MinSnap (cvxopt) as oracle."""

import math

import numpy as np
import pytest
from rotorpy.trajectories.minsnap import MinSnap

from rotorfmu.models.minsnap import MinSnapTrajectory

WAYPOINTS = np.array(
    [[0.0, 0.0, 0.0], [1.0, 0.0, 0.25], [1.0, 1.0, 0.5], [0.0, 1.0, 1.0], [0.0, 2.0, 1.25], [2.0, 2.0, 1.5]]
)
YAWS = np.array([0, np.pi / 2, 0, np.pi / 4, 3 * np.pi / 2, 0])


def random_waypoints(rng, n):
    return np.cumsum(rng.uniform(-1.5, 1.5, size=(n, 3)), axis=0)


def rotorpy_cost(traj, axis):
    """integral of snap^2 of RotorPy's pieces (numpy polynomials in t - t_i)."""
    total = 0.0
    for i in range(len(traj.delta_t)):
        p = traj.x_poly[i, axis, :] if axis < 3 else traj.yaw_poly[i, 0, :]
        snap = np.polyder(p, 4)
        total += np.polyval(np.polyint(np.polymul(snap, snap)), traj.delta_t[i])
    return total


def jumps(traj, orders):
    """Largest jump of derivative r (r < orders) over the interior knots, relative to its scale."""
    worst = [0.0] * orders
    for axis in range(4):
        for k in range(1, traj.num_segments):
            left = traj.segment_derivatives(k - 1, 1.0, axis, orders)
            right = traj.segment_derivatives(k, 0.0, axis, orders)
            scale = [
                max(
                    abs(traj.segment_derivatives(i, tau, axis, orders)[r])
                    for i in (k - 1, k)
                    for tau in np.linspace(0, 1, 11)
                )
                + 1e-300
                for r in range(orders)
            ]
            for r in range(orders):
                worst[r] = max(worst[r], abs(left[r] - right[r]) / scale[r])
    return worst


@pytest.mark.parametrize("bounds", [True, False])
def test_passes_through_waypoints_and_is_continuous_to_snap(bounds, rng):
    for points in [WAYPOINTS] + [random_waypoints(rng, n) for n in (2, 3, 7, 12)]:
        yaws = rng.uniform(-3, 3, size=len(points))
        kwargs = {} if bounds else {"v_max": None, "yaw_rate_max": None}
        traj = MinSnapTrajectory(points.tolist(), yaws.tolist(), v_avg=1.7, **kwargs)
        for k, t in enumerate(traj.t_keyframes):
            flat = traj.evaluate(t)
            np.testing.assert_allclose(flat.x, points[k], atol=1e-9)
            assert flat.yaw == pytest.approx(yaws[k], abs=1e-9)
        assert max(jumps(traj, 5)) < 1e-9


def test_unconstrained_optimum_is_continuous_to_the_sixth_derivative(rng):
    """No bound active: d^5 p and d^6 p are continuous too (the optimality conditions)."""
    traj = MinSnapTrajectory(
        random_waypoints(rng, 8).tolist(), rng.uniform(-1, 1, 8).tolist(), v_max=None, yaw_rate_max=None
    )
    assert max(jumps(traj, 7)) < 1e-8


def test_boundary_conditions():
    traj = MinSnapTrajectory(WAYPOINTS.tolist(), YAWS.tolist(), v_avg=2.0)
    for t in (0.0, traj.duration):
        flat = traj.evaluate(t)
        for key in ("x_dot", "x_ddot", "x_dddot"):
            np.testing.assert_allclose(getattr(flat, key), 0.0, atol=1e-9)
        assert abs(flat.yaw_dot) < 1e-9 and abs(flat.yaw_ddot) < 1e-9
    moving = MinSnapTrajectory(WAYPOINTS.tolist(), v_start=(0.5, 0, 0), v_end=(0, -0.3, 0.2), v_max=None)
    np.testing.assert_allclose(moving.evaluate(0.0).x_dot, (0.5, 0, 0), atol=1e-9)
    np.testing.assert_allclose(moving.evaluate(moving.duration).x_dot, (0, -0.3, 0.2), atol=1e-9)
    np.testing.assert_allclose(moving.evaluate(moving.duration).x_ddot, 0.0, atol=1e-9)
    # Outside [0, T] the time is clipped, as RotorPy.
    assert traj.evaluate(-1.0) == traj.evaluate(0.0)
    assert traj.evaluate(traj.duration + 5.0) == traj.evaluate(traj.duration)


def test_derivatives_are_derivatives():
    traj = MinSnapTrajectory(WAYPOINTS.tolist(), YAWS.tolist(), v_avg=2.0)
    h = 1e-6
    for t in np.linspace(0.05, traj.duration - 0.05, 37):
        lo, hi, mid = traj.evaluate(t - h), traj.evaluate(t + h), traj.evaluate(t)
        for low, high in (("x", "x_dot"), ("x_dot", "x_ddot"), ("x_ddot", "x_dddot"), ("x_dddot", "x_ddddot")):
            numeric = (np.array(getattr(hi, low)) - np.array(getattr(lo, low))) / (2 * h)
            np.testing.assert_allclose(numeric, getattr(mid, high), rtol=1e-5, atol=1e-5 * (1 + np.abs(numeric).max()))
        assert (hi.yaw_dot - lo.yaw_dot) / (2 * h) == pytest.approx(mid.yaw_ddot, rel=1e-5, abs=1e-4)


def cases(rng):
    yield "example", WAYPOINTS, YAWS, 2.0
    yield "two", np.array([[0.0, 0.0, 0.0], [1.0, -2.0, 0.5]]), np.array([0.0, 0.4]), 1.0
    for n in (3, 4, 6, 9):
        yield f"random{n}", random_waypoints(rng, n), rng.uniform(-2, 2, size=n), float(rng.uniform(0.5, 2.5))


def test_equals_rotorpy_and_cost_not_worse(rng):
    """Same trajectory as RotorPy's cvxopt QP (to its tolerance), and a snap cost <= RotorPy's on every axis."""
    for name, points, yaws, v_avg in cases(rng):
        oracle = MinSnap(points, yaws, v_avg=v_avg, verbose=False)
        ours = MinSnapTrajectory(points.tolist(), yaws.tolist(), v_avg=v_avg)
        np.testing.assert_allclose(ours.t_keyframes, oracle.t_keyframes, rtol=1e-14)
        for axis in range(4):
            theirs = rotorpy_cost(oracle, axis)
            assert ours.snap_cost(axis) <= theirs * (1 + 1e-9) + 1e-9, (name, axis)
        for t in np.linspace(0.0, ours.duration, 101):
            expected, got = oracle.update(t), ours.evaluate(t)._asdict()
            for key in expected:
                scale = 1 + np.max(np.abs(expected[key]))
                np.testing.assert_allclose(got[key], expected[key], atol=2e-5 * scale, err_msg=f"{name} {key} t={t}")


def test_active_speed_bound_matches_rotorpy():
    """Fast yaw changes hit yaw_rate_max = 2 pi at some midpoints: the active set finds RotorPy's solution."""
    yaws = np.array([0.0, 1.5, -1.5, 1.5, -1.5, 0.0])
    oracle = MinSnap(WAYPOINTS, yaws, v_avg=2.0, verbose=False)
    ours = MinSnapTrajectory(WAYPOINTS.tolist(), yaws.tolist(), v_avg=2.0)
    free = MinSnapTrajectory(WAYPOINTS.tolist(), yaws.tolist(), v_avg=2.0, yaw_rate_max=None)
    mids = [ours.t_keyframes[i] + 0.5 * ours.delta_t[i] for i in range(ours.num_segments)]
    assert max(free.evaluate(t).yaw_dot for t in mids) > 2 * math.pi + 1.0  # the bound matters here
    assert max(ours.evaluate(t).yaw_dot for t in mids) <= 2 * math.pi + 1e-9
    assert ours.snap_cost(3) <= rotorpy_cost(oracle, 3) * (1 + 1e-9)
    assert free.snap_cost(3) < ours.snap_cost(3)
    for t in np.linspace(0.0, ours.duration, 101):
        assert ours.evaluate(t).yaw == pytest.approx(oracle.update(t)["yaw"], abs=1e-5)


def test_close_waypoints_are_dropped_with_their_yaw():
    points = [(0, 0, 0), (1, 0, 0), (1.05, 0, 0), (1, 1, 0), (1, 1, 0.09)]
    traj = MinSnapTrajectory(points, [0.0, 1.0, 9.0, 2.0, 9.0])
    assert traj.points == [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 1.0, 0.0)]
    assert traj.yaw == [0.0, 1.0, 2.0]
    assert traj.t_keyframes == [0.0, 1.0, 2.0]
    assert traj.evaluate(2.0).yaw == pytest.approx(2.0, abs=1e-12)


def test_single_waypoint_is_hover():
    traj = MinSnapTrajectory([(1, 2, 3), (1.01, 2, 3)], [0.5, 0.0])
    flat = traj.evaluate(3.0)
    assert flat.x == (1.0, 2.0, 3.0) and flat.x_dot == (0.0, 0.0, 0.0) and flat.yaw == 0.5


def test_bad_arguments():
    with pytest.raises(ValueError, match="v_avg"):
        MinSnapTrajectory([(0, 0, 0), (1, 0, 0)], v_avg=0)
    with pytest.raises(ValueError, match="yaw_angles"):
        MinSnapTrajectory([(0, 0, 0), (1, 0, 0)], [0.0])
