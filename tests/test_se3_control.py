"""The SE(3) controller and the vehicle control abstractions against RotorPy 3.0.0."""

import casadi as ca
import numpy as np
import pytest
from rotorpy.controllers.quadrotor_control import SE3Control
from rotorpy.vehicles.multirotor import Multirotor as RotorPyMultirotor

from rotorfmu import vehicles
from rotorfmu.models import allocation
from rotorfmu.models.control_abstractions import (
    MODES,
    VehicleControlParams,
    cmd_motor_speeds,
    signed_sqrt,
    smooth_signed_sqrt,
)
from rotorfmu.models.rotation import quaternion_from_matrix, rotation_matrix
from rotorfmu.models.se3_control import ControllerParams, SE3Gains, se3_command

ROTORPY_VEHICLES = ["crazyflie", "crazyflie_brushless", "hummingbird"]
KEYS = ["cmd_motor_speeds", "cmd_motor_thrusts", "cmd_thrust", "cmd_moment", "cmd_q", "cmd_w", "cmd_v", "cmd_acc"]


def random_state(rng):
    return {
        "x": rng.normal(size=3),
        "v": rng.normal(scale=2.0, size=3),
        "q": rng.normal(size=4),
        "w": rng.normal(scale=3.0, size=3),
    }


def random_flat(rng):
    return {
        "x": rng.normal(size=3),
        "x_dot": rng.normal(size=3),
        "x_ddot": rng.normal(scale=2.0, size=3),
        "x_dddot": rng.normal(size=3),
        "x_ddddot": rng.normal(size=3),
        "yaw": rng.uniform(-4, 4),
        "yaw_dot": rng.normal(),
        "yaw_ddot": rng.normal(),
    }


def as_lists(d):
    return {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in d.items()}


def relative_error(ours, expected):
    ours, expected = np.atleast_1d(np.asarray(ours, float)), np.atleast_1d(np.asarray(expected, float))
    return np.max(np.abs(ours - expected)) / np.max(np.abs(expected))


@pytest.mark.parametrize("name", ROTORPY_VEHICLES)
def test_se3_equals_rotorpy(name, rng):
    quad_params = vehicles.get(name)
    oracle = SE3Control(quad_params)
    params = ControllerParams.from_quad_params(quad_params)
    gains = SE3Gains.from_quad_params(quad_params)
    assert (gains.kp_att, gains.kd_att) == (oracle.kp_att, oracle.kd_att)
    worst = dict.fromkeys(KEYS, 0.0)
    for _ in range(250):
        state, flat = random_state(rng), random_flat(rng)
        expected = oracle.update(0.0, state, flat)
        s = as_lists(state)
        ours = se3_command(params, gains, s["x"], s["v"], s["q"], s["w"], as_lists(flat))
        for key in KEYS:
            value = np.asarray(getattr(ours, key), float)
            if key == "cmd_q":  # q and -q are one rotation; we return qw >= 0
                value = value * np.sign(np.dot(value, expected[key]))
            worst[key] = max(worst[key], relative_error(value, expected[key]))
    assert max(worst.values()) < 1e-10, worst


def test_rotorpy_3_0_0_gain_defaults():
    quad_params = vehicles.get("crazyflie")
    del quad_params["kp_att"], quad_params["kd_att"]
    gains = SE3Gains.from_quad_params(quad_params)
    assert (gains.kp_att, gains.kd_att) == (310.0, 57.0)
    assert gains.kp_pos == (6.5, 6.5, 15.0) and gains.kd_pos == (4.0, 4.0, 9.0)
    assert gains.kp_vel == pytest.approx((0.65, 0.65, 1.5), rel=1e-15)


def test_hover_command_is_hover():
    quad_params = vehicles.get("crazyflie")
    params = ControllerParams.from_quad_params(quad_params)
    flat = {"x": (0, 0, 0), "x_dot": (0, 0, 0), "x_ddot": (0, 0, 0), "yaw": 0.0, "yaw_dot": 0.0}
    c = se3_command(params, SE3Gains.from_quad_params(quad_params), (0, 0, 0), (0, 0, 0), (0, 0, 0, 1), (0, 0, 0), flat)
    hover = np.sqrt(quad_params["mass"] * 9.81 / (4 * quad_params["k_eta"]))
    np.testing.assert_allclose(c.cmd_motor_speeds, [hover] * 4, rtol=1e-12)
    np.testing.assert_allclose(c.cmd_q, (0, 0, 0, 1), atol=1e-15)


