"""``sweep``: an SSP system run over a grid (or a Latin hypercube) of parameter values, one row per run.

Each run is the run ``rotorfmu simulate SYSTEM --set NAME=VALUE ...`` makes: the same
loader, the same master, the same seeds. Its row holds the varied values under their
own names, ``status`` and ``reason``, and the metrics of :func:`metrics`.
"""

import functools
import math
from pathlib import Path

import numpy as np

from ..errors import SimulationError, UserError
from .design import grid, latin_hypercube
from .engine import run_trials

_LOADED = {}


def load(path, stop_time=None, step_size=None):
    """The system at ``path`` loaded as a sweep loads it (FMUs built on demand), once per process."""
    return _system(str(Path(path).resolve()), stop_time, step_size)


def _system(path, stop_time, step_size):
    """The loaded system (once per worker process and arguments)."""
    from ..cosim.system import load_system
    from ..provision import build_on_demand

    key = (path, stop_time, step_size)
    if key not in _LOADED:
        _LOADED[key] = load_system(path, stop_time=stop_time, step_size=step_size, resolve_fmu=build_on_demand)
    return _LOADED[key]


def _components(system, model, name):
    """Names of the components called ``name``, or else of those whose FMU's model is ``model``."""
    names = [c.name for c in system.components]
    if name in names:
        return [name]
    return [c.name for c in system.components if c.model_description.modelName == model]


class MetricsRecorder:
    """The metrics of :func:`metrics`, gathered chunk by chunk while the master runs.

    A master's recorder (``write(times, values)``): it keeps a few numbers per column
    (the last value, the largest magnitude, the sums of the tracking error), never the
    points, so a run's memory does not grow with its simulated time.

    Parameters
    ----------
    names : list of str
        The recorded columns (``component.variable``), in the order of the values.
    vehicles, trajectories : sequence of str
        As :func:`metrics`.
    """

    def __init__(self, names, vehicles=("vehicle",), trajectories=()):
        names = list(names)
        where = {name: i for i, name in enumerate(names)}
        self._vehicle = [where[n] for v in vehicles for n in names if n.startswith(f"{v}.")]
        self._vehicle_names = [names[i] for i in self._vehicle]
        self._tracking = None
        if trajectories and vehicles:
            actual = [f"{vehicles[0]}.x[{i}]" for i in (1, 2, 3)]
            desired = [f"{trajectories[0]}.x[{i}]" for i in (1, 2, 3)]
            if all(a in where for a in actual) and all(d in where for d in desired):
                self._tracking = ([where[a] for a in actual], [where[d] for d in desired])
        self._speeds = [i for i, n in enumerate(names) if n.split(".", 1)[-1].startswith("rotor_speeds[")]
        self.points = 0
        self._final = np.full(len(self._vehicle), math.nan)
        self._max_abs = np.full(len(self._vehicle), -math.inf)
        self._squares, self._error_max, self._peak = 0.0, -math.inf, -math.inf

    def write(self, time, values):
        """Take a chunk of rows: ``time`` shape (n,), ``values`` shape (n, columns)."""
        if not len(time):
            return
        self.points += len(time)
        chosen = values[:, self._vehicle]
        self._final = chosen[-1].copy()
        self._max_abs = np.maximum(self._max_abs, np.max(np.abs(chosen), axis=0))
        if self._tracking is not None:
            actual, desired = self._tracking
            error = np.linalg.norm(values[:, actual] - values[:, desired], axis=1)
            self._squares += float(np.sum(error**2))
            self._error_max = float(np.maximum(self._error_max, np.max(error)))
        if self._speeds:
            self._peak = float(np.maximum(self._peak, np.max(values[:, self._speeds])))

    def row(self):
        """The metrics so far (NaN where there are no points), keyed as :func:`metrics` says."""
        n = self.points
        row = {}
        for name, final, largest in zip(self._vehicle_names, self._final, self._max_abs):
            row[f"final.{name}"] = float(final) if n else math.nan
            row[f"max_abs.{name}"] = float(largest) if n else math.nan
        if self._tracking is not None:
            row["tracking_error_rms"] = math.sqrt(self._squares / n) if n else math.nan
            row["tracking_error_max"] = self._error_max if n else math.nan
        row["peak_rotor_speed"] = self._peak if self._speeds and n else math.nan
        return row


