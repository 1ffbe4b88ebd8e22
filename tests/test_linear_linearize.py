"""Linear models against analytic hover physics and central differences of RotorPy."""

import math

import control
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rotorfmu import vehicles
from rotorfmu.linear import OperatingPoint, allocation_matrix, jacobians, linearize, trim, wind_input_matrix
from rotorfmu.linear.symbolic import RIGID_STATES

G = 9.81


def test_crazyflie_hover_eigenvalues_match_the_analytic_values():
    """control.md section 2: rotor drag damps v and w; the motors lag; six integrators."""
    qp = vehicles.get("crazyflie")
    m, kd, kz, tau = qp["mass"], qp["k_d"], qp["k_z"], qp["tau_m"]
    d = float(np.linalg.norm(qp["rotor_pos"]["r1"]))
    op = trim("crazyflie")
    omega0 = math.sqrt(m * G / (4 * qp["k_eta"]))
    analytic = np.sort(
        np.array(
            [-4 * kd * omega0 / m] * 2  # vx, vy
            + [-4 * kz * omega0 / m]  # vz
            + [-2 * omega0 * kz * d**2 / qp["Ixx"]] * 2  # wx, wy (Ixx = Iyy)
            + [-4 * omega0 * kd * d**2 / qp["Izz"]]  # wz
            + [-1 / tau] * 4  # motors
            + [0.0] * 6
        )
    )  # x, y, z, roll, pitch, yaw
    numeric = np.linalg.eigvals(linearize("crazyflie", op).A)
    assert np.max(np.abs(numeric.imag)) < 1e-9
    numeric = np.sort(numeric.real)
    nonzero = analytic != 0
    np.testing.assert_allclose(numeric[nonzero], analytic[nonzero], rtol=1e-6)
    np.testing.assert_allclose(numeric[~nonzero], 0.0, atol=1e-9)


def test_state_and_input_names_and_sizes():
    op = trim("hexarotor")
    full = linearize("hexarotor", op)
    assert full.nstates == 18 and full.ninputs == 6 and full.noutputs == 18
    assert list(full.state_labels[:12]) == list(RIGID_STATES)
    assert full.state_labels[12:] == [f"rotor_speed{i}" for i in range(1, 7)]
    assert full.input_labels == [f"cmd_rotor_speed{i}" for i in range(1, 7)]
    rigid = linearize("hexarotor", op, motors=False, inputs="wrench", wind_input=True, outputs=["z", "yaw"])
    assert rigid.nstates == 12
    assert rigid.input_labels == ["thrust", "Mx", "My", "Mz", "wind_x", "wind_y", "wind_z"]
    assert rigid.output_labels == ["z", "yaw"]
    with pytest.raises(ValueError, match="unknown output"):
        linearize("hexarotor", op, outputs=["altitude"])


def test_wrench_inputs_at_hover_are_one_over_mass_and_inertia():
    qp = vehicles.get("crazyflie")
    sys = linearize("crazyflie", trim("crazyflie"), motors=False, inputs="wrench")
    B = sys.B
    idx = {s: i for i, s in enumerate(sys.state_labels)}
    assert B[idx["vz"], 0] == pytest.approx(1 / qp["mass"], rel=1e-12)
    assert B[idx["wx"], 1] == pytest.approx(1 / qp["Ixx"], rel=1e-12)
    assert B[idx["wy"], 2] == pytest.approx(1 / qp["Iyy"], rel=1e-12)
    assert B[idx["wz"], 3] == pytest.approx(1 / qp["Izz"], rel=1e-12)
    B_expected = np.zeros_like(B)
    B_expected[idx["vz"], 0] = 1 / qp["mass"]
    B_expected[idx["wx"], 1], B_expected[idx["wy"], 2], B_expected[idx["wz"], 3] = (
        1 / qp["Ixx"],
        1 / qp["Iyy"],
        1 / qp["Izz"],
    )
    np.testing.assert_allclose(B, B_expected, atol=1e-9 * np.abs(B).max())


def test_hover_allocation_is_2_k_eta_omega0_times_f_to_TM():
    from rotorfmu.models.allocation import f_to_TM

    qp = vehicles.get("hummingbird")
    op = trim("hummingbird")
    p = list(qp["rotor_pos"].values())
    expected = (
        2 * qp["k_eta"] * op.rotor_speeds[0] * np.array(f_to_TM(p, qp["rotor_directions"], qp["k_eta"], qp["k_m"]))
    )
    np.testing.assert_allclose(allocation_matrix("hummingbird", op), expected, rtol=1e-12, atol=1e-18)


