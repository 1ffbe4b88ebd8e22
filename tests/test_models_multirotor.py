"""The rigid-body and motor equations against RotorPy 3.0.0 and analytic physics."""

import casadi as ca
import numpy as np
import pytest
from rotorpy.vehicles.multirotor import Multirotor as RotorPyMultirotor

from rotorfmu import vehicles
from rotorfmu.models import checks, motors
from rotorfmu.models.multirotor import MultirotorParams, hover_rotor_speed, rigid_body_derivative, step
from rotorfmu.models.rotation import quaternion_from_matrix, rotation_matrix

ROTORPY_VEHICLES = ["crazyflie", "crazyflie_brushless", "hummingbird"]


def random_state(rng, quad_params):
    """A RotorPy 20-element state: x, v, q (not unit), w, wind, rotor speeds."""
    return np.concatenate(
        [
            rng.normal(size=3),
            rng.normal(scale=3.0, size=3),
            rng.normal(size=4),
            rng.normal(scale=5.0, size=3),
            rng.normal(scale=3.0, size=3),
            rng.uniform(0.0, quad_params["rotor_speed_max"], size=4),
        ]
    )


def our_state_derivative(params, quad_params, s, cmd):
    x_dot, v_dot, q_dot, w_dot = rigid_body_derivative(params, s[3:6], s[6:10], s[10:13], s[16:20], s[13:16])
    rotor_dot = [motors.motor_derivative(s[16 + i], cmd[i], quad_params["tau_m"]) for i in range(4)]
    return np.array([*x_dot, *v_dot, *q_dot, *w_dot, 0.0, 0.0, 0.0, *rotor_dot])


@pytest.mark.parametrize("name", ROTORPY_VEHICLES)
@pytest.mark.parametrize("aero", [True, False])
def test_derivative_equals_rotorpy(name, aero, rng):
    quad_params = vehicles.get(name)
    oracle = RotorPyMultirotor(quad_params, aero=aero)
    params = MultirotorParams.from_quad_params(quad_params, aero=aero)
    for _ in range(150):
        s = random_state(rng, quad_params)
        cmd = rng.uniform(0.0, quad_params["rotor_speed_max"], size=4)
        expected = oracle._s_dot_fn(0.0, s, cmd)
        ours = our_state_derivative(params, quad_params, s, cmd)
        np.testing.assert_allclose(ours, expected, rtol=1e-12, atol=1e-12 * np.max(np.abs(expected)))


@pytest.mark.parametrize("name", list(vehicles.VEHICLES))
def test_hover_rotor_speed_holds_the_vehicle(name):
    quad_params = vehicles.get(name)
    params = MultirotorParams.from_quad_params(quad_params)
    omega = hover_rotor_speed(params)
    n = quad_params["num_rotors"]
    assert omega == pytest.approx(np.sqrt(quad_params["mass"] * 9.81 / (n * quad_params["k_eta"])), rel=1e-15)
    _, v_dot, q_dot, w_dot = rigid_body_derivative(params, (0, 0, 0), (0, 0, 0, 1), (0, 0, 0), [omega] * n, (0, 0, 0))
    assert np.max(np.abs(v_dot)) < 1e-12
    assert np.max(np.abs(w_dot)) < 1e-9
    assert omega < quad_params["rotor_speed_max"]


def test_hexarotor_hovers_for_ten_seconds():
    quad_params = vehicles.get("hexarotor")
    params = MultirotorParams.from_quad_params(quad_params)
    omega = [hover_rotor_speed(params)] * 6
    x, v, q, w = (0.0, 0.0, 1.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0)
    for _ in range(1000):
        x, v, q, w = step(
            params, x, v, q, w, omega, [0.0] * 6, (0.0, 0.0, 0.0), 0.01, quad_params["tau_m"], motors.FIRST_ORDER_LAG
        )
    assert np.linalg.norm(np.subtract(x, (0.0, 0.0, 1.0))) < 1e-9
    assert np.linalg.norm(w) < 1e-9


def test_hexarotor_yaws_on_unbalanced_spin_directions():
    """More speed on the +1 rotors yaws the body positively: the six yaw moments add up."""
    quad_params = vehicles.get("hexarotor")
    params = MultirotorParams.from_quad_params(quad_params)
    omega0 = hover_rotor_speed(params)
    delta = 5.0
    speeds = [omega0 + delta * d for d in quad_params["rotor_directions"]]
    _, _, _, w_dot = rigid_body_derivative(params, (0, 0, 0), (0, 0, 0, 1), (0, 0, 0), speeds, (0, 0, 0))
    expected_moment = sum(d * quad_params["k_m"] * s * s for d, s in zip(quad_params["rotor_directions"], speeds))
    assert w_dot[2] == pytest.approx(expected_moment / quad_params["Izz"], rel=1e-9)
    assert abs(w_dot[0]) < 1e-9 and abs(w_dot[1]) < 1e-9


