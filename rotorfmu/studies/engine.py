"""The study engine: a list of independent trials on dask, one row each, nothing lost.

A trial is a picklable function and the keyword arguments of one call. The engine
runs them on a dask cluster (a ``LocalCluster`` of single-threaded worker processes,
or an existing scheduler) and gathers one row per trial: the trial's arguments, what
it returned, ``status`` ("ok" or "failed") and ``reason``. The guarantees:

- a trial that raises is a failed row with the exception as its reason;
- a trial whose worker process dies (a crash in an FMU, ``os._exit``, the kernel's OOM
  killer) is run once more on a fresh worker, and if that worker dies too, it is a
  failed row with reason ``worker died ...``; the study goes on;
- at most one trial is given to each worker thread at a time (a function with a ``batch``
  attribute gets a share of trials it runs as one batch; if that worker dies, each trial
  of the share runs again alone), so a dying worker takes down no other trial, and the
  table does not depend on the worker count;
- a scheduler that cannot be reached, or has no worker within the timeout, is a
  :class:`~rotorfmu.errors.UserError` (one line);
- Ctrl-C (KeyboardInterrupt) or SIGTERM raises :class:`StudyInterrupted` carrying the
  table of the finished trials; a second Ctrl-C while they are being kept is the same stop;
- a cluster left without workers for the timeout (the only worker of an external
  scheduler killed) raises :class:`StudyFailed`, with the finished trials;
- with a ``writer`` each row goes to the disk as it finishes, so whatever ends the study
  (a signal, lost workers, a full disk) the finished rows are kept;
- a tqdm progress bar on stderr.
"""

import itertools
import logging
import os
import signal
import threading
import time
import traceback

import pandas as pd

from ..errors import SimulationError, UserError

META = ("status", "reason", "wall_time")


class StudyInterrupted(KeyboardInterrupt):
    """A study stopped by the user; :attr:`table` holds the trials finished before.

    Attributes
    ----------
    table : pandas.DataFrame
        The rows of the finished trials, in the study's order.
    total : int
        The number of trials the study had.
    signum : int
        The signal that stopped it (SIGINT for Ctrl-C, or SIGTERM).
    """

    def __init__(self, table, total, signum=signal.SIGINT):
        super().__init__(f"interrupted after {len(table)} of {total} trials")
        self.table = table
        self.total = total
        self.signum = int(signum)


def _reason(error):
    frames = traceback.extract_tb(error.__traceback__)
    where = f" ({os.path.basename(frames[-1].filename)}:{frames[-1].lineno})" if frames else ""
    return f"{type(error).__name__}: {error}{where}"


def _call(function, arguments):
    """Run one trial on a worker: its row (never raises for a failing trial)."""
    start = time.perf_counter()
    try:
        row = dict(function(**arguments))
        row.setdefault("status", "ok")
        row.setdefault("reason", "")
    except Exception as error:  # noqa: BLE001 - a failed trial is data, not a crash
        row = {"status": "failed", "reason": _reason(error)}
    row["wall_time"] = time.perf_counter() - start
    return row


class ProgressBar:
    """A tqdm bar on stderr (or ``stream``): ``done/total trials, k failed``."""

    def __init__(self, total, label="trials", stream=None, disable=False):
        from tqdm import tqdm

        self.failed = 0
        self._bar = tqdm(
            total=total,
            unit=label,
            file=stream,
            disable=disable,
            dynamic_ncols=True,
            bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} {unit}{postfix} [{elapsed}<{remaining}]",
        )

    def update(self, failed=False):
        """One more trial finished (``failed``: it failed)."""
        if failed:
            self.failed += 1
            self._bar.set_postfix_str(f"{self.failed} failed", refresh=False)
        self._bar.update(1)
        if self._bar.n == self._bar.total:
            self.close()

    def close(self):
        """End the bar's line."""
        self._bar.close()


