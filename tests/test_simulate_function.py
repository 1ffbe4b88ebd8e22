"""``rotorfmu.simulate.simulate``: RotorPy 3.0.0's single-vehicle function, renamed, against RotorPy's own.

``_simulate(package)`` is a RotorPy script calling ``simulate(...)`` with RotorPy's arguments
(a circle in a sinusoid wind, quiet mocap, the null estimator); it runs on ``rotorpy`` or on
``rotorfmu`` with nothing else changed (RotorPy's vehicle integrated at rtol 1e-10, as the
Environment fidelity tests do).
"""

import importlib

import numpy as np
import pytest

from rotorfmu.errors import UserError

T_FINAL, T_STEP = 2.0, 0.01


def _module(package, name):
    return importlib.import_module(f"{package}.{name}")


def _simulate(package, t_final=T_FINAL, **extra):
    quad = _module(package, "vehicles.crazyflie_params").quad_params
    x0 = {
        "x": np.array([1.5, 0.0, 0.0]),
        "v": np.array([0.0, 2.5, 0.0]),
        "q": np.array([0, 0, 0, 1.0]),
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(4, 1788.53),
    }
    options = {"integrator_kwargs": {"method": "RK45", "rtol": 1e-10, "atol": 1e-12}} if package == "rotorpy" else {}
    vehicle = _module(package, "vehicles.multirotor").Multirotor(quad, initial_state=x0, **options)
    controller = _module(package, "controllers.quadrotor_control").SE3Control(quad)
    trajectory = _module(package, "trajectories.circular_traj").ThreeDCircularTraj(
        center=np.array([0, 0, 0]), radius=np.array([1.5, 1.5, 0]), freq=np.array([0.265, 0.265, 0])
    )
    wind = _module(package, "wind.default_winds").SinusoidWind(
        amplitudes=np.array([1.0, 0.5, 0.2]), frequencies=np.array([0.5, 1.0, 0.3]), phase=np.array([0.0, 0.1, 0.0])
    )
    quiet = {f"{k}_noise_density": np.zeros(3) for k in ("pos", "vel", "att", "rate")}
    quiet.update(vel_artifact_max=5, vel_artifact_prob=0.001, rate_artifact_max=1, rate_artifact_prob=0.0002)
    mocap = _module(package, "sensors.external_mocap").MotionCapture(
        sampling_rate=100, mocap_params=quiet, with_artifacts=False
    )
    imu = _module(package, "sensors.imu").Imu(sampling_rate=100)
    estimator = _module(package, "estimators.nullestimator").NullEstimator()
    world = _module(package, "world").World.empty([-10, 10, -10, 10, -10, 10])
    return _module(package, "simulate").simulate(
        world, x0, vehicle, controller, trajectory, wind, imu, mocap, estimator, t_final, T_STEP, 0.25, False,
        terminate=False, **extra,
    )  # fmt: skip


@pytest.fixture(scope="module")
def runs():
    return _simulate("rotorpy"), _simulate("rotorfmu")


def test_renamed_simulate_call_agrees_with_rotorpys(runs):
    theirs, ours = runs
    assert len(ours) == len(theirs) == 10
    time, state, control, flat, imu, imu_gt, mocap, estimate, status, camera = ours
    np.testing.assert_allclose(time, theirs[0], rtol=0, atol=1e-12)  # RotorPy's grid: 0.01 accumulated
    assert state["x"].shape == theirs[1]["x"].shape == (len(time), 3)
    assert np.linalg.norm(state["x"] - theirs[1]["x"], axis=1).max() < 1e-4
    np.testing.assert_allclose(state["wind"], theirs[1]["wind"], rtol=0, atol=1e-12)  # sampled where RotorPy does
    for key in ("x", "x_dot", "x_ddot", "yaw"):
        np.testing.assert_allclose(flat[key], theirs[3][key], rtol=0, atol=1e-12)
    speeds = theirs[2]["cmd_motor_speeds"]
    assert np.abs(control["cmd_motor_speeds"] - speeds).max() < 1e-3 * np.abs(speeds).max()
    accel = theirs[5]["accel"]
    assert np.abs(imu_gt["accel"] - accel).max() < 1e-2 * np.abs(accel).max()
    assert imu["accel"].shape == accel.shape and not np.allclose(imu["accel"], imu_gt["accel"])  # noisy
    assert np.linalg.norm(mocap["x"] - theirs[6]["x"], axis=1).max() < 1e-4  # quiet mocap: the state
    assert set(estimate) == set(theirs[7])
    assert status.name == theirs[8].name == "TIMEOUT" and status.value == theirs[8].value
    assert camera is None and theirs[9] is None
    # physically right: the vehicle flies the circle (radius 1.5 m about the origin), pushed by the 1 m/s gusts
    radius = np.linalg.norm(state["x"][:, :2], axis=1)
    assert np.abs(radius - 1.5).max() < 0.2 and state["x"][:, 1].max() > 1.4


def test_a_bad_step_is_one_line():
    with pytest.raises(UserError, match="simulate t_step"):
        from rotorfmu.simulate import simulate

        simulate(None, {}, None, None, None, None, None, None, None, 1.0, 0.0, 0.25, False)
