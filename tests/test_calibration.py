"""Calibration on real Crazyflie flights (NanoBench, tests/data/nanobench): read, fit on some, predict another.

The flights are real: Vicon, the onboard IMU and the motors' PWM of a Crazyflie 2.1
(Ullah & Baca 2026, arXiv 2603.09908, BSD-3-Clause, LICENSE beside them). The truth
the fit is held to is the held-out flight's own accelerometer.
"""

import gzip
from pathlib import Path

import numpy as np
import pytest

from rotorfmu.calibration import fit, logs, model, parameters, replay, report
from rotorfmu.errors import UserError
from tests.support.cli import refused, rotorfmu

DATA = Path(__file__).parent / "data" / "nanobench"
CIRCLE, FIGURE8, HELIX, OVAL = (
    DATA / f"{name}.csv.gz"
    for name in ("B2_circle_fast_rep2", "B3_figure8_fast_rep2", "B5_helix_fast_rep2", "B7_oval_fast_rep2")
)


@pytest.fixture(scope="module")
def flights():
    return {path.name.split("_")[1]: logs.read_log(path) for path in (CIRCLE, FIGURE8, OVAL)}


@pytest.fixture(scope="module")
def fitted(flights):
    """Fitted on the circle and the figure-eight (every 10th flying row), the oval held out."""
    return fit.fit([flights["circle"], flights["figure8"]], every=10, max_evaluations=25)


def test_reader_gives_si_units_and_the_imu_frame(flights):
    log = flights["circle"]
    assert len(log) == 4225 and log.pwm.shape == (4225, 4)
    assert np.all(np.diff(log.time) > 0) and log.time[0] == 0.0
    assert 0.0 <= log.pwm.min() and log.pwm.max() <= 1.0
    assert 2.9 < log.battery_voltage.min() < log.battery_voltage.max() < 4.2
    rest = ~log.motors_on
    rest[np.argmax(log.motors_on) :] = False
    # at rest the accelerometer reads gravity in the (tilt-corrected) body frame: R^T (0, 0, g)
    R = log.rotation_matrices()[rest]
    gravity = np.einsum("nji,j->ni", R, np.array([0.0, 0.0, logs.GRAVITY]))
    assert np.abs(log.accel[rest].mean(axis=0) - gravity.mean(axis=0)).max() < 0.02
    # the motion-capture body frame and the IMU's differ by a few degrees, no more
    angle = np.degrees(np.arccos((np.trace(log.tilt) - 1) / 2))
    assert 0.5 < angle < 5.0
    # flying: motors on and clear of the ground; the touchdown's 10 g shocks are outside
    assert 3000 < log.flying.sum() < log.motors_on.sum()
    assert np.abs(log.accel[log.flying]).max() < 2.5 * logs.GRAVITY


def _broken(tmp_path, edit, rows=60):
    import pandas as pd

    with gzip.open(CIRCLE, "rt") as stream:
        table = pd.read_csv(stream, nrows=rows)
    table = edit(table) if edit else table
    path = tmp_path / "broken.csv"
    table.to_csv(path, index=False)
    return path


@pytest.mark.parametrize(
    "edit, fragments",
    [
        (lambda t: t.drop(columns=["pwr_pm_vbat"]), ["column 'pwr_pm_vbat' missing"]),
        (
            lambda t: t.assign(imu_acc_y=t.imu_acc_y.where(t.index != 6)),
            ["column 'imu_acc_y', row 7", "not a finite number"],
        ),
        (lambda t: t.assign(t=t.t.where(t.index != 9, t.t[3])), ["column 't', row 10", "does not increase"]),
        (
            lambda t: t.assign(motor_motor_m3=t.motor_motor_m3.where(t.index != 4, 70000)),
            ["column 'motor_motor_m3', row 5", "outside [0, 65535]"],
        ),
        (lambda t: t.assign(imu_acc_z=t.imu_acc_z * logs.GRAVITY), ["column 'imu_acc_z'", "reads 9.81 g at rest"]),
    ],
)
def test_bad_logs_name_the_column_and_row(tmp_path, edit, fragments):
    path = _broken(tmp_path, edit)
    with pytest.raises(UserError) as error:
        logs.read_log(path)
    for fragment in fragments:
        assert fragment in str(error.value)


def test_bad_log_on_the_command_line_is_one_line_exit_2(tmp_path):
    path = _broken(tmp_path, lambda t: t.assign(motor_motor_m1=-1))
    result = rotorfmu("calibrate", path, "--out", tmp_path / "fitted.ssv")
    refused(result, "column 'motor_motor_m1', row 1", "outside [0, 65535]")


@pytest.fixture(scope="module")
def trimmed(fitted, flights):
    """The fit trimmed on the held-out oval's takeoff (its centre of mass and accelerometer x, y bias)."""
    return fit.trim(fitted, flights["oval"])


