"""The dask study runner: seeds, independence of the worker count, failures recorded."""

import functools
import io

import numpy as np
import pytest

from rotorfmu.estimation.montecarlo import ProgressBar, run_study


def noisy_trial(seed, fail_on=()):
    if seed in fail_on:
        raise RuntimeError(f"diverged at seed {seed}")
    gen = np.random.default_rng(seed)
    return {"draw": float(gen.uniform()), "rmse": float(gen.normal())}


@pytest.fixture(scope="module")
def two_worker_result():
    return run_study(functools.partial(noisy_trial, fail_on=(12,)), 6, seed=10, workers=2, progress=False)


def test_results_do_not_depend_on_the_worker_count(two_worker_result):
    one = run_study(functools.partial(noisy_trial, fail_on=(12,)), 6, seed=10, workers=1, progress=False)
    cols = ["seed", "draw", "rmse", "status"]
    assert one[cols].fillna(-1).equals(two_worker_result[cols].fillna(-1))


def test_each_trial_uses_seed_plus_index(two_worker_result):
    assert list(two_worker_result["seed"]) == [10, 11, 12, 13, 14, 15]
    ok = two_worker_result[two_worker_result.status == "ok"]
    for _, row in ok.iterrows():
        assert row["draw"] == np.random.default_rng(int(row["seed"])).uniform()


def test_a_failed_trial_is_recorded_and_the_study_goes_on(two_worker_result):
    failed = two_worker_result[two_worker_result.status == "failed"]
    assert list(failed["seed"]) == [12]
    assert "diverged at seed 12" in failed["reason"].iloc[0]
    assert (two_worker_result.status == "ok").sum() == 5


def test_progress_bar_reaches_the_total():
    out = io.StringIO()
    bar = ProgressBar(3, stream=out)
    for failed in (False, True, False):
        bar.update(failed)
    assert "3/3 trials, 1 failed" in out.getvalue()
    assert out.getvalue().endswith("\n")


def test_an_existing_scheduler_runs_the_same_study():
    import logging

    from dask.distributed import LocalCluster

    with LocalCluster(
        n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=logging.CRITICAL
    ) as cluster:
        remote = run_study(
            functools.partial(noisy_trial, fail_on=(12,)),
            6,
            seed=10,
            scheduler=cluster.scheduler_address,
            progress=False,
        )
    local = run_study(functools.partial(noisy_trial, fail_on=(12,)), 6, seed=10, workers=1, progress=False)
    assert remote.drop(columns="wall_time").fillna(-1).equals(local.drop(columns="wall_time").fillna(-1))