def test_hexarotor_produces_the_wrench(rng):
    quad_params = vehicles.get("hexarotor")
    params = ControllerParams.from_quad_params(quad_params)
    gains = SE3Gains.from_quad_params(quad_params)
    from rotorfmu.models.multirotor import inertia_and_rotors

    _, positions, directions = inertia_and_rotors(quad_params)
    B = allocation.f_to_TM(positions, directions, quad_params["k_eta"], quad_params["k_m"])
    for _ in range(50):
        s, flat = as_lists(random_state(rng)), as_lists(random_flat(rng))
        c = se3_command(params, gains, s["x"], s["v"], s["q"], s["w"], flat)
        assert len(c.cmd_motor_speeds) == 6
        thrust, moment = allocation.wrench(B, c.cmd_motor_thrusts)
        assert thrust == pytest.approx(c.cmd_thrust, rel=1e-12, abs=1e-12)
        np.testing.assert_allclose(moment, c.cmd_moment, rtol=1e-10, atol=1e-12 * abs(c.cmd_thrust))


def test_se3_on_casadi_symbols(rng):
    """The law builds on SX, equals the float evaluation, and has a finite Jacobian at hover."""
    quad_params = vehicles.get("crazyflie")
    params = ControllerParams.from_quad_params(quad_params)
    gains = SE3Gains.from_quad_params(quad_params)
    x, v, q, w = (ca.SX.sym(n, k) for n, k in (("x", 3), ("v", 3), ("q", 4), ("w", 3)))
    xd, vd, ad = ca.SX.sym("xd", 3), ca.SX.sym("vd", 3), ca.SX.sym("ad", 3)
    yaw, yaw_dot = ca.SX.sym("yaw"), ca.SX.sym("yaw_dot")
    split = lambda s: [s[i] for i in range(s.shape[0])]  # noqa: E731
    flat = {"x": split(xd), "x_dot": split(vd), "x_ddot": split(ad), "yaw": yaw, "yaw_dot": yaw_dot}
    c = se3_command(params, gains, split(x), split(v), split(q), split(w), flat)
    outputs = [ca.vertcat(*getattr(c, k)) if isinstance(getattr(c, k), tuple) else getattr(c, k) for k in KEYS]
    inputs = [x, v, q, w, xd, vd, ad, yaw, yaw_dot]
    fun = ca.Function("se3", inputs, outputs)
    for _ in range(30):
        s, f = as_lists(random_state(rng)), as_lists(random_flat(rng))
        values = fun(s["x"], s["v"], s["q"], s["w"], f["x"], f["x_dot"], f["x_ddot"], f["yaw"], f["yaw_dot"])
        expected = se3_command(params, gains, s["x"], s["v"], s["q"], s["w"], f)
        for key, value in zip(KEYS, values):
            np.testing.assert_allclose(
                np.array(value).ravel(),
                np.atleast_1d(getattr(expected, key)),
                rtol=1e-12,
                atol=1e-12 * np.max(np.abs(getattr(expected, key))),
            )
    state = ca.vertcat(x, v, q, w)
    jac = ca.Function("J", inputs, [ca.jacobian(ca.vertcat(*c.cmd_motor_speeds), state)])
    J = np.array(jac([0.1, 0, 0], [0, 0, 0], [0, 0, 0, 1], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], 0.0, 0.0))
    assert np.all(np.isfinite(J)) and np.abs(J).max() > 0


@pytest.mark.parametrize("rotation", [np.eye(3), np.diag([1, -1, -1]), np.diag([-1, 1, -1]), np.diag([-1, -1, 1])])
def test_quaternion_of_on_symbols_all_branches(rotation, rng):
    from scipy.spatial.transform import Rotation

    M = ca.SX.sym("M", 3, 3)
    fun = ca.Function("q", [M], [ca.vertcat(*quaternion_from_matrix([[M[i, j] for j in range(3)] for i in range(3)]))])
    for _ in range(10):
        R = Rotation.from_rotvec(rng.normal(scale=0.3, size=3)).as_matrix() @ rotation
        q = np.array(fun(R)).ravel()
        np.testing.assert_allclose(q, quaternion_from_matrix(R.tolist()), atol=1e-14)
        np.testing.assert_allclose(np.array(rotation_matrix(q)), R, atol=1e-14)


def test_smooth_signed_sqrt():
    for x in (1e-3, 0.5, 7.0, -2.0):
        assert smooth_signed_sqrt(x, 1e-6) == pytest.approx(signed_sqrt(x), rel=1e-6)
    assert smooth_signed_sqrt(0.0, 1e-3) == 0.0
    assert signed_sqrt(-4.0) == -2.0


