"""The wind-UKF protocol: draws, a scored trial, seeds, failures recorded and the study going on."""

import functools

import numpy as np
import pandas as pd
import pytest

from rotorfmu import vehicles
from rotorfmu.estimation import run_study, wind_ukf_trial
from rotorfmu.estimation.report import box_plot, by_filter, describe, summary
from rotorfmu.estimation.wind_study import MISMATCHED, believed_params, draw, randomised, rotorpy_drag_fit

SHORT = {"hover_time": 2.0, "calibration": {"distance": 2.0}}


def test_draws_follow_the_protocol_from_the_trial_seed():
    gen = np.random.default_rng(7)
    expected = gen.uniform(0.75, 1.25), *gen.uniform(0, 2, 3), *gen.uniform(0, 10, 2)
    d = draw(7)
    assert [d[f"{n}_factor"] for n in ("mass", "c_Dx", "c_Dy", "c_Dz", "k_d", "k_z")] == [float(e) for e in expected]
    np.testing.assert_array_equal(d["wind_mean"], gen.uniform(-3, 3, 3))
    np.testing.assert_array_equal(d["wind_sigma"], gen.uniform(0.6, 1.0, 3))
    base = vehicles.get("hummingbird")
    truth = randomised(base, d)
    assert truth["mass"] == base["mass"] * d["mass_factor"] and truth["k_z"] == base["k_z"] * d["k_z_factor"]
    assert truth["Ixx"] == base["Ixx"]


@pytest.fixture(scope="module")
def trial():
    return wind_ukf_trial(11, **SHORT)


def test_a_trial_scores_the_estimate_against_the_true_wind(trial):
    assert trial["vehicle"] == "hummingbird"
    d = draw(11)
    assert trial["wind_mean_x"] == d["wind_mean"][0] and trial["sigma_w"] == d["wind_sigma"][2]
    for axis in "xyz":
        assert 0 < trial[f"rmse_{axis}"] < 0.1
        assert trial[f"gust_std_{axis}"] > 0.1  # the wind did vary
    assert trial["k_d_fit"] == pytest.approx(trial["k_d"], rel=0.02)


def test_a_trial_is_a_function_of_its_seed(trial):
    assert wind_ukf_trial(11, **SHORT) == trial
    assert wind_ukf_trial(12, **SHORT)["rmse_x"] != trial["rmse_x"]


def trial_with_failures(seed):
    """Seed 21: too heavy to fly the calibration; seed 22: blown away in the hover."""
    overrides = {21: {"mass_factor": 30.0}, 22: {"wind_mean": [400.0, 0.0, 0.0]}}.get(seed)
    return wind_ukf_trial(seed, overrides=overrides, **SHORT)


@pytest.fixture(scope="module")
def study():
    return run_study(trial_with_failures, 4, seed=20, workers=2, progress=False)


def test_failed_trials_are_recorded_with_their_reason_and_the_study_goes_on(study):
    assert list(study["seed"]) == [20, 21, 22, 23]
    assert list(study["status"]) == ["ok", "failed", "failed", "ok"]
    # rotor drag holds the falling vehicle below the 20 m/s of OVER_SPEED: it is caught as FLY_AWAY
    assert "CalibrationError" in study["reason"][1] and "FLY_AWAY" in study["reason"][1]
    assert "TrialFailed" in study["reason"][2] and "hover" in study["reason"][2]
    assert study["rmse_x"][[0, 3]].notna().all() and study["rmse_x"][[1, 2]].isna().all()


def test_summary_counts_failed_trials_as_not_under(study, tmp_path):
    s = summary(study)
    assert (s["trials"], s["ok"], s["failed"]) == (4, 2, 2)
    assert s["under"] == 6 and s["fraction_under"] == 0.5 and s["fraction_under_ok"] == 1.0
    assert describe(study).startswith("4 trials (2 ok, 2 failed): 6/12 per-axis wind RMSEs under 0.5 m/s (50.0 %)")
    path = box_plot(study, tmp_path / "mc.png")
    assert path.stat().st_size > 10_000


def test_worker_count_does_not_change_the_results(study):
    one = run_study(functools.partial(wind_ukf_trial, **SHORT), 1, seed=23, workers=1, progress=False)
    pd.testing.assert_series_equal(
        one.drop(columns="wall_time").iloc[0], study.drop(columns="wall_time").iloc[3], check_names=False
    )


# -- issue 16: RotorPy's gusts, RotorPy's filter on the same flights, model mismatch ---------------------------


def test_rotorpy_gusts_and_a_mismatch_leave_the_other_draws_alone():
    mil, rotorpy, off, more = draw(7), draw(7, "rotorpy"), draw(7, mismatch=0.05), draw(7, mismatch=0.1)
    for other in (rotorpy, off):
        assert all(other[f"{n}_factor"] == mil[f"{n}_factor"] for n in ("mass", "c_Dx", "k_d", "k_z"))
        np.testing.assert_array_equal(other["wind_mean"], mil["wind_mean"])
    # the same uniform quantile, in RotorPy's sig U(30, 60) instead of a standard deviation U(0.6, 1.0)
    np.testing.assert_allclose((rotorpy["wind_sigma"] - 30) / 30, (mil["wind_sigma"] - 0.6) / 0.4, atol=1e-12)
    errors = np.array([off[f"{n}_error"] for n in MISMATCHED])
    assert np.all(np.abs(errors) <= 0.05) and np.all(errors != 0)
    assert all(mil[f"{n}_error"] == 0 for n in MISMATCHED)
    np.testing.assert_allclose([more[f"{n}_error"] for n in MISMATCHED], 2 * errors)


