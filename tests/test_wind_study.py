"""The wind-UKF protocol: draws, a scored trial, seeds, failures recorded and the study going on."""

import functools

import numpy as np
import pandas as pd
import pytest

from rotorfmu import vehicles
from rotorfmu.estimation import run_study, wind_ukf_trial
from rotorfmu.estimation.report import box_plot, describe, summary
from rotorfmu.estimation.wind_study import draw, randomised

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
    pd.testing.assert_series_equal(one.drop(columns="wall_time").iloc[0],
                                   study.drop(columns="wall_time").iloc[3], check_names=False)