def connect(scheduler, timeout=10.0):
    """A dask ``Client`` of the scheduler at ``scheduler`` with at least one worker, or a UserError.

    Parameters
    ----------
    scheduler : str
        ``tcp://host:port`` (any address dask accepts).
    timeout : float
        Seconds to wait for the scheduler, then as long again for a first worker.
    """
    from dask.distributed import Client

    try:
        client = Client(scheduler, timeout=timeout)
    except Exception as error:  # noqa: BLE001 - OSError, TimeoutError, ValueError for a bad address, ...
        reason = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        raise UserError(f"cannot reach a dask scheduler at {scheduler!r} within {timeout:g} s: {reason}") from None
    try:
        client.wait_for_workers(1, timeout=timeout)
    except Exception:  # noqa: BLE001 - dask raises TimeoutError (of asyncio or of builtins, by version)
        client.close()
        raise UserError(
            f"the dask scheduler at {scheduler!r} has no workers (none joined within {timeout:g} s)"
        ) from None
    return client


def _ignore_interrupts(dask_worker=None):
    """In a worker process (main thread): leave Ctrl-C to the client, which stops the study."""
    import signal
    import threading

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def _quiet_on_interrupt():
    """A dask worker plugin: the local workers (also those restarted after a death) ignore SIGINT.

    The terminal sends Ctrl-C to the whole process group; the client ends the study
    and the cluster, so the workers need not print their own tracebacks.
    """
    from distributed.diagnostics.plugin import WorkerPlugin

    class QuietOnInterrupt(WorkerPlugin):
        name = "rotorfmu-quiet-on-interrupt"

        def setup(self, worker):
            worker.loop.add_callback(_ignore_interrupts)

    return QuietOnInterrupt()


def _local_client(workers):
    import dask
    from dask.distributed import Client, LocalCluster

    # The engine retries a trial whose worker died itself (once); dask need not. One task
    # per worker thread, so that a dying worker takes no other trial with it.
    with dask.config.set({"distributed.scheduler.allowed-failures": 0, "distributed.scheduler.worker-saturation": 1.0}):
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            silence_logs=logging.CRITICAL,
        )
    client = Client(cluster)
    client.register_plugin(_quiet_on_interrupt())
    return client, cluster


def _died(error):
    """The reason of a trial whose worker died twice (dask's KilledWorker; no address, so
    that the table does not depend on the cluster)."""
    return "worker died (KilledWorker): the process running the trial exited, on two workers in turn"


def run_share(function, share):
    """Run one worker's share of the study: ``[(index, arguments), ...]`` -> ``[(index, row), ...]``.

    The seam between the engine and its workers. A function with a ``batch`` attribute
    (``batch(list of arguments) -> list of rows``, e.g. :func:`rotorfmu.studies.parameter_sweep.run_points`,
    which flies a share's runs as one fleet) runs a share of several trials as one batch;
    each row's ``wall_time`` is then the batch's time over its size. A trial whose row the
    batch gives as None runs alone after it; if the batch itself raises, each trial runs
    alone, so a failure stays its own trial's.
    """
    batch = getattr(function, "batch", None)
    if batch is None or len(share) < 2:
        return [(i, _call(function, arguments)) for i, arguments in share]
    start = time.perf_counter()
    try:
        rows = [None if row is None else dict(row) for row in batch([arguments for _, arguments in share])]
    except Exception:  # noqa: BLE001 - the trials alone say which failed and why
        return [(i, _call(function, arguments)) for i, arguments in share]
    each = (time.perf_counter() - start) / len(share)
    done = []
    for (i, arguments), row in zip(share, rows):
        if row is None:
            done.append((i, _call(function, arguments)))
            continue
        row.setdefault("status", "ok")
        row.setdefault("reason", "")
        row["wall_time"] = each
        done.append((i, row))
    return done


MAX_SHARE = 64  # trials of a batched function a worker runs as one batch, at most
SHARES_PER_THREAD = 4


class StudyFailed(SimulationError):
    """A study that stopped early: its workers were lost, or its output could not be written.

    Attributes
    ----------
    table : pandas.DataFrame
        The rows of the trials finished before (kept in the output, marked partial).
    total : int
        The number of trials the study had.
    """

    def __init__(self, message, table, total):
        super().__init__(message)
        self.table = table
        self.total = total


