"""RotorPy-style estimators (``step(...)``) run during the flight on RotorPy's schedule (rotorfmu.estimators.online)."""

import numpy as np
import pytest

from rotorfmu.estimators import StepEstimator
from rotorfmu.estimators.wind_ukf import WindUKF
from rotorfmu.vehicles.hummingbird_params import quad_params
from test_rotorpy_estimators import hummingbird_hover, quiet_sensors


def recording(base):
    """``base`` (an estimator class) that keeps every estimate it made, in order."""

    class Recording(base):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self.history = []

        def step(self, *args):
            out = super().step(*args)
            self.history.append(out["filter_state"].copy())
            return out

    return Recording


class WindAware:
    """RotorPy's SE3 control aiming 2 cm off per m/s of the wind its estimator holds when it is called."""

    def __init__(self, estimator, lag=0):
        from rotorpy.controllers.quadrotor_control import SE3Control

        self.se3, self.estimator, self.lag, self.calls_seen = SE3Control(quad_params), estimator, lag, []

    def update(self, t, state, flat_output):
        history = self.estimator.history
        xhat = history[-1 - self.lag] if len(history) > self.lag else self.estimator.xhat
        self.calls_seen.append(len(history))
        flat = dict(flat_output, x=np.asarray(flat_output["x"]) + 0.02 * xhat[6:9])
        return self.se3.update(t, state, flat)


def fly_wind_aware(package, lag=0):
    """A hover in a constant wind, the controller reading a RotorPy WindUKF that the loop steps."""
    from rotorpy.estimators.wind_ukf import WindUKF as TheirUKF

    if package == "rotorpy":
        from rotorpy.environments import Environment
        from rotorpy.sensors.external_mocap import MotionCapture
        from rotorpy.sensors.imu import Imu
        from rotorpy.trajectories.hover_traj import HoverTraj
        from rotorpy.vehicles.multirotor import Multirotor
        from rotorpy.wind.default_winds import ConstantWind

        vehicle_options = {"integrator_kwargs": {"rtol": 1e-10, "atol": 1e-12}}
    else:
        from rotorfmu.environments import Environment
        from rotorfmu.sensors.external_mocap import MotionCapture
        from rotorfmu.sensors.imu import Imu
        from rotorfmu.trajectories.hover_traj import HoverTraj
        from rotorfmu.vehicles.multirotor import Multirotor
        from rotorfmu.wind.default_winds import ConstantWind

        vehicle_options = {}
    x0 = hummingbird_hover()
    imu, mocap = quiet_sensors((Imu, MotionCapture))
    estimator = recording(TheirUKF)(quad_params)
    controller = WindAware(estimator, lag)
    env = Environment(
        vehicle=Multirotor(quad_params, initial_state=x0, **vehicle_options),
        controller=controller,
        trajectory=HoverTraj(x0=[0, 0, 0.2]),
        wind_profile=ConstantWind(2.0, -1.0, 0.0),
        imu=imu,
        mocap=mocap,
        estimator=estimator,
    )
    return env.run(t_final=1), controller.calls_seen


def test_a_controller_reading_the_estimator_sees_what_it_sees_in_rotorpy():
    theirs, their_calls = fly_wind_aware("rotorpy")
    ours, our_calls = fly_wind_aware("rotorfmu")
    # at t_0 the controller runs before the first step; at t_k after the k+1-th
    assert our_calls == their_calls == [0] + list(range(2, len(theirs["time"]) + 1))
    gap = np.abs(ours["state"]["x"] - theirs["state"]["x"]).max()
    estimate_gap = np.abs(ours["state_estimate"]["filter_state"] - theirs["state_estimate"]["filter_state"]).max()
    lagged, _ = fly_wind_aware("rotorfmu", lag=1)  # the estimate of t_k-1: what a post-hoc or late filter gives
    lag_gap = np.abs(lagged["state"]["x"] - theirs["state"]["x"]).max()
    print(f"position vs RotorPy: {gap:.2e} m (one step late: {lag_gap:.2e} m); estimates {estimate_gap:.2e}")
    assert gap < 1e-6 and estimate_gap < 1e-5
    assert lag_gap > 100 * gap


def circle(estimator, use_mocap=False, **run):
    from rotorfmu import Environment, Multirotor, SE3Control
    from rotorfmu.trajectories import ThreeDCircularTraj
    from rotorfmu.wind.default_winds import ConstantWind

    env = Environment(
        vehicle=Multirotor(quad_params),
        controller=SE3Control(quad_params),
        trajectory=ThreeDCircularTraj(),
        wind_profile=ConstantWind(1.0, -1.0, 0.0),
        estimator=estimator,
    )
    return env.run(seed=3, use_mocap=use_mocap, **run)


class Arguments:
    """An estimator that returns what it was given (RotorPy's four dicts, flattened in key order)."""

    def step(self, ground_truth_state, controller_command, imu_measurement, mocap_measurement):
        groups = (ground_truth_state, controller_command, imu_measurement, mocap_measurement)
        return {
            "filter_state": np.concatenate([np.ravel(v) for g in groups for v in g.values()]),
            "keys": np.array([len(g) for g in groups]),
        }


@pytest.mark.parametrize("use_mocap", [False, True])
def test_online_estimates_equal_the_replay_and_leave_the_flight_alone(use_mocap):
    online = circle(WindUKF(quad_params), use_mocap, t_final=1)
    replayed = circle(StepEstimator(WindUKF(quad_params), online=False), use_mocap, t_final=1)
    alone = circle(None, use_mocap, t_final=1)
    for group in ("state", "control", "imu_measurements", "mocap_measurements"):
        for key, value in alone[group].items():
            np.testing.assert_array_equal(online[group][key], value, err_msg=f"{group} {key}")
    assert online["state_estimate"]["filter_state"].shape == (len(alone["time"]), 9)
    for key in ("filter_state", "covariance"):
        np.testing.assert_array_equal(online["state_estimate"][key], replayed["state_estimate"][key])
    given = circle(Arguments(), use_mocap, t_final=0.5)["state_estimate"]
    after = StepEstimator(Arguments()).replay(circle(None, use_mocap, t_final=0.5))
    np.testing.assert_array_equal(given["filter_state"], after["filter_state"])  # the same samples, NaN for none
    assert given["keys"][0].tolist() == [6, 8, 2, 4]


def test_a_run_that_ends_at_its_first_point_has_one_estimate():
    estimate = circle(WindUKF(quad_params), t_final=0)["state_estimate"]
    first = WindUKF(quad_params)
    assert estimate["filter_state"].shape == (1, 9)
    replayed = StepEstimator(first).replay(circle(None, t_final=0))
    np.testing.assert_array_equal(estimate["filter_state"], replayed["filter_state"])