def test_the_believed_vehicle_is_off_in_mass_inertia_and_rotor_constants_only():
    truth = vehicles.get("hummingbird")
    d = draw(3, mismatch=0.1)
    believed = believed_params(truth, d)
    assert believed["mass"] == pytest.approx(truth["mass"] * (1 + d["mass_error"]))
    for key in ("Ixx", "Iyy", "Izz"):
        assert believed[key] == pytest.approx(truth[key] * (1 + d["inertia_error"]))
    assert believed["k_eta"] == pytest.approx(truth["k_eta"] * (1 + d["k_eta_error"]))
    assert believed["k_m"] == pytest.approx(truth["k_m"] * (1 + d["k_m_error"]))
    assert all(believed[k] == truth[k] for k in ("c_Dx", "k_d", "k_z", "k_h", "rotor_radius"))


def test_the_studys_rotorpy_gusts_are_rotorpys_own_sequence():
    """The hover's recorded wind is RotorPy 3.0.0's DrydenGust driven from the same seed, sample for sample."""
    from rotorfmu.estimation.wind_study import hover_in_gusts
    from support.rotorpy_gusts import rotorpy_dryden_gust

    qp = vehicles.get("hummingbird")
    mean, sigma = np.array([1.0, -2.0, 0.5]), np.array([30.0, 45.0, 60.0])
    wind = hover_in_gusts(qp, qp, mean, sigma, 123, hover_time=0.5, gusts="rotorpy")["state"]["wind"]
    np.random.seed(123)
    theirs = rotorpy_dryden_gust()(dt=0.01, avg_wind=mean, sig_wind=sigma)
    samples = np.array([theirs.update(0.0, None) for _ in range(len(wind) + 1)])
    # RotorPy's first call, update(0, x_0), is overwritten by the first step's, as in RotorPy's loop
    np.testing.assert_allclose(wind, samples[1:], rtol=0, atol=1e-12)
    assert np.all(np.std(wind, axis=0) > 0.01)  # the gusts did vary


def test_rotorpys_calibration_is_its_curve_fit():
    from scipy.optimize import curve_fit

    gen = np.random.default_rng(4)
    n, mass = 400, 0.6
    v = gen.uniform(-3, 3, (n, 3))
    accel = 0.02 * v * np.abs(v) + 0.05 * gen.standard_normal((n, 3))
    thrust = np.full(n, 5.0)
    accel[:, 2] += thrust / mass
    flight = {
        "state": {"q": np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)), "v": v},
        "imu_measurements": {"accel": accel},
        "control": {"cmd_thrust": thrust[:, None]},
    }
    fitted = rotorpy_drag_fit(flight, mass)
    accel[:, 2] -= thrust / mass
    for i, name in enumerate(("c_Dx", "c_Dy", "c_Dz")):
        (a,), _ = curve_fit(lambda x, a: a * x**2, v[:, i], np.abs(accel[:, i]))
        assert fitted[name] == pytest.approx(mass * a, rel=1e-6)


@pytest.fixture(scope="module")
def both():
    return wind_ukf_trial(31, gusts="rotorpy", filter="both", mismatch=0.05, **SHORT)


def test_both_filters_score_the_same_flight_under_mismatch(both):
    assert (both["gusts"], both["filter"], both["mismatch"]) == ("rotorpy", "both", 0.05)
    d = draw(31, "rotorpy", 0.05)
    assert all(both[f"{n}_error"] == d[f"{n}_error"] for n in MISMATCHED)
    assert both["k_flap"] > 0 and both["motor_noise_std"] > 0 and both["accel_random_walk"] > 0
    assert both["sigma_u"] == d["wind_sigma"][0] and 30 <= both["sigma_u"] <= 60
    for axis in "xyz":
        assert 0 < both[f"rmse_{axis}"] < 2 and 0 < both[f"rotorpy_rmse_{axis}"] < 10  # scored, not diverged
    alone = wind_ukf_trial(31, gusts="rotorpy", filter="rotorpy", mismatch=0.05, **SHORT)
    # RotorPy's filter in the loop (Environment(estimator=...)) on its own flight: identical draws, gusts, noise
    assert alone["filter"] == "rotorpy" and alone["gust_std_x"] == both["gust_std_x"]
    for axis in "xyz":
        assert alone[f"rmse_{axis}"] == pytest.approx(both[f"rotorpy_rmse_{axis}"], rel=1e-9)


def test_both_becomes_one_row_per_filter(both, tmp_path):
    frame = by_filter(pd.DataFrame([{"seed": 31, "status": "ok", "reason": "", **both}]))
    assert list(frame["filter"]) == ["ours", "rotorpy"] and "rotorpy_rmse_x" not in frame
    assert frame["rmse_x"].tolist() == [both["rmse_x"], both["rotorpy_rmse_x"]]
    assert box_plot(frame, tmp_path / "both.png").stat().st_size > 10_000


def test_a_failed_trial_of_both_filters_is_a_failure_of_each():
    rows = pd.DataFrame(
        [
            {
                "seed": 1,
                "status": "ok",
                "reason": "",
                "filter": "both",
                "rmse_x": 0.1,
                "rmse_y": 0.1,
                "rmse_z": 0.1,
                "rotorpy_rmse_x": 0.7,
                "rotorpy_rmse_y": 0.2,
                "rotorpy_rmse_z": 0.3,
            },
            {"seed": 2, "status": "failed", "reason": "FLY_AWAY"},
        ]
    )
    frame = by_filter(rows, "both")
    assert sorted(zip(frame["seed"], frame["filter"], frame["status"])) == [
        (1, "ours", "ok"),
        (1, "rotorpy", "ok"),
        (2, "ours", "failed"),
        (2, "rotorpy", "failed"),
    ]
    assert summary(frame[frame["filter"] == "rotorpy"])["under"] == 2
    assert summary(frame[frame["filter"] == "ours"])["fraction_under"] == 0.5