def metrics(results, vehicles=("vehicle",), trajectories=()):
    """The metrics of one run's :class:`~rotorfmu.cosim.results.Results`.

    Returns
    -------
    dict
        ``final.<c>.<v>`` and ``max_abs.<c>.<v>`` for every recorded output of the
        vehicle components; with a trajectory, ``tracking_error_rms`` and
        ``tracking_error_max`` (m, the distance between the vehicle's ``x`` and the
        trajectory's ``x`` over all points); ``peak_rotor_speed`` (rad/s, the largest
        recorded ``rotor_speeds[i]`` of any component); NaN where there are no points.
    """
    recorder = MetricsRecorder(results.names, vehicles, trajectories)
    recorder.write(results.time, results.values)
    return recorder.row()


def run_point(path, stop_time, step_size, algorithm, seed, fixed, **varied):
    """One run of the sweep on a worker: the system at ``path`` with ``fixed`` and ``varied`` set.

    The metrics are gathered as the run goes (:class:`MetricsRecorder`); the master keeps
    only its last points, so the run's memory is flat in simulated time. Returns the
    row's metrics with ``status`` "failed" and the master's reason if the run stopped
    early (the metrics then cover the points recorded up to there) or if a vehicle
    output is not finite.
    """
    from ..cosim.master import Master

    system = _system(path, stop_time, step_size)
    vehicles = _components(system, "Multirotor", "vehicle")
    trajectories = _components(system, "Trajectory", "trajectory")
    status, reason = "ok", ""
    with Master(system, algorithm=algorithm, parameters={**fixed, **varied}, seed=seed, max_points=2) as master:
        recorder = MetricsRecorder(master.names, vehicles, trajectories)
        master.add_writer(recorder)
        try:
            master.run(stop_time)
        except SimulationError as error:
            if error.results is None:
                raise
            status, reason = "failed", str(error)
        last = master.time
    row = recorder.row()
    if status == "ok":
        bad = [k[len("final.") :] for k, v in row.items() if k.startswith("final.") and not math.isfinite(v)]
        if bad:
            status, reason = "failed", f"{bad[0]} is not finite at t = {last:g} s"
    return {**row, "status": status, "reason": reason}


def check_names(system, names, values_of):
    """Refuse names that are not settable variables of ``system`` and values they cannot take (UserError)."""
    from ..cosim.system import check_settable, coerce

    for name in names:
        where = f"--vary {name}"
        component, _, variable_name = name.partition(".")
        info = system.component(component)
        variable = info.variable(variable_name, where)
        check_settable(info, variable, where)
        if variable.type not in ("Real", "Integer"):
            raise UserError(f"{where}: {variable.type} variables cannot be swept (Real or Integer only)")
        linked = [str(link) for link in system.links if link.target is info and link.input is variable]
        if linked:
            raise UserError(f"{where}: the input is connected ({linked[0]}); sweep a parameter or a free input")
        for value in values_of(name):
            coerce(variable, value, f"{where}={value!r}")


MAX_RUNS = 100_000  # runs a sweep makes unless told it may make more (``max_runs``, ``--max-runs``)


def count(vary, samples=None):
    """How many runs the sweep of ``vary`` (or ``samples`` points) makes, without making its points."""
    return int(samples) if samples is not None else math.prod(int(spec[2]) for spec in vary.values())


