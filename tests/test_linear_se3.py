"""RotorPy's SE(3) controller closed around the linear model: control.md's figures, and the
linear prediction against RotorPy's own SE3Control flying RotorPy's Multirotor."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rotorfmu import vehicles
from rotorfmu.linear import analysis, trim
from rotorfmu.linear.se3_closed_loop import se3_closed_loop, se3_gain


@pytest.fixture(scope="module")
def hover():
    return trim("crazyflie")


def test_se3_position_gains_are_rotorpys(hover):
    """d thrust/dz = m kp_z, d thrust/dvz = m kd_z, d My/dpitch = Iyy kp_att, d My/dwy = Iyy kd_att."""
    qp = vehicles.get("crazyflie")
    K = se3_gain("crazyflie", hover)
    m, Iyy = qp["mass"], qp["Iyy"]
    assert K[0, 2] == pytest.approx(m * 15.0) and K[0, 5] == pytest.approx(m * 9.0)
    assert K[2, 7] == pytest.approx(Iyy * qp["kp_att"]) and K[2, 10] == pytest.approx(Iyy * qp["kd_att"])
    np.testing.assert_array_equal(K[:, 12:], 0.0)


def test_se3_closed_loop_poles_match_control_md(hover):
    _, design = se3_closed_loop("crazyflie", hover)
    expected = [-1.76 + 3.66j] * 2 + [-2.02, -2.34, -2.34, -5.75, -6.02 + 8.18j] + [-4.31 + 26.6j] * 2 + [-4.30 + 27.0j]
    upper = sorted((p for p in design.poles if p.imag >= 0), key=lambda p: (p.real, p.imag))
    assert len(upper) == len(expected)
    for p in expected:
        assert min(abs(p - q) for q in upper) < 0.06


@pytest.mark.parametrize(
    "dt, pm, lower, upper", [(None, 16.6, 0.121, math.inf), (0.01, 9.1, 0.124, 2.23), (0.002, 15.1, None, 11.1)]
)
def test_se3_attitude_margins_match_control_md_and_the_eigenvalue_sweep(hover, dt, pm, lower, upper):
    plant, design = se3_closed_loop("crazyflie", hover, dt=dt)
    m = analysis.margins(analysis.loop_at_input(plant, design.K, "My"))
    sweep = analysis.gain_range_by_eigenvalues(plant, design.K, "My")
    assert m.phase_margin == pytest.approx(pm, abs=0.05)
    assert m.phase_margin == pytest.approx(analysis.phase_margin_by_eigenvalues(plant, design.K, "My"), abs=1e-3)
    assert m.lower_gain == pytest.approx(sweep[0], rel=1e-6)
    if lower is not None:
        assert m.lower_gain == pytest.approx(lower, abs=0.001)
    if upper == math.inf:
        assert m.upper_gain == sweep[1] == math.inf
    else:
        assert m.upper_gain == pytest.approx(upper, rel=0.005)  # control.md gives 3 digits
        assert m.upper_gain == pytest.approx(sweep[1], rel=1e-6)


def test_se3_refuses_an_operating_point_off_hover():
    with pytest.raises(ValueError, match="hover in still air"):
        se3_closed_loop("crazyflie", trim("crazyflie", velocity=(1, 0, 0)))


def test_linear_se3_loop_predicts_rotorpys_nonlinear_flight(hover):
    """RotorPy SE3Control + Multirotor at 100 Hz from a 0.1 m x offset (control.md: 2.9e-5 m, 0.005 deg)."""
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.vehicles.multirotor import Multirotor

    qp = vehicles.get("crazyflie")
    dt, steps = 0.01, 300
    plant, design = se3_closed_loop("crazyflie", hover, dt=dt)
    Acl = np.asarray(design.closed_loop.A)
    controller = SE3Control(qp)
    vehicle = Multirotor(
        qp, initial_state=hover.rotorpy_state(), integrator_kwargs={"method": "RK45", "rtol": 1e-10, "atol": 1e-12}
    )
    flat = {
        "x": np.zeros(3),
        "x_dot": np.zeros(3),
        "x_ddot": np.zeros(3),
        "x_dddot": np.zeros(3),
        "x_ddddot": np.zeros(3),
        "yaw": 0.0,
        "yaw_dot": 0.0,
        "yaw_ddot": 0.0,
    }
    state = hover.rotorpy_state()
    state["x"] = np.array([0.1, 0.0, 0.0])
    s0 = hover.state()

    def minimal(state):
        yaw, pitch, roll = Rotation.from_quat(state["q"]).as_euler("ZYX")
        return np.concatenate([state["x"], state["v"], [roll, pitch, yaw], state["w"], state["rotor_speeds"]])

    linear = minimal(state) - s0
    worst_x = worst_pitch = 0.0
    for _ in range(steps):
        deviation = minimal(state) - s0
        worst_x = max(worst_x, abs(deviation[0] - linear[0]))
        worst_pitch = max(worst_pitch, abs(deviation[7] - linear[7]))
        command = controller.update(0.0, state, flat)["cmd_motor_speeds"]
        state = vehicle.step(state, {"cmd_motor_speeds": command}, dt)
        linear = Acl @ linear
    assert worst_x < 1e-4
    assert math.degrees(worst_pitch) < 0.02