def test_full_inertia_tensor_gyroscopic_term(rng):
    """dw/dt = J^-1 (M - w x J w) with off-diagonal products of inertia."""
    quad_params = vehicles.get("hummingbird")
    quad_params.update(Ixy=2e-4, Ixz=-1e-4, Iyz=3e-4)
    params = MultirotorParams.from_quad_params(quad_params, aero=False)
    J = np.array(params.inertia)
    w = rng.normal(size=3)
    omega = [hover_rotor_speed(params)] * 4
    _, _, _, w_dot = rigid_body_derivative(params, (0, 0, 0), (0, 0, 0, 1), w, omega, (0, 0, 0))
    np.testing.assert_allclose(w_dot, np.linalg.solve(J, -np.cross(w, J @ w)), rtol=1e-10, atol=1e-14)


def test_same_function_on_casadi_symbols(rng):
    """The derivative evaluated on SX symbols equals the float evaluation: one copy of the dynamics."""
    quad_params = vehicles.get("hummingbird")
    params = MultirotorParams.from_quad_params(quad_params)
    v, q, w, omega, wind = (ca.SX.sym(n, k) for n, k in (("v", 3), ("q", 4), ("w", 3), ("o", 4), ("wind", 3)))
    out = rigid_body_derivative(
        params,
        [v[i] for i in range(3)],
        [q[i] for i in range(4)],
        [w[i] for i in range(3)],
        [omega[i] for i in range(4)],
        [wind[i] for i in range(3)],
    )
    f = ca.Function("f", [v, q, w, omega, wind], [ca.vertcat(*[c for part in out for c in part])])
    for _ in range(20):
        s = random_state(rng, quad_params)
        numeric = np.concatenate(
            [
                np.asarray(part, dtype=float)
                for part in rigid_body_derivative(params, s[3:6], s[6:10], s[10:13], s[16:20], s[13:16])
            ]
        )
        symbolic = f(s[3:6], s[6:10], s[10:13], s[16:20], s[13:16]).full().ravel()
        np.testing.assert_allclose(symbolic, numeric, rtol=1e-13, atol=1e-13 * np.max(np.abs(numeric)))
    jac = ca.Function("J", [v, q, w, omega, wind], [ca.jacobian(f(v, q, w, omega, wind), v)])
    at_hover = jac([0, 0, 0], [0, 0, 0, 1], [0, 0, 0], [469.2] * 4, [0, 0, 0]).full()
    assert np.all(np.isfinite(at_hover)), "the drag's derivative at zero airspeed must not be NaN"


def test_rk4_step_matches_rotorpy_tight_integration():
    """One 10 ms step of the rigid body with the exact motor coupling against RotorPy's joint state."""
    quad_params = vehicles.get("crazyflie")
    tight = {"method": "RK45", "rtol": 1e-12, "atol": 1e-14}
    oracle = RotorPyMultirotor(quad_params, integrator_kwargs=tight)
    params = MultirotorParams.from_quad_params(quad_params)
    state = {
        "x": np.array([0.1, -0.2, 1.0]),
        "v": np.array([1.0, 2.5, -0.3]),
        "q": np.array([0.05, -0.02, 0.1, 1.0]) / np.linalg.norm([0.05, -0.02, 0.1, 1.0]),
        "w": np.array([0.3, -0.5, 0.2]),
        "wind": np.array([1.0, -0.5, 0.2]),
        "rotor_speeds": np.array([1700.0, 1800.0, 1750.0, 1900.0]),
    }
    cmd = np.array([2000.0, 1600.0, 1850.0, 1700.0])
    expected = oracle.step({k: val.copy() for k, val in state.items()}, {"cmd_motor_speeds": cmd}, 0.01)
    speeds_dot = (cmd - state["rotor_speeds"]) / quad_params["tau_m"]
    x, v, q, w = step(
        params,
        state["x"],
        state["v"],
        state["q"],
        state["w"],
        state["rotor_speeds"],
        speeds_dot,
        state["wind"],
        0.01,
        quad_params["tau_m"],
        motors.FIRST_ORDER_LAG,
        substeps=4,
    )
    np.testing.assert_allclose(x, expected["x"], atol=1e-10)
    np.testing.assert_allclose(v, expected["v"], atol=1e-8)
    np.testing.assert_allclose(q, expected["q"], atol=1e-9)
    np.testing.assert_allclose(w, expected["w"], atol=1e-7)
    omega_end = [motors.motor_step(s, c, quad_params["tau_m"], 0.01) for s, c in zip(state["rotor_speeds"], cmd)]
    np.testing.assert_allclose(omega_end, expected["rotor_speeds"], rtol=1e-10)


