"""The closed-loop FMUs of issue 4 (and the LinearController), through fmpy, against independent truth.

Truth is RotorPy 3.0.0 where RotorPy is right (controller, control abstractions,
trajectories, deterministic winds, the noise-free IMU at the centre of mass), else the
equations in rotorfmu.models driven by the same random numbers, fmpy's validator, and
the FMI state functions.
"""

import math
import random

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from rotorpy.controllers.quadrotor_control import SE3Control
from rotorpy.sensors.imu import Imu as RotorPyImu
from rotorpy.trajectories.circular_traj import ThreeDCircularTraj
from rotorpy.trajectories.hover_traj import HoverTraj
from rotorpy.trajectories.lissajous_traj import TwoDLissajous
from rotorpy.trajectories.speed_traj import ConstantSpeed as RotorPyConstantSpeed
from rotorpy.vehicles.multirotor import Multirotor as RotorPyMultirotor
from rotorpy.wind.default_winds import ConstantWind, LadderWind, SinusoidWind
from rotorpy.wind.spatial_winds import WindTunnel

from rotorfmu import build, vehicles
from rotorfmu.linear import trim
from rotorfmu.linear.controller import LinearStateFeedback
from rotorfmu.linear.export import hover_lqr, parameter_set, read_gain
from rotorfmu.models import imu as imu_model
from rotorfmu.models.minsnap import MinSnapTrajectory
from rotorfmu.models.mocap import perturb_attitude
from rotorfmu.models.se3_control import ControllerParams, SE3Gains, se3_command
from rotorfmu.models.wind import DrydenTurbulence
from rotorfmu.parameters.ssv import controller_parameter_set
from support.fmi import Instance, problems

NEW = ("SE3Controller", "ControlAbstraction", "Trajectory", "Wind", "IMU", "Mocap", "LinearController")
H = 0.01
FMI2_ERROR = 3


@pytest.fixture(scope="session")
def fmus():
    """Every FMU, built into fmus/build/ once (rebuilt only when its sources change)."""
    return build.build_all()


def random_state(rng, scale=1.0):
    q = rng.normal(size=4)
    return {
        "x": rng.normal(size=3) * scale,
        "v": rng.normal(size=3) * scale,
        "q": q / np.linalg.norm(q),
        "w": rng.normal(size=3) * scale,
    }


def random_flat(rng):
    return {
        "x": rng.normal(size=3),
        "x_dot": rng.normal(size=3),
        "x_ddot": rng.normal(size=3),
        "x_dddot": rng.normal(size=3),
        "x_ddddot": rng.normal(size=3),
        "yaw": rng.uniform(-3, 3),
        "yaw_dot": rng.normal(),
        "yaw_ddot": rng.normal(),
    }


def set_flat(inst, flat):
    inst.set(**{f"flat_{k}": (v if np.ndim(v) else float(v)) for k, v in flat.items()})


def controller_values(vehicle):
    return controller_parameter_set(vehicle).as_dict()


def by_name(inst, values):
    """Set a {structured name: value} dict (as from an .ssv) on an instance in initialisation mode."""
    for name, value in values.items():
        inst.set(**{name: value}) if name in inst.variables else None
    return inst


# --- every FMU -------------------------------------------------------------------------


@pytest.mark.parametrize("name", NEW)
def test_fmu_passes_fmpy_validation_with_zero_problems(fmus, name):
    assert problems(fmus[name]) == []


def test_feedthrough_dependencies_order_the_loop(fmus):
    """The dependencies a master orders by: exactly the inputs each output reads."""
    from fmpy import read_model_description

    def deps(name, output):
        md = read_model_description(str(fmus[name]))
        unknown = next(u for u in md.outputs if u.variable.name == output)
        return {d.name.split("[")[0] for d in unknown.dependencies}

    assert deps("SE3Controller", "cmd_motor_speeds[1]") == {
        "x",
        "v",
        "q",
        "w",
        "flat_x",
        "flat_x_dot",
        "flat_x_ddot",
        "flat_yaw",
        "flat_yaw_dot",
    }
    assert deps("SE3Controller", "cmd_v[2]") == {"x", "flat_x", "flat_x_dot"}
    assert deps("Trajectory", "x[1]") == set() and deps("Trajectory", "yaw_ddot") == set()
    assert deps("Wind", "wind[3]") == {"x"}
    assert deps("IMU", "accel[1]") == {"q", "w", "v_dot", "w_dot"} and deps("IMU", "gyro[1]") == {"w"}
    assert deps("Mocap", "q_measured[4]") == {"q"}
    assert deps("LinearController", "cmd_motor_speeds[1]") == {"x", "v", "q", "w", "rotor_speeds"}
    assert "x" not in deps("ControlAbstraction", "motor_speeds_command[1]")


