"""Calibration: the flight in still air recovers the drag the simulated vehicle was given."""

import numpy as np
import pytest

from rotorfmu import vehicles
from rotorfmu.estimation import COEFFICIENTS, CalibrationError, calibrate
from rotorfmu.estimation.calibrate import calibration_waypoints
from rotorfmu.models.multirotor import MultirotorParams, body_wrench, hover_rotor_speed

FACTORS = {"mass": 1.15, "c_Dx": 1.5, "c_Dy": 0.7, "c_Dz": 1.8, "k_d": 3.0, "k_z": 6.5}


@pytest.fixture(scope="module")
def calibrated():
    truth = vehicles.get("hummingbird")
    for name, factor in FACTORS.items():
        truth[name] *= factor
    believed, fitted, results = calibrate(truth, seed=4, info=True)
    return truth, believed, fitted, results


def test_rotor_drag_within_a_percent_parasitic_drag_within_fifteen(calibrated):
    truth, believed, fitted, _ = calibrated
    for name in ("k_d", "k_z"):
        assert believed[name] == pytest.approx(truth[name], rel=0.01), name
    for name in ("c_Dx", "c_Dy", "c_Dz"):
        assert believed[name] == pytest.approx(truth[name], rel=0.15), name
    assert believed["k_h"] == pytest.approx(truth["k_h"], rel=0.1)
    # the residual is the sensors' noise: IMU 0.0102 m/s2, mocap velocity and attitude through the regressors
    assert 0.0102 < fitted["rms_residual"] < 0.05


def test_fitted_drag_force_matches_where_the_filter_uses_it(calibrated):
    """At the airspeeds of the gust study (up to ~5 m/s) the drag force is within 2 %."""
    truth, believed, _, _ = calibrated
    real, model = MultirotorParams.from_quad_params(truth), MultirotorParams.from_quad_params(believed)
    speeds = [hover_rotor_speed(real)] * 4
    still = np.array(body_wrench(real, (0, 0, 0), speeds, (0, 0, 0))[0])
    for airspeed in [(3, 0, 0), (0, -3, 0), (0, 0, 2), (3, -3, 1.5), (-4, 2.5, -1)]:
        drag = np.array(body_wrench(real, (0, 0, 0), speeds, airspeed)[0]) - still
        fitted = np.array(body_wrench(model, (0, 0, 0), speeds, airspeed)[0]) - still
        assert np.linalg.norm(fitted - drag) < 0.02 * np.linalg.norm(drag), airspeed


def test_only_the_drag_changes_and_the_flight_is_the_paper_s(calibrated):
    truth, believed, _, results = calibrated

    def same(a, b):
        if isinstance(a, dict):
            return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
        return np.array_equal(a, b)

    assert truth.keys() == believed.keys()
    assert [k for k in truth if k not in COEFFICIENTS and not same(truth[k], believed[k])] == []
    desired = results["flat"]["x"]
    for waypoint in calibration_waypoints(5.0):
        assert np.min(np.linalg.norm(desired - waypoint, axis=1)) < 0.03
    # SE(3) control has no drag feed-forward: with 3x to 6.5x rotor drag the vehicle lags by metres, but flies
    # each leg, at up to about 3 m/s
    assert np.all(np.max(results["state"]["x"], axis=0) > 4.0)
    assert 2.5 < np.max(np.abs(results["state"]["v"])) < 4.0
    assert results["time"][-1] == pytest.approx(15.0, abs=0.01)


def test_a_vehicle_that_cannot_fly_the_calibration_is_an_error():
    heavy = vehicles.get("hummingbird")
    heavy["mass"] *= 30
    with pytest.raises(CalibrationError, match="OVER_SPEED"):
        calibrate(heavy)
