"""The wind-UKF Monte Carlo study's trials flown as fleets (issue 22 item 4): the rows are the one-by-one runs'.

A worker's share of trials flies its calibration flights as one fleet of native FMU systems and
then its hovers as another (:mod:`rotorfmu.estimation.wind_batch`); each row must equal the
trial run alone on the same native FMUs, and the flights must be physically right (the vehicle
holds its hover, the filter tracks the true wind).
"""

import numpy as np
import pytest

from rotorfmu import vehicles
from rotorfmu.estimation import WindUkfTrial, wind_ukf_trial, wind_ukf_trials
from rotorfmu.estimation.wind_study import hover_environment
from rotorfmu.studies import run_share
from rotorfmu.studies.fleet_runs import run_environments

SHORT = {"hover_time": 2.0, "calibration": {"distance": 2.0}, "fmus": "native"}
SEEDS = [40, 41, 42]


def assert_same_rows(batched, alone):
    """Numbers to 1e-12 (relative; 1e-15 absolute), everything else equal; the same columns in the same order."""
    assert list(batched) == list(alone)
    for key, value in alone.items():
        if isinstance(value, float):
            np.testing.assert_allclose(batched[key], value, rtol=1e-12, atol=1e-15, err_msg=key)
        else:
            assert batched[key] == value, key


@pytest.fixture(scope="module")
def alone():
    return [wind_ukf_trial(seed, **SHORT) for seed in SEEDS]


def test_a_batch_of_trials_gives_the_rows_of_the_trials_run_alone(alone):
    batched = wind_ukf_trials(SEEDS, **SHORT)
    for row, single in zip(batched, alone):
        assert row is not None
        assert_same_rows(row, single)
    for row in batched:  # and they are right: the filter found the wind, the fit the rotor drag
        assert all(0 < row[f"rmse_{axis}"] < 0.1 for axis in "xyz")
        assert row["k_d_fit"] == pytest.approx(row["k_d"], rel=0.02)


def test_the_pythonfmu_trials_and_rotorpys_gusts_do_not_batch():
    assert getattr(WindUkfTrial(fmus="native"), "batch", None) is not None
    for options in (
        {"fmus": "pythonfmu"},
        {"fmus": "native", "gusts": "rotorpy"},
        {"fmus": "native", "filter": "rotorpy"},
    ):
        assert getattr(WindUkfTrial(**options), "batch", None) is None
        assert wind_ukf_trials([1, 2], **options) == [None, None]  # the engine runs each alone


def test_a_vehicle_that_diverges_leaves_the_fleet_and_the_others_fly_on():
    """Three hovers, the middle one in a 400 m/s wind: it is left to run alone; the others are the runs alone."""
    qp = vehicles.get("hummingbird")

    def hover(mean):
        return hover_environment(qp, qp, mean, [0.8, 0.8, 0.8], 7, fmus="native")

    environments = [hover([1.0, -2.0, 0.5]), hover([400.0, 0.0, 0.0]), hover([-1.0, 0.0, 0.0])]
    flights = run_environments(environments, 2.0, [5, 6, 7])
    assert flights[1] is None
    for flight, env, seed in zip((flights[0], flights[2]), (hover([1.0, -2.0, 0.5]), hover([-1.0, 0.0, 0.0])), (5, 7)):
        single = env.run(t_final=2.0, seed=seed)
        assert flight["exit"] is single["exit"] and len(flight["time"]) == len(single["time"]) >= 201
        np.testing.assert_array_equal(flight["time"], single["time"])
        for group in ("state", "control", "imu_measurements", "mocap_measurements", "state_estimate"):
            for key, value in single[group].items():
                np.testing.assert_allclose(flight[group][key], value, rtol=0, atol=1e-12, err_msg=f"{group}.{key}")
        assert np.abs(flight["state"]["x"]).max() < 0.5  # it holds its hover in the gusts
        error = flight["state_estimate"]["filter_state"][100:, 3:6] - flight["state"]["wind"][100:]
        assert np.sqrt(np.mean(error**2)) < 0.5  # and the filter tracks the wind after its first second


def _leaving_seed_2(arguments):
    return [None if a["seed"] == 2 else {"seed_twice": 2 * a["seed"]} for a in arguments]


class HalfBatched:
    """A trial function whose batch leaves seed 2 to run alone."""

    def __call__(self, seed):
        return {"seed_twice": 2 * seed, "alone": True}

    batch = staticmethod(_leaving_seed_2)


def test_a_trial_the_batch_leaves_runs_alone_in_its_share():
    rows = dict(run_share(HalfBatched(), [(i, {"seed": s}) for i, s in enumerate([1, 2, 3])]))
    assert [rows[i]["seed_twice"] for i in range(3)] == [2, 4, 6]
    assert [rows[i].get("alone", False) for i in range(3)] == [False, True, False]
    assert rows[0]["wall_time"] == rows[2]["wall_time"]  # the batch's time shared out