class _WorkersLost(Exception):
    pass


class _Signal(KeyboardInterrupt):
    def __init__(self, signum):
        super().__init__(signum)
        self.signum = signum


class _StudySignals:
    """SIGINT and SIGTERM during a study: the first one stops it, any later one is the same stop.

    While :attr:`armed`, the first signal raises :class:`_Signal` in the main thread;
    otherwise (starting the cluster, keeping the rows, shutting down) signals are only
    noted. A second Ctrl-C while the finished rows are being kept is thus taken as the
    first, and loses nothing. A signal the process ignores stays ignored.
    """

    def __init__(self):
        self.received = 0
        self.armed = False
        self._previous = {}

    def _handler(self, signum, frame):
        first = not self.received
        self.received = self.received or signum
        if first and self.armed:
            raise _Signal(signum)

    def arm(self):
        """From now on, the first signal stops the study (at once if one came already)."""
        self.armed = True
        if self.received:
            raise _Signal(self.received)

    def disarm(self):
        self.armed = False

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                previous = signal.getsignal(sig)
                if previous == signal.SIG_IGN:
                    continue
                self._previous[sig] = previous
                signal.signal(sig, self._handler)
        return self

    def __exit__(self, *exc):
        for sig, previous in self._previous.items():
            signal.signal(sig, previous if previous is not None else signal.SIG_DFL)
        self._previous.clear()
        return False


def run_trials(
    function,
    trials,
    *,
    workers=None,
    scheduler=None,
    progress=True,
    label="trials",
    connect_timeout=10.0,
    timing=True,
    writer=None,
    finished=None,
):
    """Run ``function(**arguments)`` for every ``arguments`` in ``trials`` on dask; one row per trial.

    Parameters
    ----------
    function : callable
        ``function(**arguments) -> dict`` of the trial's results. Must be picklable (a
        module-level function or a ``functools.partial`` of one).
    trials : list of dict
        The arguments of each trial; they become the first columns of its row.
    workers : int, optional
        Worker processes of the local cluster (default: one per core).
    scheduler : str, optional
        Address of an existing dask scheduler; then ``workers`` is ignored.
    progress : bool
        Show a progress bar on stderr.
    label : str
        What the progress bar counts.
    connect_timeout : float
        Seconds to wait for ``scheduler`` and for its first worker; also how long the
        study waits for a worker when it has none left (then it stops, :class:`StudyFailed`;
        a local cluster, whose workers are restarted, is given at least ``LOCAL_RESTART`` s).
    timing : bool
        Add the ``wall_time`` column (s per trial; the only column that depends on the machine).
    writer : object, optional
        Takes each row as it finishes (``writer.add(index, row)``) and the final table at
        the end (``writer.finish(table, partial)``, ``partial`` the reason a study stopped
        early, else None), e.g. :class:`rotorfmu.studies.output.RowWriter`: the finished
        rows are on the disk whatever ends the study.
    finished : dict, optional
        ``{index: row}``: trials already done (e.g. the rows of a study that was stopped,
        read back to resume it); they are kept as they are (and given to ``writer`` first)
        and not run again. With every trial finished no cluster starts.

    Returns
    -------
    pandas.DataFrame
        In the order of ``trials``: the arguments, ``status`` ("ok" or "failed"),
        ``reason``, the trial's own columns (in the order an ok trial gives them) and
        ``wall_time``.

    Raises
    ------
    UserError
        If ``scheduler`` cannot be reached or has no workers.
    StudyInterrupted
        On SIGINT (Ctrl-C, once or more) or SIGTERM, with the finished trials' table.
    StudyFailed
        If every worker was lost for ``connect_timeout`` s, or ``writer`` could not
        write; with the finished trials' table.
    """
    from ..cosim.files import OutputFailed

    trials = [dict(t) for t in trials]
    keys = list(dict.fromkeys(k for t in trials for k in t))
    rows = {int(i): dict(row) for i, row in (finished or {}).items()}
    client = cluster = bar = None
    stop, failure, unexpected = 0, None, None
    with _StudySignals() as signals:
        try:
            if writer is not None:
                for i in sorted(rows):
                    writer.add(i, rows[i] if timing else {k: v for k, v in rows[i].items() if k != "wall_time"})
            if len(rows) == len(trials):
                return _finish(writer, table(rows, keys, timing))
            if scheduler is not None:
                client = connect(scheduler, connect_timeout)
            else:
                client, cluster = _local_client(workers or os.cpu_count() or 1)
            _quiet_dask()  # once dask is imported: it sets its loggers' levels when it is
            bar = ProgressBar(len(trials), label, disable=not progress)
            for i in sorted(rows):
                bar.update(failed=rows[i].get("status") != "ok")
            signals.arm()
            # a local worker that dies is restarted by its nanny, which may take a while on a
            # loaded machine; an external cluster's lost workers may never come back
            wait = connect_timeout if cluster is None else max(connect_timeout, LOCAL_RESTART)
            _gather(client, function, trials, rows, bar, writer, wait, timing)
        except _Signal as signal_:
            stop = signal_.signum
        except KeyboardInterrupt:  # raised by a handler of the caller's, or before ours was set
            stop = signals.received or signal.SIGINT
        except (OutputFailed, _WorkersLost) as error:
            failure = str(error)
        except BaseException as error:  # noqa: BLE001 - kept to raise once the rows are safe
            unexpected = error
        finally:
            signals.disarm()  # from here on a signal is noted, never raised: the rows are being kept
            if bar is not None:
                bar.close()
        done = table(rows, keys, timing)
        if not unexpected:
            stop = stop or (signals.received if len(rows) < len(trials) else 0)
        reason = None
        if stop:
            reason = f"interrupted after {len(rows)} of {len(trials)} {label} ({signal.Signals(stop).name})"
        elif failure:
            reason = f"{failure}; stopped after {len(rows)} of {len(trials)} {label}"
        elif unexpected:
            reason = f"stopped after {len(rows)} of {len(trials)} {label}: {_reason(unexpected)}"
        try:
            if writer is not None:
                if not rows:  # nothing finished: no file
                    writer.discard()
                else:
                    writer.finish(done, reason)
        except OutputFailed as error:
            failure = failure or str(error)
            reason = reason or f"{failure}; stopped after {len(rows)} of {len(trials)} {label}"
        finally:
            if client is not None:
                _shutdown(client, cluster)
    if unexpected is not None:
        raise unexpected
    if stop:
        raise StudyInterrupted(done, len(trials), stop) from None
    if failure:
        raise StudyFailed(reason, done, len(trials)) from None
    return done