def points(vary, samples=None, seed=None, max_runs=MAX_RUNS):
    """The sweep's points: the grid of ``vary`` (``{name: (start, stop, n)}``), or ``samples`` points
    of a Latin hypercube over ``{name: (start, stop)}``; a UserError for more than ``max_runs``."""
    if not vary:
        raise UserError("sweep: nothing to vary; give at least one COMPONENT.VARIABLE=START:STOP:N")
    if samples is None:
        for name, spec in vary.items():
            if len(spec) != 3:
                raise UserError(f"--vary {name}: the grid needs (start, stop, n); or give samples")
    elif int(samples) < 1:
        raise UserError(f"--samples {samples}: must be at least 1")
    runs = count(vary, samples)
    if max_runs is not None and runs > max_runs:
        what = (
            f"--samples {runs}"
            if samples is not None
            else f"the grid of --vary ({' x '.join(str(int(s[2])) for s in vary.values())})"
        )
        raise UserError(f"{what}: {runs} runs, more than the limit of {max_runs}; give --max-runs {runs} to allow them")
    if samples is None:
        return grid(vary)
    return latin_hypercube({name: spec[:2] for name, spec in vary.items()}, samples, 0 if seed is None else seed)


def sweep(
    system,
    vary,
    *,
    samples=None,
    stop_time=None,
    step_size=None,
    seed=None,
    parameters=None,
    algorithm="gauss-seidel",
    workers=None,
    scheduler=None,
    progress=True,
    connect_timeout=10.0,
    max_runs=MAX_RUNS,
    writer=None,
):
    """Run ``system`` at every point of a grid (or Latin hypercube) of parameter values, on dask.

    Parameters
    ----------
    system : path-like
        An ``.ssd`` or ``.ssp`` file (workers load it from the same path).
    vary : dict
        ``{"component.variable": (start, stop, n)}``: ``n`` evenly spaced values from
        ``start`` to ``stop`` (both included), every combination; with ``samples``,
        ``(start, stop)``.
    samples : int, optional
        Run this many points of a Latin hypercube over the ranges instead of the grid
        (seeded by ``seed``, default 0).
    stop_time, step_size : float, optional
        Default: the system's DefaultExperiment.
    seed : int, optional
        Sets the Integer parameter ``seed`` of every component that has one (as
        ``rotorfmu simulate --seed``).
    parameters : dict, optional
        Fixed ``{"component.variable": value}`` for every run (as ``--set``).
    algorithm : {"gauss-seidel", "jacobi"}
    workers, scheduler, progress, connect_timeout, writer
        As :func:`rotorfmu.studies.run_trials`.
    max_runs : int or None
        Refuse a sweep of more runs than this (default :data:`MAX_RUNS`); None: no limit.

    Returns
    -------
    pandas.DataFrame
        One row per point, in the grid's order: the varied values, the metrics of
        :func:`metrics` (``final.vehicle.x[1]``, ``max_abs.vehicle.x[1]``, ...,
        ``tracking_error_rms``, ``tracking_error_max``, ``peak_rotor_speed``),
        ``status`` and ``reason``. It does not depend on the worker count.

    Raises
    ------
    UserError
        For a name the system does not have, a value it cannot take (outside the
        variable's min and max included), a bad range or algorithm, too many runs, or a
        first point the system refuses to initialise at: before any worker starts.
    StudyInterrupted
        On Ctrl-C, with the finished rows.
    StudyFailed
        If the cluster lost its workers or ``writer`` could not write, with the finished rows.
    """
    from ..cosim.master import Master

    path = str(Path(system).resolve())
    loaded = load(path, stop_time, step_size)  # refuses a bad system, stop time or step here, not per run
    chosen = points(vary, samples, seed, max_runs)
    check_names(loaded, list(vary), lambda name: sorted({p[name] for p in chosen}))
    fixed = dict(parameters or {})
    # what simulate checks, checked once here at the first point: the algorithm, the fixed
    # values, and that the system initialises there
    with Master(loaded, algorithm=algorithm, parameters={**fixed, **chosen[0]}, seed=seed, max_points=2) as probe:
        try:
            probe.initialize()
        except SimulationError:  # the run fails there: that is data, a failed row, not a mistake
            pass
    trial = functools.partial(run_point, path, stop_time, step_size, algorithm, seed, fixed)
    return run_trials(
        trial,
        chosen,
        workers=workers,
        scheduler=scheduler,
        progress=progress,
        label="runs",
        connect_timeout=connect_timeout,
        timing=False,
        writer=writer,
    )