def test_wind_enters_as_minus_the_velocity_columns():
    """Forces depend on v - wind only, so B_w = -A[:, v] below the position rows (dx/dt = v
    sees no wind); and a headwind hover linearises exactly like forward flight."""
    op = trim("hummingbird", velocity=(4, 1, 0), yaw=0.5)
    J = jacobians("hummingbird", op)
    np.testing.assert_array_equal(J.B_w[0:3], 0.0)
    np.testing.assert_allclose(J.B_w[3:], -J.A[3:, 3:6], rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(wind_input_matrix("hummingbird", op), J.B_w)
    hover = trim("hummingbird", wind=(-4, -1, 0), yaw=0.5)
    np.testing.assert_allclose(jacobians("hummingbird", hover).A, J.A, rtol=1e-10, atol=1e-12)


# ---------------------------------------------------------------- rotorpy oracle


def _rotorpy_minimal_derivative(vehicle, s, u, wind, motors):
    """RotorPy's _s_dot_fn in the minimal coordinates [x, v, roll, pitch, yaw, w, (rotor speeds)].

    The Euler rates come from the textbook ZYX kinematics, written here independently:
    roll' = p + (q sin(roll) + r cos(roll)) tan(pitch), pitch' = q cos(roll) - r sin(roll),
    yaw' = (q sin(roll) + r cos(roll)) / cos(pitch).
    """
    x, v, euler, w = s[0:3], s[3:6], s[6:9], s[9:12]
    speeds = s[12:] if motors else u
    q = Rotation.from_euler("ZYX", [euler[2], euler[1], euler[0]]).as_quat()
    s_rotorpy = np.concatenate([x, v, q, w, wind, speeds])
    s_dot = vehicle._s_dot_fn(0.0, s_rotorpy, u if motors else speeds)
    roll, pitch = euler[0], euler[1]
    p, qr, r = w
    euler_dot = [
        p + (qr * math.sin(roll) + r * math.cos(roll)) * math.tan(pitch),
        qr * math.cos(roll) - r * math.sin(roll),
        (qr * math.sin(roll) + r * math.cos(roll)) / math.cos(pitch),
    ]
    parts = [s_dot[0:3], s_dot[3:6], euler_dot, s_dot[10:13]] + ([s_dot[16:]] if motors else [])
    return np.concatenate(parts)


def _central_differences(f, z, relative_step=1e-6):
    columns = []
    for i in range(len(z)):
        h = relative_step * max(1.0, abs(z[i]))
        up, down = z.copy(), z.copy()
        up[i] += h
        down[i] -= h
        columns.append((f(up) - f(down)) / (2 * h))
    return np.array(columns).T


def _generic_point(rng):
    """Not a trim: tilted, yawed, rotating, unequal rotor speeds, in wind."""
    euler = np.array([0.2, -0.3, 1.0])
    return OperatingPoint(
        x=np.array([1.0, -2.0, 3.0]),
        v=np.array([2.0, -1.0, 0.5]),
        q=Rotation.from_euler("ZYX", euler[::-1]).as_quat(),
        w=np.array([0.5, -0.3, 0.8]),
        rotor_speeds=np.array([450.0, 480.0, 500.0, 430.0]),
        wind=np.array([1.0, 0.5, -0.2]),
        euler=euler,
        vehicle="hummingbird",
        method="given",
    )


POINTS = {
    "crazyflie hover": ("crazyflie", lambda: trim("crazyflie")),
    "hummingbird forward flight in wind": (
        "hummingbird",
        lambda: trim("hummingbird", velocity=(5, 1, 0), wind=(1, -0.5, 0.2), yaw=0.3),
    ),
    "hummingbird generic state": ("hummingbird", lambda: _generic_point(None)),
}


@pytest.mark.parametrize("motors", [True, False], ids=["16 states", "12 states"])
@pytest.mark.parametrize("point", sorted(POINTS))
def test_jacobians_match_central_differences_of_rotorpy(point, motors):
    from rotorpy.vehicles.multirotor import Multirotor

    name, make = POINTS[point]
    op = make()
    vehicle = Multirotor(vehicles.get(name))
    J = jacobians(name, op, motors=motors)
    s0, u0, wind0 = op.state(motors=motors), op.rotor_speeds.copy(), op.wind.copy()

    f0 = _rotorpy_minimal_derivative(vehicle, s0, u0, wind0, motors)
    np.testing.assert_allclose(J.state_derivative, f0, rtol=1e-12, atol=1e-12 * np.abs(f0).max())

    A_fd = _central_differences(lambda s: _rotorpy_minimal_derivative(vehicle, s, u0, wind0, motors), s0)
    B_fd = _central_differences(lambda u: _rotorpy_minimal_derivative(vehicle, s0, u, wind0, motors), u0)
    W_fd = _central_differences(lambda w: _rotorpy_minimal_derivative(vehicle, s0, u0, w, motors), wind0)
    for exact, fd in ((J.A, A_fd), (J.B, B_fd), (J.B_w, W_fd)):
        scale = np.abs(fd).max(axis=0, keepdims=True)  # per column
        assert np.max(np.abs(exact - fd) / np.maximum(scale, 1e-300)) < 5e-7  # measured <= 6.3e-8


def test_euler_kinematics_used_by_the_oracle_agree_with_rotorpys_quaternion_rate():
    from rotorpy.vehicles.multirotor import quat_dot

    euler = np.array([0.2, -0.3, 1.0])
    w = np.array([0.5, -0.3, 0.8])
    roll, pitch = euler[0], euler[1]
    p, qr, r = w
    euler_dot = np.array(
        [
            p + (qr * math.sin(roll) + r * math.cos(roll)) * math.tan(pitch),
            qr * math.cos(roll) - r * math.sin(roll),
            (qr * math.sin(roll) + r * math.cos(roll)) / math.cos(pitch),
        ]
    )

    def quat(e):
        return Rotation.from_euler("ZYX", e[::-1]).as_quat()

    h = 1e-6
    q_dot = (quat(euler + h * euler_dot) - quat(euler - h * euler_dot)) / (2 * h)
    np.testing.assert_allclose(q_dot, quat_dot(quat(euler), w), atol=1e-9)


def test_linearisation_is_a_control_statespace_with_zero_feedthrough():
    sys = linearize("crazyflie", trim("crazyflie"))
    assert isinstance(sys, control.StateSpace) and sys.isctime()
    assert not np.any(sys.D)