def test_couplings_order_of_accuracy():
    """Zero-order hold is the worst, linear better, the first-order lag exact for the motor."""
    quad_params = vehicles.get("crazyflie")
    params = MultirotorParams.from_quad_params(quad_params)
    tau = quad_params["tau_m"]
    omega0, cmd = [1700.0, 1800.0, 1750.0, 1900.0], [2000.0, 1600.0, 1850.0, 1700.0]
    omega_dot = [(c - o) / tau for o, c in zip(omega0, cmd)]
    reference = step(
        params,
        (0, 0, 0),
        (1, 0, 0),
        (0, 0, 0, 1),
        (0, 0, 0),
        omega0,
        omega_dot,
        (0, 0, 0),
        0.01,
        tau,
        motors.FIRST_ORDER_LAG,
        substeps=64,
    )
    errors = []
    for coupling in (motors.ZERO_ORDER_HOLD, motors.LINEAR, motors.FIRST_ORDER_LAG):
        w = step(
            params,
            (0, 0, 0),
            (1, 0, 0),
            (0, 0, 0, 1),
            (0, 0, 0),
            omega0,
            omega_dot,
            (0, 0, 0),
            0.01,
            tau,
            coupling,
            substeps=64,
        )[3]
        errors.append(np.linalg.norm(np.subtract(w, reference[3])))
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-12


def test_rotation_matrix_roundtrip(rng):
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        R = np.array(rotation_matrix(q))
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
        back = np.array(quaternion_from_matrix(R))
        assert min(np.linalg.norm(back - q), np.linalg.norm(back + q)) < 1e-12


@pytest.mark.parametrize(
    "change, culprit",
    [
        ({"mass": -1.0}, "mass"),
        ({"k_d": float("nan")}, "k_d"),
        ({"Ixy": 1.0}, "inertia"),
        ({"rotor_speed_max": -5.0}, "rotor_speed_max"),
        ({"num_rotors": 6}, "num_rotors"),
        ({"tau_m": 0.0}, "tau_m"),
    ],
)
def test_checks_name_the_culprit(change, culprit):
    quad_params = vehicles.get("crazyflie")
    quad_params.update(change)
    with pytest.raises(checks.ParameterError) as error:
        checks.multirotor(quad_params)
    message = str(error.value)
    assert message.startswith(culprit)
    assert "violates" in message


@pytest.mark.parametrize("name", list(vehicles.VEHICLES))
def test_shipped_vehicles_pass_the_checks(name):
    checks.multirotor(vehicles.get(name))


def test_vehicles_carry_rotorpy_values():
    from rotorpy.vehicles.crazyflie_params import quad_params as rp_crazyflie
    from rotorpy.vehicles.crazyfliebrushless_params import quad_params as rp_brushless
    from rotorpy.vehicles.hummingbird_params import quad_params as rp_hummingbird

    for ours, theirs in (
        (vehicles.crazyflie, rp_crazyflie),
        (vehicles.crazyflie_brushless, rp_brushless),
        (vehicles.hummingbird, rp_hummingbird),
    ):
        assert set(ours) == set(theirs)
        for key, value in theirs.items():
            if isinstance(value, dict):
                for rotor in value:
                    np.testing.assert_array_equal(ours[key][rotor], value[rotor])
            else:
                np.testing.assert_array_equal(ours[key], value)


def test_ground_contact_equals_rotorpys_handler(rng):
    """After a step on the ground: z = 0, no downward speed, damped v_xy, w = 0, level at RotorPy's heading."""
    from scipy.spatial.transform import Rotation

    from rotorfmu.models.multirotor import ground_contact

    oracle = RotorPyMultirotor(vehicles.get("crazyflie"), enable_ground=True)
    for _ in range(50):
        q = Rotation.random(random_state=int(rng.integers(1 << 31))).as_quat()
        state = {
            "x": np.array([0.3, -0.2, 0.0005]),
            "v": rng.normal(size=3),
            "q": q.copy(),
            "w": rng.normal(size=3),
            "wind": np.zeros(3),
            "rotor_speeds": np.zeros(4),
        }
        x, v, q_level, w = ground_contact(state["x"], state["v"], q, oracle.ground_friction_beta)
        expected = oracle._handle_vehicle_on_ground({k: np.array(val, dtype=float) for k, val in state.items()})
        expected = expected if expected is not None else state
        np.testing.assert_allclose(x, expected["x"], atol=1e-15)
        np.testing.assert_allclose(v, expected["v"], atol=1e-15)
        assert (
            min(np.abs(np.subtract(q_level, expected["q"])).max(), np.abs(np.add(q_level, expected["q"])).max()) < 1e-12
        )
        np.testing.assert_array_equal(w, np.zeros(3))


def test_ground_normal_force_cancels_a_net_downward_force():
    params = MultirotorParams.from_quad_params(vehicles.get("crazyflie"))
    _, v_dot, _, _ = rigid_body_derivative(
        params, (0, 0, 0), (0, 0, 0, 1), (0, 0, 0), [1000.0] * 4, (0, 0, 0), on_ground=True
    )
    assert v_dot[2] == 0.0
    _, v_dot, _, _ = rigid_body_derivative(
        params, (0, 0, 0), (0, 0, 0, 1), (0, 0, 0), [2400.0] * 4, (0, 0, 0), on_ground=True
    )
    assert v_dot[2] > 0.0  # thrust beyond the weight lifts off