def test_fit_predicts_a_flight_it_never_saw(fitted, trimmed, flights):
    oval = flights["oval"]
    before = report.accel_rmse(fitted.vehicle, model.as_dict(model.start_vector()), oval)
    after = report.accel_rmse(fitted.vehicle, trimmed.values, oval)
    # the bounds for unseen flights (x, y 0.12 and z 0.6 m/s^2), met on the held-out oval with margin
    assert after[0] <= 0.08 and after[1] <= 0.11 and after[2] <= 0.3, after
    # RotorPy's Crazyflie with Forster's PWM map is far off this heavier vehicle in z
    assert before[2] > 5 * after[2]
    # hover speeds near sqrt(m g / (4 k_eta))
    _, _, speeds = model.predict(fitted.vehicle, trimmed.values, oval)
    hover = np.sqrt(fitted.vehicle.mass * logs.GRAVITY / (4 * fitted.vehicle.k_eta))
    assert 0.9 * hover < speeds[oval.flying].mean() < 1.1 * hover
    assert all(np.isfinite(fitted.std[name]) for name in model.NAMES)


def test_fitted_moments_are_physical(fitted, trimmed, flights):
    """The moment path: a PWM delay of tens of ms, the rotors above the centre of mass, inertia off its bounds."""
    v = fitted.values
    # the logged PWM leads the gyroscope's angular acceleration by 30-40 ms (cross-correlation, notebook 08)
    assert 0.015 < v["pwm_delay"] < 0.05
    # the controller holds off a nose-up moment in forward flight: the H-force acting above the centre of mass
    assert -0.04 < v["com_z"] < -0.01
    assert "Ixx" not in fitted.at_bound and "Iyy" not in fitted.at_bound
    # the oval's trim moves only its own parameters, and its centre of mass stays within a few mm
    assert {k for k in model.NAMES if trimmed.values[k] != v[k]} <= set(fit.PER_FLIGHT)
    assert abs(trimmed.values["com_x"]) < 0.005 and abs(trimmed.values["com_y"]) < 0.005
    # residuals are correlated in time: the autocorrelation-consistent deviations exceed the independent-row ones
    for name in ("omega_0", "k_pwm", "k_pwm_volt", "pwm_delay"):
        assert fitted.std[name] > 1.5 * fitted.std_iid[name], name


def test_parameter_sets_round_trip(fitted, tmp_path):
    from rotorfmu.cosim.ssv import read_ssv

    files = parameters.write_parameter_sets(fitted, tmp_path / "fitted.ssv")
    body = read_ssv(files["vehicle"]).as_dict()
    assert body["k_eta"] == pytest.approx(fitted.vehicle.k_eta)
    assert body["tau_m"] == pytest.approx(fitted.values["tau_m"])
    assert body["rotor_pos[1,1]"] == pytest.approx(fitted.vehicle.rotor_pos[0][0] - fitted.values["com_x"])
    assert read_ssv(files["motors"]).as_dict()["rotor_speed_max"] >= parameters.rotor_speed_max(fitted.values)
    again = parameters.read_fit(files["system"])
    assert again.values == pytest.approx(fitted.values)
    assert again.flights == fitted.flights and again.held == fitted.held


def test_replay_flies_the_plant_fmus_open_loop(trimmed, flights, tmp_path):
    """The held-out oval, trimmed on its takeoff, flown 0.5 s open loop by the PWM-driven plant FMUs."""
    files = parameters.write_parameter_sets(trimmed, tmp_path / "fitted.ssv")
    oval = flights["oval"]
    table = replay.replay(trimmed, files, oval, horizon=0.5, every=150)
    accel, position = replay.errors(table, oval)
    assert accel[2] <= 0.6
    done = np.all(np.isfinite(table["x_pred"]), axis=1)
    assert 15 <= done.sum() <= 30
    # 0.5 s ahead the vehicle has moved ~0.5 m; the bound is 0.15 m, met with margin, and the plant
    # beats extrapolating the measured velocity (x + 0.5 v) by a third
    moved = np.linalg.norm(table["x_measured"][done] - oval.position[done], axis=1)
    guess = oval.position[done] + 0.5 * oval.velocity[done]
    constant_velocity = np.sqrt(np.mean(np.sum((guess - table["x_measured"][done]) ** 2, axis=1)))
    assert moved.mean() > 0.3
    assert position <= 0.11 and position < 0.67 * constant_velocity, (position, constant_velocity)
    replay.write_csv(table, tmp_path / "pred.csv")
    header = (tmp_path / "pred.csv").read_text().splitlines()[0].split(",")
    assert header[:4] == ["time", "accel[1]", "accel[2]", "accel[3]"] and "x_pred[3]" in header
