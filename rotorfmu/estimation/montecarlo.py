"""Monte Carlo studies on dask.distributed: independent, seeded trials, failures kept.

Trial i of a study with seed S is ``trial(S + i)``: it draws everything it needs from
its own seed, so a result does not depend on how many workers ran it, or in which
order. A trial that raises is recorded as failed with its reason, and the study goes
on. By default a ``LocalCluster`` with one single-threaded worker process per core
runs the trials (pythonfmu FMUs share one interpreter lock, so threads would not
help); ``scheduler=ADDRESS`` uses an existing dask cluster instead.
"""

import logging
import os
import sys
import time
import traceback

import pandas as pd

from ..errors import UserError


def _run_one(trial, seed):
    start = time.perf_counter()
    try:
        row = dict(trial(seed))
        row.setdefault("status", "ok")
        row.setdefault("reason", "")
    except Exception as error:  # noqa: BLE001 - a failed trial is data, not a crash
        last = traceback.extract_tb(error.__traceback__)[-1]
        row = {"status": "failed", "reason": f"{type(error).__name__}: {error} ({os.path.basename(last.filename)}:{last.lineno})"}
    row["seed"] = seed
    row["wall_time"] = time.perf_counter() - start
    return row


class ProgressBar:
    """A one-line text progress bar on a stream (stderr by default)."""

    def __init__(self, total, label="trials", stream=None, width=30):
        self.total, self.label, self.width = total, label, width
        self.stream = sys.stderr if stream is None else stream
        self.done = 0
        self.failed = 0
        self.start = time.perf_counter()

    def update(self, failed=False):
        self.done += 1
        self.failed += int(failed)
        filled = int(self.width * self.done / self.total) if self.total else self.width
        elapsed = time.perf_counter() - self.start
        eta = elapsed / self.done * (self.total - self.done) if self.done else 0.0
        failures = f", {self.failed} failed" if self.failed else ""
        self.stream.write(f"\r[{'#' * filled}{'.' * (self.width - filled)}] {self.done}/{self.total} {self.label}"
                          f"{failures}  {elapsed:5.1f} s elapsed, {eta:5.1f} s left")
        if self.done == self.total:
            self.stream.write("\n")
        self.stream.flush()


def connect(scheduler, timeout=10.0):
    """A dask ``Client`` of the scheduler at ``scheduler``, or a UserError if it cannot be reached."""
    from dask.distributed import Client

    try:
        return Client(scheduler, timeout=timeout)
    except Exception as error:  # noqa: BLE001 - OSError, TimeoutError, ValueError for a bad address, ...
        reason = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        raise UserError(f"cannot reach a dask scheduler at {scheduler!r} within {timeout:g} s: {reason}") from None


def run_study(trial, trials, seed=0, *, workers=None, scheduler=None, progress=True, connect_timeout=10.0):
    """Run ``trial(seed + i)`` for i = 0 .. trials - 1 on dask; one row per trial.

    Parameters
    ----------
    trial : callable
        ``trial(seed) -> dict`` of the trial's drawn parameters and results. Must be
        picklable (a module-level function or a ``functools.partial`` of one).
    trials : int
        Number of trials (>= 1).
    seed : int
        Seed of trial 0.
    workers : int, optional
        Worker processes of the local cluster (default: one per core).
    scheduler : str, optional
        Address of an existing dask scheduler; then ``workers`` is ignored.
    progress : bool
        Show a progress bar on stderr.
    connect_timeout : float
        Seconds to wait for ``scheduler``.

    Returns
    -------
    pandas.DataFrame
        Sorted by seed: ``seed``, the trial's own columns, ``status`` ("ok" or
        "failed"), ``reason`` and ``wall_time``.

    Raises
    ------
    UserError
        If ``scheduler`` cannot be reached.
    """
    from dask.distributed import Client, LocalCluster, as_completed

    seeds = [seed + i for i in range(trials)]
    if scheduler is not None:
        client, cluster = connect(scheduler, connect_timeout), None
    else:
        n = workers or os.cpu_count() or 1
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                               silence_logs=logging.CRITICAL)
        client = Client(cluster)
    bar = ProgressBar(trials) if progress else None
    rows = []
    try:
        futures = client.map(_run_one, [trial] * trials, seeds, pure=False)
        for future in as_completed(futures):
            row = future.result()
            rows.append(row)
            if bar:
                bar.update(failed=row["status"] != "ok")
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return _table(rows)


def _table(rows):
    """Rows sorted by seed; columns: seed, the trials' own (in the order an ok trial gives them), status, reason, wall_time."""
    meta = ["status", "reason", "wall_time"]
    columns = ["seed"]
    for row in sorted(rows, key=lambda r: (r["status"] != "ok", r["seed"])):
        columns += [k for k in row if k not in columns and k not in meta]
    return pd.DataFrame(rows, columns=columns + meta).sort_values("seed").reset_index(drop=True)