@pytest.mark.parametrize(
    "name, parameters, message",
    [
        ("SE3Controller", {"kp_pos[2]": -1.0}, "kp_pos[2] = -1.0 violates kp_pos[2] >= 0"),
        ("SE3Controller", {"kd_att": -57.0}, "kd_att = -57.0 violates kd_att >= 0"),
        ("SE3Controller", {"mass": 0.0}, "mass = 0.0 violates mass > 0"),
        ("SE3Controller", {"rotor_pos": [0.0] * 12}, "violates the rotors can make every thrust and moment"),
        ("SE3Controller", {"num_rotors": 6}, "num_rotors = 6 violates num_rotors matches the rotor geometry"),
        (
            "ControlAbstraction",
            {"control_abstraction": 7},
            "control_abstraction = 7 violates 0 <= control_abstraction <= 6",
        ),
        ("ControlAbstraction", {"k_w": -1.0}, "k_w = -1.0 violates k_w >= 0"),
        ("Trajectory", {"kind": 5}, "kind = 5 violates 0 <= kind <= 4"),
        ("Trajectory", {"kind": 4, "num_waypoints": 33}, "num_waypoints = 33 violates 1 <= num_waypoints <= 32"),
        ("Trajectory", {"kind": 4, "num_waypoints": 0}, "num_waypoints = 0 violates 1 <= num_waypoints <= 32"),
        ("Trajectory", {"kind": 4, "v_avg": 0.0}, "v_avg = 0.0 violates v_avg > 0"),
        ("Trajectory", {"kind": 3, "speed": -1.0}, "speed = -1.0 violates speed > 0"),
        ("Wind", {"kind": 4, "airspeed": 0.0}, "airspeed = 0.0 violates airspeed > 0"),
        ("Wind", {"kind": 3, "duration[2]": 0.0}, "duration[2] = 0.0 violates duration[2] > 0"),
        ("Wind", {"kind": 3, "max[1]": -2.0}, "max[1] = -2.0 violates max[1] >= min[1] = -1.0"),
        ("Wind", {"kind": 9}, "kind = 9 violates 0 <= kind <= 5"),
        ("IMU", {"sampling_rate": 0.0}, "sampling_rate = 0.0 violates sampling_rate > 0"),
        ("IMU", {"sampling_rate": -100.0}, "sampling_rate = -100.0 violates sampling_rate > 0"),
        ("IMU", {"R_BS": [1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.0]}, "violates R_BS is a rotation matrix"),
        ("IMU", {"R_BS": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0]}, "violates R_BS is a rotation matrix"),
        (
            "IMU",
            {"gyro_noise_density[3]": -1e-4},
            "gyro_noise_density[3] = -0.0001 violates gyro_noise_density[3] >= 0",
        ),
        ("Mocap", {"sampling_rate": 0.0}, "sampling_rate = 0.0 violates sampling_rate > 0"),
        ("Mocap", {"vel_artifact_prob": 1.5}, "vel_artifact_prob = 1.5 violates 0 <= vel_artifact_prob <= 1"),
        ("LinearController", {"num_states": 13}, "num_states = 13 violates num_states is 12 or 12 + num_rotors = 16"),
    ],
)
def test_bad_parameter_is_fmi2error_naming_the_variable(instance, name, parameters, message):
    inst = instance(name, **parameters)
    with pytest.raises(FMICallException) as error:
        inst.init()
    assert error.value.status == FMI2_ERROR
    assert any(message in m for m in inst.errors()), inst.logs


# --- SE3Controller -----------------------------------------------------------------------