def random_control(rng, quad_params):
    n = quad_params["num_rotors"]
    return {
        "cmd_motor_speeds": rng.uniform(0, quad_params["rotor_speed_max"], size=n),
        "cmd_motor_thrusts": rng.normal(scale=quad_params["mass"] * 9.81 / n, size=n),
        "cmd_thrust": rng.uniform(-0.2, 2.0) * quad_params["mass"] * 9.81,
        "cmd_moment": rng.normal(scale=1e-3 * quad_params["mass"] / 0.03, size=3),
        "cmd_w": rng.normal(scale=3.0, size=3),
        "cmd_q": rng.normal(size=4),
        "cmd_v": rng.normal(scale=2.0, size=3),
        "cmd_acc": rng.normal(scale=3.0, size=3) + [0, 0, 9.81],
    }


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("name", ROTORPY_VEHICLES)
def test_control_abstractions_equal_rotorpy(name, mode, rng):
    quad_params = vehicles.get(name)
    oracle = RotorPyMultirotor(quad_params, control_abstraction=mode)
    params = VehicleControlParams.from_quad_params(quad_params)
    worst = 0.0
    for _ in range(100):
        state, control = random_state(rng), random_control(rng, quad_params)
        expected = oracle.get_cmd_motor_speeds(state, control)
        s = as_lists(state)
        ours = cmd_motor_speeds(mode, params, s["v"], s["q"], s["w"], as_lists(control))
        worst = max(worst, relative_error(ours, expected))
    assert worst < 1e-10


def test_control_abstraction_defaults_are_the_vehicles():
    quad_params = vehicles.get("crazyflie")
    for key in ("k_w", "k_v", "kp_att", "kd_att"):
        del quad_params[key]
    params = VehicleControlParams.from_quad_params(quad_params)
    assert (params.k_w, params.k_v, params.kp_att, params.kd_att) == (1.0, 10.0, 3000.0, 360.0)
    with pytest.raises(ValueError, match="cmd_bogus"):
        cmd_motor_speeds("cmd_bogus", params, (0, 0, 0), (0, 0, 0, 1), (0, 0, 0), {})


@pytest.mark.parametrize("mode", MODES[2:])
def test_control_abstractions_on_symbols(mode, rng):
    quad_params = vehicles.get("hummingbird")
    params = VehicleControlParams.from_quad_params(quad_params)
    v, q, w = ca.SX.sym("v", 3), ca.SX.sym("q", 4), ca.SX.sym("w", 3)
    split = lambda s: [s[i] for i in range(s.shape[0])]  # noqa: E731
    control = as_lists(random_control(rng, quad_params))
    control["cmd_thrust"] = abs(control["cmd_thrust"]) + 1.0
    speeds = cmd_motor_speeds(mode, params, split(v), split(q), split(w), control)
    fun = ca.Function("f", [v, q, w], [ca.vertcat(*speeds)])
    s = as_lists(random_state(rng))
    np.testing.assert_allclose(
        np.array(fun(s["v"], s["q"], s["w"])).ravel(),
        cmd_motor_speeds(mode, params, s["v"], s["q"], s["w"], control),
        rtol=1e-12,
    )


def test_takes_flat_outputs_of_our_trajectories(rng):
    from rotorfmu.models.trajectories import Circle3D

    quad_params = vehicles.get("hummingbird")
    params = ControllerParams.from_quad_params(quad_params)
    gains = SE3Gains.from_quad_params(quad_params)
    flat = Circle3D(radius=(1.5, 1.5, 0.3), freq=(0.2, 0.2, 0.1), yaw_bool=True).evaluate(1.7)
    s = as_lists(random_state(rng))
    assert se3_command(params, gains, s["x"], s["v"], s["q"], s["w"], flat) == se3_command(
        params, gains, s["x"], s["v"], s["q"], s["w"], flat.as_dict()
    )


def test_closed_loop_tracks_the_circle():
    """With our rigid body and motors (RK4, exact motor lag) the controller flies RotorPy's benchmark circle."""
    from rotorfmu.models import motors
    from rotorfmu.models.multirotor import MultirotorParams, hover_rotor_speed, step
    from rotorfmu.models.trajectories import Circle3D

    quad_params = vehicles.get("crazyflie")
    body = MultirotorParams.from_quad_params(quad_params)
    params = ControllerParams.from_quad_params(quad_params)
    gains = SE3Gains.from_quad_params(quad_params)
    traj = Circle3D(radius=(1.5, 1.5, 0.0), freq=(2.5 / (2 * np.pi * 1.5),) * 2 + (0.0,))
    x, v, q, w = (1.5, 0.0, 0.0), (0.0, 2.5, 0.0), (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0)
    speeds = [hover_rotor_speed(body)] * 4
    h, tau = 0.01, quad_params["tau_m"]
    errors = []
    for k in range(500):
        flat = traj.evaluate(k * h)
        errors.append(np.linalg.norm(np.subtract(x, flat.x)))
        cmd = se3_command(params, gains, x, v, q, w, flat).cmd_motor_speeds
        target = [motors.clipped_command(c, 0.0, quad_params["rotor_speed_max"]) for c in cmd]
        speeds_dot = [motors.motor_derivative(s, c, tau) for s, c in zip(speeds, target)]
        x, v, q, w = step(body, x, v, q, w, speeds, speeds_dot, (0.0, 0.0, 0.0), h, tau, motors.FIRST_ORDER_LAG)
        speeds = [motors.motor_step(s, c, tau, h) for s, c in zip(speeds, target)]
    assert max(errors) < 0.3 and max(errors[300:]) < 0.12  # 9.5 cm: no jerk feed-forward, 72 ms motors
