"""``Environment(estimator=WindUKF(...))``: the filter in the loop, against the true wind."""

import numpy as np
import pytest

from rotorfmu import Environment, Multirotor, SE3Control, results_to_dataframe, vehicles
from rotorfmu.errors import UserError
from rotorfmu.estimators import WindUKF
from rotorfmu.frontend.system import connections
from rotorfmu.sensors import Imu
from rotorfmu.trajectories import HoverTraj
from rotorfmu.wind import ConstantWind

WIND = (1.5, -1.0, 0.5)


def hover_in_wind(name, seed=3, t_final=4, imu=None, **tuning):
    quad_params = vehicles.get(name)
    env = Environment(
        vehicle=Multirotor(quad_params),
        controller=SE3Control(quad_params),
        trajectory=HoverTraj(),
        wind_profile=ConstantWind(*WIND),
        estimator=WindUKF(quad_params, **tuning),
        imu=imu,
    )
    return env, env.run(t_final=t_final, seed=seed)


@pytest.fixture(scope="module", params=["crazyflie", "hummingbird"])
def flight(request):
    return request.param, *hover_in_wind(request.param)


def test_estimate_converges_to_the_true_wind(flight):
    """The Crazyflie has no parasitic drag: the wind shows only through rotor drag."""
    name, _, results = flight
    estimate = results["state_estimate"]["filter_state"][:, 3:6]
    np.testing.assert_array_equal(results["state"]["wind"], np.tile(WIND, (len(estimate), 1)))
    error = estimate - results["state"]["wind"]
    rmse_after_1s = np.sqrt(np.mean(error[100:] ** 2, axis=0))
    assert np.all(rmse_after_1s < 0.1), (name, rmse_after_1s)
    # RotorPy's default initial rotor speeds (1788.53 rad/s) throw the hummingbird up at first
    velocity_error = results["state_estimate"]["filter_state"][50:, 0:3] - results["state"]["v"][50:]
    assert np.max(np.abs(velocity_error)) < 0.05


def test_state_estimate_has_rotorpy_shapes_and_a_healthy_covariance(flight):
    _, _, results = flight
    n = len(results["time"])
    estimate = results["state_estimate"]
    assert estimate["filter_state"].shape == (n, 6)
    assert estimate["covariance"].shape == (n, 6, 6)
    P = estimate["covariance"]
    np.testing.assert_array_equal(P, np.transpose(P, (0, 2, 1)))
    assert np.all(np.linalg.eigvalsh(P) > 0)
    frame = results_to_dataframe(results)
    assert [f"xhat_{i}" for i in range(6)] == [c for c in frame.columns if c.startswith("xhat_")]
    np.testing.assert_allclose(frame["sigma_3"], 3 * np.sqrt(P[:, 3, 3]))


def test_same_seed_is_bit_identical(flight):
    name, env, results = flight
    again = env.run(t_final=4, seed=3)
    np.testing.assert_array_equal(again["state_estimate"]["filter_state"], results["state_estimate"]["filter_state"])
    np.testing.assert_array_equal(again["state_estimate"]["covariance"], results["state_estimate"]["covariance"])


def test_measurement_source_is_the_mocap_or_the_true_state():
    env = Environment(
        vehicle=Multirotor(vehicles.crazyflie),
        controller=SE3Control(vehicles.crazyflie),
        trajectory=HoverTraj(),
        estimator=WindUKF(vehicles.crazyflie),
    )
    into = {(i, src, out) for src, out, dst, i in connections(env.layout()) if dst == "estimator"}
    assert ("v[1]", "mocap", "v_measured[1]") in into and ("q[4]", "mocap", "q_measured[4]") in into
    assert ("accel[3]", "imu", "accel[3]") in into and ("rotor_speeds[4]", "motors", "rotor_speeds[4]") in into
    env.estimator = WindUKF(vehicles.crazyflie, use_mocap=False)
    into = {(i, src, out) for src, out, dst, i in connections(env.layout()) if dst == "estimator"}
    assert ("w[2]", "vehicle", "w[2]") in into and not any(src == "mocap" for _, src, _ in into)


def test_noise_free_truth_gives_an_estimate_near_exact():
    """The true state and a noise-free IMU in, and the filter told so: it inverts the model."""
    quiet = {"initial_bias": np.zeros(3), "noise_density": np.zeros(3), "random_walk": np.zeros(3)}
    imu = Imu(accelerometer_params=quiet, gyroscope_params=quiet, sampling_rate=100)
    _, results = hover_in_wind("hummingbird", t_final=2, imu=imu, use_mocap=False, R_velocity=1e-10, R_accel=1e-10)
    error = results["state_estimate"]["filter_state"][50:, 3:6] - results["state"]["wind"][50:]
    assert np.max(np.abs(error)) < 1e-3


def test_bad_estimators_are_refused():
    with pytest.raises(UserError, match="4 rotors"):
        hexa = {"x": np.zeros(3), "v": np.zeros(3), "q": [0, 0, 0, 1], "w": np.zeros(3), "rotor_speeds": [1000.0] * 6}
        Environment(
            vehicle=Multirotor(vehicles.hexarotor, initial_state=hexa),
            controller=SE3Control(vehicles.hexarotor),
            trajectory=HoverTraj(),
            estimator=WindUKF(vehicles.crazyflie),
        )
    with pytest.raises(UserError, match="WindUKF Q_wind"):
        WindUKF(vehicles.crazyflie, Q_wind=0.0)

    class WindEKF:  # a RotorPy estimator, say
        pass

    with pytest.raises(UserError, match="rotorfmu.estimators.WindUKF"):
        Environment(
            vehicle=Multirotor(vehicles.crazyflie),
            controller=SE3Control(vehicles.crazyflie),
            trajectory=HoverTraj(),
            estimator=WindEKF(),
        )