@pytest.mark.parametrize("vehicle", ["crazyflie", "hummingbird", "crazyflie_brushless"])
def test_controller_equals_rotorpy_se3control_at_random_inputs(instance, rng, vehicle):
    inst = by_name(instance("SE3Controller"), controller_values(vehicle)).init()
    reference = SE3Control(vehicles.get(vehicle))
    for _ in range(20):
        state, flat = random_state(rng), random_flat(rng)
        inst.set(**state)
        set_flat(inst, flat)
        ours = {
            k: np.array(inst.get(k, n))
            for k, n in (
                ("cmd_motor_speeds", 4),
                ("cmd_motor_thrusts", 4),
                ("cmd_moment", 3),
                ("cmd_q", 4),
                ("cmd_w", 3),
                ("cmd_v", 3),
                ("cmd_acc", 3),
            )
        }
        ours["cmd_thrust"] = inst.get("cmd_thrust")
        theirs = reference.update(0.0, state, flat)
        for key, value in ours.items():
            expected = np.asarray(theirs[key], dtype=float)
            if key == "cmd_q" and np.dot(value, expected) < 0:
                expected = -expected  # q and -q are one attitude; scipy does not fix the sign
            np.testing.assert_allclose(
                value, expected, rtol=1e-11, atol=1e-12 * max(1.0, np.abs(expected).max()), err_msg=key
            )
        assert inst.get("cmd_motor_speeds", 8)[4:] == [0.0] * 4


def test_controller_on_six_rotors_equals_the_equations(instance, rng):
    params = vehicles.get("hexarotor")
    inst = by_name(instance("SE3Controller"), controller_values("hexarotor")).init()
    law = ControllerParams.from_quad_params(params)
    gains = SE3Gains.from_quad_params(params)
    for _ in range(5):
        state, flat = random_state(rng, 0.3), random_flat(rng)
        inst.set(**state)
        set_flat(inst, flat)
        expected = se3_command(law, gains, state["x"], state["v"], state["q"], state["w"], flat)
        assert inst.get("cmd_motor_speeds", 6) == list(expected.cmd_motor_speeds)


# --- ControlAbstraction ------------------------------------------------------------------

MODES = ("cmd_motor_speeds", "cmd_motor_thrusts", "cmd_ctbm", "cmd_ctbr", "cmd_ctatt", "cmd_vel", "cmd_acc")


@pytest.mark.parametrize("mode", MODES)
def test_control_abstraction_equals_rotorpy_vehicle(instance, rng, mode):
    params = vehicles.get("crazyflie")
    values = controller_values("crazyflie")
    values.update({k: float(params[k]) for k in ("k_w", "k_v", "kp_att", "kd_att")})
    inst = by_name(instance("ControlAbstraction", control_abstraction=MODES.index(mode)), values).init()
    vehicle = RotorPyMultirotor(params, control_abstraction=mode)
    for _ in range(10):
        state = random_state(rng, 0.5)
        q = rng.normal(size=4)
        control = {
            "cmd_motor_speeds": rng.uniform(500, 2400, 4),
            "cmd_motor_thrusts": rng.uniform(0, 0.15, 4),
            "cmd_thrust": rng.uniform(0.1, 0.5),
            "cmd_moment": rng.normal(size=3) * 1e-3,
            "cmd_q": q / np.linalg.norm(q),
            "cmd_w": rng.normal(size=3),
            "cmd_v": rng.normal(size=3),
            "cmd_acc": rng.normal(size=3) + [0, 0, 9.81],
        }
        inst.set(**state, **{k: (v if np.ndim(v) else float(v)) for k, v in control.items()})
        expected = vehicle.get_cmd_motor_speeds(state, control)
        np.testing.assert_allclose(inst.get("motor_speeds_command", 4), expected, rtol=1e-11, atol=1e-9)


# --- Trajectory --------------------------------------------------------------------------


def trajectory_outputs(inst):
    return {
        "x": inst.get("x", 3),
        "x_dot": inst.get("x_dot", 3),
        "x_ddot": inst.get("x_ddot", 3),
        "x_dddot": inst.get("x_dddot", 3),
        "x_ddddot": inst.get("x_ddddot", 3),
        "yaw": inst.get("yaw"),
        "yaw_dot": inst.get("yaw_dot"),
        "yaw_ddot": inst.get("yaw_ddot"),
    }


def follow(inst, reference, steps=200, keys=("x", "x_dot", "x_ddot", "x_dddot", "x_ddddot", "yaw", "yaw_dot")):
    """Compare at every communication point; return the yaw_dot series (for the derivative check)."""
    inst.init()
    yaw_dot, yaw_ddot = [], []
    for k in range(steps + 1):
        ours, theirs = trajectory_outputs(inst), reference.update(k * H)
        for key in keys:
            np.testing.assert_allclose(ours[key], theirs[key], rtol=1e-12, atol=1e-12, err_msg=f"{key} at step {k}")
        yaw_dot.append(ours["yaw_dot"])
        yaw_ddot.append(ours["yaw_ddot"])
        inst.step(H)
    return np.array(yaw_dot), np.array(yaw_ddot)


