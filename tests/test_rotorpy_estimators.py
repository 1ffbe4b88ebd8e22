"""RotorPy's WindUKF and WindEKF (rotorfmu.estimators.wind_ukf, .wind_ekf) against RotorPy 3.0.0's."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rotorfmu.estimators.wind_ekf import WindEKF
from rotorfmu.estimators.wind_ukf import WindUKF
from rotorfmu.vehicles.hummingbird_params import quad_params


def random_inputs(n, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield (
            {"w": rng.normal(0, 0.1, 3)},
            {"cmd_thrust": 4.9 + rng.normal(0, 0.1)},
            {"accel": np.array([0.1, -0.05, 9.8]) + rng.normal(0, 0.05, 3)},
            {"q": Rotation.from_rotvec(rng.normal(0, 0.05, 3)).as_quat(), "v": rng.normal(0, 0.3, 3)},
        )


@pytest.mark.parametrize("tuning", [{}, {"alpha": 1e-3, "beta": 2.0, "kappa": -1}])
def test_wind_ukf_steps_as_rotorpys(tuning):
    from rotorpy.estimators.wind_ukf import WindUKF as TheirUKF

    ours, theirs = WindUKF(quad_params, **tuning), TheirUKF(quad_params, **tuning)
    worst = 0.0
    for inputs in random_inputs(300):
        a, b = ours.step(*inputs), theirs.step(*inputs)
        assert a["filter_state"].shape == (9,) and a["covariance"].shape == (9, 9)
        worst = max(
            worst, np.abs(a["filter_state"] - b["filter_state"]).max(), np.abs(a["covariance"] - b["covariance"]).max()
        )
    assert worst < 1e-7  # alpha = 1e-3 (the case study's): sigma-point weights near 1e6 amplify rounding


def quiet_sensors(namespace):
    Imu, MotionCapture = namespace
    zero = {"initial_bias": np.zeros(3), "noise_density": np.zeros(3), "random_walk": np.zeros(3)}
    mocap = {
        k: np.zeros(3) for k in ("pos_noise_density", "vel_noise_density", "att_noise_density", "rate_noise_density")
    }
    mocap.update(vel_artifact_max=0, vel_artifact_prob=0, rate_artifact_max=0, rate_artifact_prob=0)
    return Imu(accelerometer_params=zero, gyroscope_params=zero, sampling_rate=100), MotionCapture(100, mocap)


def hummingbird_hover():
    """The Hummingbird at rest at the origin, rotors at about its hover speed (RotorPy's state dict)."""
    return {
        "x": np.zeros(3),
        "v": np.zeros(3),
        "q": np.array([0, 0, 0, 1.0]),
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(4, 469.2),
    }


def hover_in_wind(modules, estimator):
    Environment, Multirotor, SE3Control, HoverTraj, ConstantWind, sensors = modules
    x0 = hummingbird_hover()
    imu, mocap = quiet_sensors(sensors)
    vehicle = Multirotor(quad_params, initial_state=x0, integrator_kwargs={"rtol": 1e-10, "atol": 1e-12})
    env = Environment(
        vehicle=vehicle,
        controller=SE3Control(quad_params),
        trajectory=HoverTraj(x0=[0, 0, 0.2]),
        wind_profile=ConstantWind(2.0, -1.0, 0.0),
        imu=imu,
        mocap=mocap,
        estimator=estimator,
    )
    return env.run(t_final=3)


def test_rotorpys_filters_in_an_environment_give_rotorpys_estimates():
    from rotorpy.controllers.quadrotor_control import SE3Control as RSE3
    from rotorpy.environments import Environment as REnvironment
    from rotorpy.estimators.wind_ekf import WindEKF as TheirEKF
    from rotorpy.estimators.wind_ukf import WindUKF as TheirUKF
    from rotorpy.sensors.external_mocap import MotionCapture as RMocap
    from rotorpy.sensors.imu import Imu as RImu
    from rotorpy.trajectories.hover_traj import HoverTraj as RHover
    from rotorpy.vehicles.multirotor import Multirotor as RMultirotor
    from rotorpy.wind.default_winds import ConstantWind as RConstant

    from rotorfmu.controllers.quadrotor_control import SE3Control
    from rotorfmu.environments import Environment
    from rotorfmu.sensors.external_mocap import MotionCapture
    from rotorfmu.sensors.imu import Imu
    from rotorfmu.trajectories.hover_traj import HoverTraj
    from rotorfmu.vehicles.multirotor import Multirotor
    from rotorfmu.wind.default_winds import ConstantWind

    mine = (Environment, Multirotor, SE3Control, HoverTraj, ConstantWind, (Imu, MotionCapture))
    rotorpy = (REnvironment, RMultirotor, RSE3, RHover, RConstant, (RImu, RMocap))
    ours, theirs = hover_in_wind(mine, WindUKF(quad_params)), hover_in_wind(rotorpy, TheirUKF(quad_params))
    a, b = ours["state_estimate"]["filter_state"], theirs["state_estimate"]["filter_state"]
    assert a.shape == b.shape == (len(theirs["time"]), 9)
    assert ours["state_estimate"]["covariance"].shape == (len(theirs["time"]), 9, 9)
    print("WindUKF in an Environment: max |xhat - xhat_rotorpy| =", np.abs(a - b).max())
    assert np.abs(a - b).max() < 1e-4
    # the EKF: RotorPy's propagation on exact Jacobians (some of RotorPy's hand-written entries are not)
    ekf = hover_in_wind(mine, WindEKF(quad_params))["state_estimate"]["filter_state"]
    their_ekf = hover_in_wind(rotorpy, TheirEKF(quad_params))["state_estimate"]["filter_state"]
    print("WindEKF after 3 s: rotorfmu", ekf[-1], "RotorPy", their_ekf[-1])
    assert ekf.shape == their_ekf.shape
    assert np.abs(ekf[:, :6] - their_ekf[:, :6]).max() < 0.05
    assert np.abs(ekf[:, 6:] - their_ekf[:, 6:]).max() < 0.5