def _finish(writer, done):
    """A study with nothing left to run: its table, written."""
    if writer is not None:
        writer.finish(done, None)
    return done


POLL = 0.05  # s between looks at finished trials
LOCAL_RESTART = 120.0  # s a local cluster may go without workers (its nannies restart them)
WORKER_CHECK = 0.5  # s between looks at the cluster's workers


def _gather(client, function, trials, rows, bar, writer, timeout, timing):
    """Submit the trials (one share per worker thread at a time), collect their rows into ``rows``."""
    from concurrent.futures import CancelledError

    from dask.distributed import as_completed
    from distributed import KilledWorker

    pending = iter([(i, t) for i, t in enumerate(trials) if i not in rows])
    running = as_completed()
    index, deaths, cancelled = {}, {}, {}
    threads = max(1, sum(client.nthreads().values()))
    alone_since, checked = None, time.monotonic()
    # a batched function gets shares of up to MAX_SHARE trials, about SHARES_PER_THREAD per worker
    # thread: batches, and still rows streamed (and kept on Ctrl-C) as the study goes
    size = 1
    if getattr(function, "batch", None) is not None:
        size = max(1, min(MAX_SHARE, -(-(len(trials) - len(rows)) // (SHARES_PER_THREAD * threads))))

    def submit(i=None):
        if i is None:
            share = [j for j, _ in itertools.islice(pending, size)]
            if not share:
                return False
        else:
            share = [i]
        future = client.submit(run_share, function, [(j, trials[j]) for j in share], pure=False)
        index[future.key] = share
        running.add(future)
        return True

    for _ in range(threads):
        submit()
    while not running.is_empty():
        if not running.has_ready():
            time.sleep(POLL)
            now = time.monotonic()
            if now - checked >= WORKER_CHECK:
                checked = now
                if client.status in ("closing", "closed"):
                    raise _WorkersLost(_SCHEDULER_LOST)
                answer = _threads(client)
                if answer is None:
                    continue
                threads = answer
                if threads:
                    alone_since = None
                    while running.count() < threads and submit():
                        pass
                elif alone_since is None:
                    alone_since = now
                elif now - alone_since > timeout:
                    raise _WorkersLost(
                        f"the dask cluster lost its workers: none for {timeout:g} s "
                        f"(a worker process was killed, or its machine went away)"
                    )
            continue
        for future in running.next_batch(block=False):
            share = index.pop(future.key)
            try:
                done = future.result()
            except CancelledError:
                # not the trials' doing: the scheduler forgot them (its connection was lost). They
                # have not run: once more each, and if that is cancelled too the cluster is gone.
                future.release()
                for i in share:
                    cancelled[i] = cancelled.get(i, 0) + 1
                    if cancelled[i] > 1 or client.status in ("closing", "closed"):
                        raise _WorkersLost(_SCHEDULER_LOST) from None
                    submit(i)
                continue
            except KilledWorker as error:
                future.release()
                if len(share) > 1:  # a share's worker died: each of its trials runs again alone
                    for i in share:
                        submit(i)
                    continue
                # Its worker died. Run it once more, alone on a fresh worker: a trial that was
                # only beside the culprit then succeeds, the culprit kills that worker too.
                (i,) = share
                deaths[i] = deaths.get(i, 0) + 1
                if deaths[i] == 1:
                    submit(i)
                    continue
                done = [(i, {"status": "failed", "reason": _died(error)})]
            except Exception as error:  # noqa: BLE001 - e.g. a trial whose result cannot be unpickled
                done = [(i, {"status": "failed", "reason": _reason(error)}) for i in share]
            future.release()
            for i, row in done:
                rows[i] = {**trials[i], **row}
                bar.update(failed=row["status"] != "ok")
                if writer is not None:
                    writer.add(i, rows[i] if timing else {k: v for k, v in rows[i].items() if k != "wall_time"})
            submit()


_SCHEDULER_LOST = "the dask scheduler went away (the connection to it was lost)"


def _threads(client):
    """The worker threads the scheduler has now, or None if it does not answer within a few seconds
    (a busy scheduler; one that went away shows in the client's status)."""
    try:
        return sum(client.nthreads(callback_timeout=10).values())
    except Exception:  # noqa: BLE001 - a timeout, a closed comm: it cannot say
        return None


def _quiet_dask():
    """dask's own log lines (a lost connection, a restarted worker, a vanishing scheduler) off
    stderr, from the study's start: the study says what happened in its one line."""
    names = [n for n in logging.root.manager.loggerDict if n.split(".")[0] in ("distributed", "tornado", "asyncio")]
    for name in ["distributed", "tornado", "asyncio", *names]:  # children with levels of their own too
        logging.getLogger(name).setLevel(logging.CRITICAL)


def _shutdown(client, cluster):
    try:
        client.close()
    finally:
        if cluster is not None:
            cluster.close()


def table(rows, keys, timing=True):
    """The study's DataFrame from ``{index: row}``: rows by index; columns the keys, ``status``,
    ``reason``, the trials' own (in the order an ok trial gives them, then those of failed
    ones), then ``wall_time`` (with ``timing``)."""
    ordered = [rows[i] for i in sorted(rows)]
    columns = list(keys) + ["status", "reason"]
    for row in sorted(ordered, key=lambda r: r["status"] != "ok"):
        columns += [k for k in row if k not in columns and k not in META]
    return pd.DataFrame(ordered, columns=columns + (["wall_time"] if timing else [])).reset_index(drop=True)
