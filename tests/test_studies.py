"""The study engine on real dask: a worker killed by its trial, no workers, one table for any worker count."""

import logging
import os

import numpy as np
import pytest

from rotorfmu.errors import UserError
from rotorfmu.studies import connect, run_trials


def trial(seed, kill=()):
    """Seeded numbers; for a seed in ``kill`` the worker process exits on the spot (no exception, no cleanup)."""
    if seed in kill:
        os._exit(7)
    gen = np.random.default_rng(seed)
    return {"pid": os.getpid(), "draw": float(gen.uniform())}


def killer(seed):
    return trial(seed, kill=(2,))


TRIALS = [{"seed": s} for s in range(5)]


@pytest.fixture(scope="module")
def two_workers():
    return run_trials(killer, TRIALS, workers=2, progress=False)


def test_a_trial_that_kills_its_worker_is_a_failed_row_and_the_study_goes_on(two_workers):
    assert list(two_workers["seed"]) == [0, 1, 2, 3, 4]
    assert list(two_workers["status"]) == ["ok", "ok", "failed", "ok", "ok"]
    assert two_workers["reason"][2] == (
        "worker died (KilledWorker): the process running the trial exited, on two workers in turn"
    )
    assert np.isnan(two_workers["draw"][2])
    for i in (0, 1, 3, 4):
        assert two_workers["draw"][i] == np.random.default_rng(i).uniform()
    assert os.getpid() not in set(two_workers["pid"].dropna())  # the trials ran in worker processes


def test_the_table_does_not_depend_on_the_worker_count(two_workers):
    one = run_trials(killer, TRIALS, workers=1, progress=False, timing=False)
    assert "wall_time" not in one
    columns = ["seed", "draw", "status", "reason"]
    assert one[columns].fillna(-1).equals(two_workers[columns].fillna(-1))


def test_a_scheduler_without_workers_is_one_error_within_the_timeout():
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=0, processes=True, dashboard_address=":0", silence_logs=logging.CRITICAL) as cluster:
        with pytest.raises(UserError, match=r"has no workers \(none joined within 1 s\)"):
            connect(cluster.scheduler_address, timeout=1)
        with pytest.raises(UserError, match="has no workers"):
            run_trials(killer, TRIALS, scheduler=cluster.scheduler_address, connect_timeout=1, progress=False)


def _batched_killer(arguments):
    """A share run as one batch: the batch dies with its worker if a killing seed is in it."""
    if any(a["seed"] == 2 for a in arguments):
        os._exit(7)
    return [{**trial(a["seed"]), "batched": len(arguments)} for a in arguments]


class Batched:
    """A trial function with a ``batch`` attribute (as the sweep's), picklable at module level."""

    def __call__(self, seed):
        return {**trial(seed, kill=(2,)), "batched": 1}

    batch = staticmethod(_batched_killer)


def test_a_batched_share_whose_worker_dies_runs_again_trial_by_trial(two_workers):
    rows = run_trials(Batched(), [{"seed": s} for s in range(16)], workers=2, progress=False, timing=False)
    assert list(rows["status"]) == ["ok", "ok", "failed"] + ["ok"] * 13
    assert rows["reason"][2].startswith("worker died")
    # shares of 2 (16 trials, 2 workers, 4 shares each): seeds 2-3 were one, its worker died, run again alone
    assert list(rows["batched"][[0, 1, 3]]) == [2, 2, 1] and set(rows["batched"][4:]) == {2}
    for i in [0, 1] + list(range(3, 16)):
        assert rows["draw"][i] == np.random.default_rng(i).uniform()
