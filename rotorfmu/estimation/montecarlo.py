"""Monte Carlo studies: seeded trials on the study engine (:mod:`rotorfmu.studies`).

Trial i of a study with seed S is ``trial(S + i)``: it draws everything it needs from
its own seed, so a result does not depend on how many workers ran it, or in which
order. A trial that raises, or whose worker process dies, is recorded as failed with
its reason, and the study goes on. By default a ``LocalCluster`` with one
single-threaded worker process per core runs the trials (pythonfmu FMUs share one
interpreter lock, so threads would not help); ``scheduler=ADDRESS`` uses an existing
dask cluster instead.
"""

from ..studies.engine import ProgressBar, StudyFailed, StudyInterrupted, connect, run_trials

__all__ = ["ProgressBar", "StudyFailed", "StudyInterrupted", "connect", "run_study"]


def _seeded(trial, seed):
    return trial(seed)


class _SeededBatch:
    """``trial(seed)`` for the engine's ``function(seed=...)``, and the trial's batch of seeds as its ``batch``."""

    def __init__(self, trial):
        self.trial = trial

    def __call__(self, seed):
        return self.trial(seed)

    def batch(self, arguments):
        return self.trial.batch([a["seed"] for a in arguments])


def run_study(
    trial,
    trials,
    seed=0,
    *,
    workers=None,
    scheduler=None,
    progress=True,
    connect_timeout=10.0,
    writer=None,
    finished=None,
):
    """Run ``trial(seed + i)`` for i = 0 .. trials - 1 on dask; one row per trial.

    Parameters
    ----------
    trial : callable
        ``trial(seed) -> dict`` of the trial's drawn parameters and results. Must be
        picklable (a module-level function or a ``functools.partial`` of one). With a
        ``batch`` attribute (``batch(seeds) -> [row or None]``, e.g.
        :class:`~rotorfmu.estimation.wind_batch.WindUkfTrial`), each worker runs its share
        of trials as one batch (see :func:`rotorfmu.studies.run_share`).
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
        Seconds to wait for ``scheduler`` (and again for its first worker, or for any
        worker once it has none left).
    writer : object, optional
        Takes the rows as they finish (:class:`rotorfmu.studies.output.RowWriter`), so
        that whatever ends the study keeps them; see :func:`rotorfmu.studies.run_trials`.
    finished : dict, optional
        ``{i: row}``: trials already done (a stopped study's rows, to resume it), kept and
        not run again.

    Returns
    -------
    pandas.DataFrame
        Sorted by seed: ``seed``, ``status`` ("ok" or "failed"), ``reason``, the
        trial's own columns and ``wall_time``.

    Raises
    ------
    UserError
        If ``scheduler`` cannot be reached or has no workers.
    StudyInterrupted
        On Ctrl-C; its ``table`` holds the finished trials.
    StudyFailed
        If the cluster lost its workers or ``writer`` could not write; its ``table``
        holds the finished trials.
    """
    import functools

    function = functools.partial(_seeded, trial) if getattr(trial, "batch", None) is None else _SeededBatch(trial)
    return run_trials(
        function,
        [{"seed": seed + i} for i in range(trials)],
        workers=workers,
        scheduler=scheduler,
        progress=progress,
        connect_timeout=connect_timeout,
        writer=writer,
        finished=finished,
    )