def assert_true_derivative(f, f_dot):
    """f_dot is df/dt: central differences agree to O(h^2)."""
    central = (f[2:] - f[:-2]) / (2 * H)
    np.testing.assert_allclose(f_dot[1:-1], central, atol=1e-3 * max(1.0, np.abs(f_dot).max()))


def test_circle_equals_rotorpy_at_the_communication_points(instance):
    f = 2.5 / (2 * math.pi * 1.5)
    params = {"kind": 1, "center": [0.3, -0.2, 1.0], "radius": [1.5, 1.5, 0.0], "freq": [f, f, 0.0]}
    reference = ThreeDCircularTraj(
        center=np.array([0.3, -0.2, 1.0]), radius=np.array([1.5, 1.5, 0.0]), freq=np.array([f, f, 0.0])
    )
    follow(
        instance("Trajectory", **params),
        reference,
        keys=("x", "x_dot", "x_ddot", "x_dddot", "x_ddddot", "yaw", "yaw_dot", "yaw_ddot"),
    )


def test_circle_with_yaw_has_the_true_yaw_acceleration(instance):
    params = {"kind": 1, "radius": [1.0, 1.0, 0.5], "freq": [0.2, 0.2, 0.3], "yaw_bool": True}
    reference = ThreeDCircularTraj(radius=np.array([1.0, 1.0, 0.5]), freq=np.array([0.2, 0.2, 0.3]), yaw_bool=True)
    inst = instance("Trajectory", **params)
    inst.init()
    # RotorPy's z jerk and yaw_ddot have the wrong sign; everything else agrees
    for k in range(50):
        ours, theirs = trajectory_outputs(inst), reference.update(k * H)
        np.testing.assert_allclose(ours["x_dddot"][:2], theirs["x_dddot"][:2], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(ours["x_dddot"][2], -theirs["x_dddot"][2], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(ours["yaw_ddot"], -theirs["yaw_ddot"], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose([ours["yaw"], ours["yaw_dot"]], [theirs["yaw"], theirs["yaw_dot"]], rtol=1e-12)
        inst.step(H)


def test_lissajous_equals_rotorpy_and_its_yaw_acceleration_is_true(instance):
    params = {
        "kind": 2,
        "A": 1.2,
        "B": 0.8,
        "a": 1.5,
        "b": 0.7,
        "delta": 0.3,
        "x_offset": 0.1,
        "y_offset": -0.4,
        "height": 1.1,
        "yaw_bool": True,
    }
    reference = TwoDLissajous(
        A=1.2, B=0.8, a=1.5, b=0.7, delta=0.3, x_offset=0.1, y_offset=-0.4, height=1.1, yaw_bool=True
    )
    yaw_dot, yaw_ddot = follow(instance("Trajectory", **params), reference)
    assert_true_derivative(yaw_dot, yaw_ddot)


def test_constant_speed_and_hover_equal_rotorpy(instance):
    follow(
        instance("Trajectory", kind=3, init_pos=[0.5, 1.0, 2.0], dist=1.3, speed=0.9, axis=1),
        RotorPyConstantSpeed(init_pos=np.array([0.5, 1.0, 2.0]), dist=1.3, speed=0.9, axis=1),
    )
    follow(instance("Trajectory", kind=0, x0=[0.2, -0.3, 1.5]), HoverTraj(x0=np.array([0.2, -0.3, 1.5])), steps=5)


def test_minimum_snap_equals_the_solver_and_is_smooth(instance):
    points = [(0.0, 0.0, 0.0), (1.0, 0.5, 0.5), (2.0, -0.5, 1.0), (2.5, 1.0, 1.2), (0.5, 1.5, 0.3)]
    yaws = [0.0, 0.5, 1.0, 0.2, -0.4]
    flat_points = [c for p in points for c in p]
    inst = instance(
        "Trajectory", kind=4, num_waypoints=5, waypoints=flat_points, yaw_angles=yaws, v_avg=1.5, v_end=[0.2, 0.0, 0.0]
    )
    truth = MinSnapTrajectory(points, yaws, v_avg=1.5, v_end=(0.2, 0.0, 0.0))
    inst.init()
    for k in range(int(truth.duration / H) + 20):
        ours, theirs = trajectory_outputs(inst), truth.evaluate(k * H)._asdict()
        for key, value in theirs.items():
            np.testing.assert_allclose(ours[key], value, rtol=1e-12, atol=1e-12, err_msg=f"{key} at step {k}")
        inst.step(H)
    assert np.allclose(trajectory_outputs(inst)["x"], points[-1])


# --- Wind --------------------------------------------------------------------------------


def wind_series(inst, steps, positions=None):
    out = []
    for k in range(steps + 1):
        if positions is not None:
            inst.set(x=positions[k])
        out.append(inst.get("wind", 3))
        inst.step(H)
    return np.array(out)


@pytest.mark.parametrize("lead", [0.0, H])
def test_constant_and_sinusoid_winds_equal_rotorpy(instance, lead):
    steps = 150
    constant = wind_series(instance("Wind", kind=1, mean=[1.0, -2.0, 0.5], lead_time=lead).init(), steps)
    assert np.array_equal(constant, np.tile(ConstantWind(1.0, -2.0, 0.5).update(0, np.zeros(3)), (steps + 1, 1)))
    amplitudes, frequencies, phase = [1.0, 2.0, 0.5], [0.5, 1.3, 2.0], [0.1, 0.0, -0.2]
    ours = wind_series(
        instance("Wind", kind=2, amplitudes=amplitudes, frequencies=frequencies, phase=phase, lead_time=lead).init(),
        steps,
    )
    reference = SinusoidWind(np.array(amplitudes), np.array(frequencies), np.array(phase))
    theirs = np.array([reference.update(k * H + lead, np.zeros(3)) for k in range(steps + 1)])
    np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-12)


def test_ladder_equals_rotorpy_called_as_its_loop_calls_it(instance):
    """RotorPy's loop calls the wind at t = 0, then at t_k+1 for the step [t_k, t_k+1]: lead_time = h."""
    low, high, duration, n = [-1.0, 0.0, 2.0], [1.0, 3.0, 2.0], [0.5, 0.3, 1.0], [3, 4, 1]
    ours = wind_series(
        instance("Wind", kind=3, min=low, max=high, duration=duration, nsteps=n, lead_time=H).init(), 300
    )
    reference = LadderWind(np.array(low), np.array(high), np.array(duration), np.array(n))
    reference.update(0.0, np.zeros(3))
    # the FMU's times are t_k + h + lead_time with t_k = k h; RotorPy's loop accumulates t += h, whose
    # rounding moves a switch by one step where a duration is a multiple of h (0.3 s here)
    theirs = [reference.update(0.0 + H, np.zeros(3))]
    theirs += [reference.update((k * H + H) + H, np.zeros(3)) for k in range(300)]
    np.testing.assert_array_equal(ours, np.array(theirs))
    assert len(np.unique(ours[:, 1])) == 4


def test_wind_tunnel_follows_the_position_input(instance, rng):
    positions = rng.uniform(-2, 2, size=(101, 3))
    ours = wind_series(instance("Wind", kind=5, mag=3.0, direction=[1.0, 1.0, 0.0], radius=1.0).init(), 100, positions)
    reference = WindTunnel(mag=3.0, dir=np.array([1.0, 1.0, 0.0]), radius=1.0)
    theirs = np.array([reference.update(0.0, p) for p in positions])
    np.testing.assert_allclose(ours, theirs, rtol=1e-14, atol=1e-15)
    assert 10 < np.count_nonzero(ours[:, 0]) < 90


def test_dryden_is_the_exact_filter_on_the_seeded_gaussians(instance):
    params = dict(sigma=[1.5, 1.0, 0.5], airspeed=4.0, altitude=3.0, heading=0.4)
    inst = instance("Wind", kind=4, mean=[2.0, 0.0, 0.0], seed=11, **params).init()
    ours = wind_series(inst, 200)
    rng = random.Random("Wind:11")  # each FMU seeds its own stream
    truth = DrydenTurbulence(
        params["sigma"], params["airspeed"], params["altitude"], H, lambda: rng.gauss(0.0, 1.0), heading=0.4
    )
    theirs = [truth.wind()] + [truth.advance(H) for _ in range(200)]
    assert np.array_equal(ours, np.array(theirs) + [2.0, 0.0, 0.0])  # the FMU adds its mean to the gust
    other = wind_series(instance("Wind", kind=4, mean=[2.0, 0.0, 0.0], seed=12, **params).init(), 200)
    assert not np.array_equal(ours, other)


def test_dryden_state_restore_is_bit_identical(instance):
    inst = instance("Wind", kind=4, seed=5, sigma=[1.0, 1.0, 1.0], airspeed=2.0).init()
    inst.step(H, 10)
    state, k = inst.slave.getFMUstate(), inst.k
    first = wind_series(inst, 20)
    inst.slave.setFMUstate(state)
    inst.k = k
    again = wind_series(inst, 20)
    inst.slave.freeFMUstate(state)
    assert np.array_equal(first, again)


# --- IMU ---------------------------------------------------------------------------------


def imu_inputs(rng):
    q = rng.normal(size=4)
    return {
        "q": q / np.linalg.norm(q),
        "w": rng.normal(size=3) * 2,
        "v_dot": rng.normal(size=3) * 3,
        "w_dot": rng.normal(size=3) * 10,
    }


NOISE_FREE_IMU = {"accel_noise_density": [0.0] * 3, "gyro_noise_density": [0.0] * 3}


def test_imu_at_the_centre_of_mass_equals_rotorpy_noise_free(instance, rng):
    inst = instance("IMU", **NOISE_FREE_IMU).init()
    reference = RotorPyImu(sampling_rate=100)
    for _ in range(10):
        u = imu_inputs(rng)
        inst.set(**u)
        theirs = reference.measurement(
            {"x": np.zeros(3), "v": np.zeros(3), "q": u["q"], "w": u["w"]},
            {"vdot": u["v_dot"], "wdot": u["w_dot"]},
            with_noise=False,
        )
        np.testing.assert_allclose(inst.get("accel", 3), theirs["accel"], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(inst.get("gyro", 3), theirs["gyro"], rtol=1e-14, atol=1e-15)
        assert inst.get("accel_true", 3) == inst.get("accel", 3)
        inst.step(H)


def test_imu_lever_arm_and_mounting_are_the_equations(instance, rng):
    c, s = math.cos(0.3), math.sin(0.3)
    R_BS = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
    p_BS = [0.02, -0.01, 0.005]
    inst = instance("IMU", R_BS=[x for row in R_BS for x in row], p_BS=p_BS, **NOISE_FREE_IMU).init()
    for _ in range(5):
        u = imu_inputs(rng)
        inst.set(**u)
        expected = imu_model.specific_force(u["q"], u["w"], u["v_dot"], u["w_dot"], p_BS, R_BS, (0.0, 0.0, -9.81))
        np.testing.assert_allclose(inst.get("accel", 3), expected, rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(inst.get("gyro", 3), imu_model.angular_rate(u["w"], R_BS), rtol=1e-14, atol=1e-15)
        inst.step(H)


def test_imu_hovering_reads_plus_g(instance):
    inst = instance("IMU", **NOISE_FREE_IMU).init()
    assert inst.get("accel", 3) == [0.0, 0.0, 9.81]


def test_imu_noise_is_drawn_once_per_sample_from_the_seed(instance, rng):
    inst = instance("IMU", seed=7, accel_bias0=[0.1, 0.0, -0.1]).init()
    sigma_a = imu_model.white_noise_sigma(0.038**2, 100.0)
    sigma_g = imu_model.white_noise_sigma(0.01**2, 100.0)
    draws = random.Random("IMU:7")
    u = imu_inputs(rng)
    inst.set(**u)
    n = [draws.gauss(0.0, 1.0) for _ in range(6)]
    noise = np.array(inst.get("accel", 3)) - inst.get("accel_true", 3)
    np.testing.assert_allclose(noise, np.array([0.1, 0.0, -0.1]) + sigma_a * np.array(n[:3]), rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(
        np.array(inst.get("gyro", 3)) - inst.get("gyro_true", 3), sigma_g * np.array(n[3:]), rtol=1e-9, atol=1e-15
    )
    inst.set(**imu_inputs(rng))  # a new input is not a new sample: same noise on the new value
    again = np.array(inst.get("accel", 3)) - inst.get("accel_true", 3)
    np.testing.assert_allclose(again, noise, rtol=1e-9, atol=1e-14)
    inst.step(H)
    assert not np.allclose(np.array(inst.get("accel", 3)) - inst.get("accel_true", 3), noise)


def test_imu_samples_at_its_own_rate_and_holds_between(instance, rng):
    inst = instance("IMU", sampling_rate=50.0, seed=1).init()
    seen = []
    for _k in range(10):
        inst.set(**imu_inputs(rng))
        seen.append(inst.get("accel", 3) + inst.get("accel_true", 3))
        inst.step(H)
    changed = [seen[k] != seen[k - 1] for k in range(1, 10)]
    assert changed == [False, True] * 4 + [False]


def test_imu_bias_walks_and_state_restore_is_bit_identical(instance, rng):
    inst = instance("IMU", seed=3, accel_random_walk=[0.1] * 3, gyro_random_walk=[0.01] * 3).init()
    u = imu_inputs(rng)
    inst.set(**u)
    inst.step(H, 5)
    state, k = inst.slave.getFMUstate(), inst.k
    first = []
    for _ in range(20):
        first.append(inst.get("accel", 3) + inst.get("gyro", 3))
        inst.step(H)
    inst.slave.setFMUstate(state)
    inst.k = k  # back to the saved communication point
    again = []
    for _ in range(20):
        again.append(inst.get("accel", 3) + inst.get("gyro", 3))
        inst.step(H)
    inst.slave.freeFMUstate(state)
    assert first == again
    bias = np.array(first[-1][:3]) - inst.get("accel_true", 3)
    assert np.all(np.abs(bias) > 0)


# --- Mocap -------------------------------------------------------------------------------


def test_noise_free_mocap_measures_the_state(instance, rng):
    zero = {
        name: [0.0] * 3
        for name in ("pos_noise_density", "vel_noise_density", "att_noise_density", "rate_noise_density")
    }
    inst = instance("Mocap", **zero).init()
    for _ in range(5):
        state = random_state(rng)
        if state["q"][3] < 0:
            state["q"] = -state["q"]
        inst.set(**state)
        for key in "xvw":
            assert inst.get(f"{key}_measured", 3) == list(state[key])
        np.testing.assert_allclose(inst.get("q_measured", 4), state["q"], rtol=1e-15, atol=1e-16)
        inst.step(H)


def test_mocap_noise_is_the_seeded_gaussians(instance, rng):
    inst = instance("Mocap", seed=4).init()
    state = random_state(rng)
    inst.set(**state)
    draws = random.Random("Mocap:4")
    n = [draws.gauss(0.0, 1.0) for _ in range(12)]
    sigma = {
        k: imu_model.white_noise_sigma(d, 100.0)
        for k, d in (("x", 0.0005), ("v", 0.0010), ("q", 0.0005), ("w", 0.0005))
    }
    np.testing.assert_allclose(inst.get("x_measured", 3), state["x"] + sigma["x"] * np.array(n[0:3]), rtol=1e-14)
    np.testing.assert_allclose(inst.get("v_measured", 3), state["v"] + sigma["v"] * np.array(n[3:6]), rtol=1e-14)
    np.testing.assert_allclose(inst.get("w_measured", 3), state["w"] + sigma["w"] * np.array(n[9:12]), rtol=1e-14)
    expected_q = perturb_attitude(tuple(state["q"]), [sigma["q"]] * 3, iter(n[6:9]).__next__)
    np.testing.assert_allclose(inst.get("q_measured", 4), expected_q, rtol=1e-14, atol=1e-16)


def test_mocap_artifacts_are_bounded_spikes(instance):
    inst = instance(
        "Mocap",
        with_artifacts=True,
        vel_artifact_prob=1.0,
        rate_artifact_prob=1.0,
        vel_artifact_max=5.0,
        rate_artifact_max=1.0,
        **{
            name: [0.0] * 3
            for name in ("pos_noise_density", "vel_noise_density", "att_noise_density", "rate_noise_density")
        },
    ).init()
    spikes_v, spikes_w = [], []
    for _ in range(50):
        spikes_v.append(inst.get("v_measured", 3))
        spikes_w.append(inst.get("w_measured", 3))
        inst.step(H)
    spikes_v, spikes_w = np.array(spikes_v), np.array(spikes_w)
    assert np.all(np.abs(spikes_v) <= 5.0) and np.abs(spikes_v).max() > 3.0
    assert np.all(np.abs(spikes_w) <= 1.0) and np.abs(spikes_w).max() > 0.6


# --- LinearController --------------------------------------------------------------------


def test_linear_controller_equals_rotorfmu_linear_state_feedback(instance, rng):
    design = hover_lqr("crazyflie")
    K, s0, u0 = read_gain(parameter_set(design))
    inst = by_name(instance("LinearController"), parameter_set(design).as_dict()).init()
    op = trim("crazyflie")
    law = LinearStateFeedback("crazyflie", op, K, inputs="rotor_speeds")
    law.s0, law.op = s0, type(op)(**{**op.__dict__, "rotor_speeds": u0})
    for _ in range(10):
        state = random_state(rng, 0.2)
        state["q"][2] += 2.0  # far yaw, so the wrap matters
        state["q"] /= np.linalg.norm(state["q"])
        state["rotor_speeds"] = u0 + rng.normal(size=4) * 20
        inst.set(**{k: v for k, v in state.items()})
        expected = u0 - K @ law.deviation(state)
        np.testing.assert_allclose(inst.get("cmd_motor_speeds", 4), expected, rtol=1e-12)


def test_linear_controller_on_twelve_states_ignores_rotor_speeds(instance, rng):
    K = rng.normal(size=(4, 12))
    inst = instance(
        "LinearController",
        num_states=12,
        K=[*np.hstack([K, np.zeros((4, 4))]).ravel()],
        u0=[100.0, 200.0, 300.0, 400.0],
    )
    inst.init()
    inst.set(rotor_speeds=[1e3] * 4)
    assert inst.get("cmd_motor_speeds", 4) == [100.0, 200.0, 300.0, 400.0]
    inst.set(x=[0.1, 0.0, 0.0])
    np.testing.assert_allclose(
        inst.get("cmd_motor_speeds", 4), np.array([100.0, 200.0, 300.0, 400.0]) - 0.1 * K[:, 0], rtol=1e-14
    )


def test_one_seed_gives_each_fmu_its_own_stream(instance, rng):
    """A master's --seed sets every seed alike; the IMU's and the mocap's noise must still be independent."""
    imu = instance("IMU", seed=1, accel_noise_density=[1.0] * 3, gyro_noise_density=[1.0] * 3).init()
    mocap = instance(
        "Mocap",
        seed=1,
        **{
            name: [1.0] * 3
            for name in ("pos_noise_density", "vel_noise_density", "att_noise_density", "rate_noise_density")
        },
    )
    mocap.init()
    a, b = [], []
    for _ in range(300):
        a.append(np.array(imu.get("accel", 3)) - imu.get("accel_true", 3))
        b.append(mocap.get("x_measured", 3))
        imu.step(H)
        mocap.step(H)
    a, b = np.ravel(a), np.ravel(b)
    assert abs(np.corrcoef(a, b)[0, 1]) < 0.15


def test_imu_faster_than_the_grid_walks_its_bias_once_per_sample(instance, rng):
    """500 Hz on a 100 Hz grid: five bias walks per step, one white-noise draw for the point."""
    inst = instance(
        "IMU",
        seed=9,
        sampling_rate=500.0,
        accel_noise_density=[0.0] * 3,
        gyro_noise_density=[0.0] * 3,
        accel_random_walk=[0.5, 0.2, 0.1],
        gyro_random_walk=[0.0] * 3,
    ).init()
    inst.set(**imu_inputs(rng))
    inst.step(H)
    draws = random.Random("IMU:9")
    [draws.gauss(0.0, 1.0) for _ in range(6)]  # sample 0: white noise only
    bias = (0.0, 0.0, 0.0)
    for _ in range(5):
        bias = imu_model.bias_walk(bias, (0.5, 0.2, 0.1), 500.0, lambda: draws.gauss(0.0, 1.0))
        [draws.gauss(0.0, 1.0) for _ in range(3)]  # the gyro's walk
    np.testing.assert_allclose(np.array(inst.get("accel", 3)) - inst.get("accel_true", 3), bias, rtol=1e-9, atol=1e-15)


def test_a_later_start_time_is_where_time_and_samples_start(fmus):
    """setupExperiment's start time: the trajectory is evaluated there, sensor samples count from there."""
    f = 0.3
    inst = Instance(fmus["Trajectory"], start_time=2.0, kind=1, radius=[1.0, 1.0, 0.0], freq=[f, f, 0.0]).init()
    reference = ThreeDCircularTraj(radius=np.array([1.0, 1.0, 0.0]), freq=np.array([f, f, 0.0]))
    np.testing.assert_allclose(inst.get("x", 3), reference.update(2.0)["x"], rtol=1e-14, atol=1e-15)
    inst.step(H)
    np.testing.assert_allclose(inst.get("x", 3), reference.update(2.0 + H)["x"], rtol=1e-14, atol=1e-15)
    inst.free()
    imu = Instance(fmus["IMU"], start_time=2.0, sampling_rate=50.0).init()
    seen = []
    for _ in range(4):
        seen.append(imu.get("accel", 3))
        imu.step(H)
    imu.free()
    assert [seen[k] != seen[k - 1] for k in (1, 2, 3)] == [False, True, False]
