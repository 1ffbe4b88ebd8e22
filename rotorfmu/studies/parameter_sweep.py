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


CHUNK = 256  # steps of a batch's outputs kept before they go to the runs' recorders
_TEMPLATES = {}


def _template(system, algorithm):
    """An initialised master of ``system`` at its start values, once per worker process (the fleet's pattern)."""
    from ..cosim.master import Master

    key = (id(system), algorithm)
    entry = _TEMPLATES.get(key)
    if entry is None or entry[0] is not system:
        master = Master(system, algorithm=algorithm, max_points=2)
        master.initialize()
        entry = _TEMPLATES[key] = (system, master)
    return entry[1]


def _values(system, fixed, varied, seed):
    """A run's ``{component.variable: value}`` as :class:`~rotorfmu.cosim.master.Master` applies them."""
    from ..cosim.system import coerce

    values = {}
    if seed is not None:
        for info in system.components:
            v = info.variables.get("seed")
            if v is not None and v.type == "Integer" and v.causality == "parameter":
                values[f"{info.name}.seed"] = int(seed)
    for key, value in {**fixed, **varied}.items():
        component, _, name = key.partition(".")
        values[key] = coerce(system.component(component).variable(name, key), value, f"--set {key}")
    return values


def run_points(path, stop_time, step_size, algorithm, seed, fixed, points):
    """Many runs of the sweep as one batch: the rows :func:`run_point` gives, one per point of ``points``.

    The runs are the members of one :class:`~rotorfmu.cosim.fleet.Fleet` (replicated
    from one master of the system), all stepped by one C call per step; each feeds its
    own :class:`MetricsRecorder`. A run whose FMU fails, or whose outputs turn
    non-finite, leaves the batch with the reason its master would give (the metrics up to
    there) and the others go on. Where the fleet cannot sweep in C (a Jacobi run, no
    compiler), each point is :func:`run_point`.
    """
    from ..cosim.fleet import Fleet
    from ..cosim.system import check_grid

    system = _system(path, stop_time, step_size)
    single = [functools.partial(run_point, path, stop_time, step_size, algorithm, seed, fixed, **p) for p in points]
    if algorithm != "gauss-seidel":
        return [run() for run in single]
    template = _template(system, algorithm)
    real = [name for name, kind in zip(template.names, template.types) if kind == "Real"]
    fleet = Fleet.replicate(template, [_values(system, fixed, p, seed) for p in points], [], real, label="run")
    if fleet is None:
        return [run() for run in single]
    vehicles = _components(system, "Multirotor", "vehicle")
    trajectories = _components(system, "Trajectory", "trajectory")
    recorders = [MetricsRecorder(real, vehicles, trajectories) for _ in points]
    n = len(points)
    stop = system.stop_time if stop_time is None else float(stop_time)
    steps = check_grid(system.start_time, stop, system.step_size, "stop time")
    status, reason = ["ok"] * n, [""] * n
    history = np.empty((min(CHUNK, steps + 1), n, len(real)))
    times = np.empty(len(history))
    owner = getattr(template, "_owner", None)  # the master's rank of a non-finite output's likely source
    plan = template.sweep_plan()
    column_of = [plan.columns[template.names.index(name)] for name in real]
    filled = 0

    def flush():
        nonlocal filled
        for i, recorder in enumerate(recorders):
            keep = int(kept[i])
            if keep:
                recorder.write(times[:keep], history[:keep, i])
        filled = 0
        kept[:] = 0

    kept = np.zeros(n, dtype=np.int64)  # rows of the chunk each run keeps
    active = np.arange(n)
    try:
        for k in range(steps + 1):
            if k:
                failures = []
                fleet.step(active, failures)
                for error in failures:
                    i = error.index
                    status[i], reason[i] = "failed", _master_reason(error.error)
                failed = {error.index for error in failures}
                active = np.array([i for i in active if i not in failed], dtype=np.int64)
            t = system.start_time + k * system.step_size
            history[filled] = fleet.outputs
            times[filled] = t
            kept[active] = filled + 1
            finite = np.isfinite(fleet.outputs[active]).all(axis=1)
            for i in active[~finite]:
                bad = np.flatnonzero(~np.isfinite(fleet.outputs[i]))
                if owner is not None:
                    bad = sorted(bad, key=lambda j: owner[column_of[j]])
                component, _, variable = real[bad[0]].partition(".")
                value = fleet.outputs[i, bad[0]]
                status[i] = "failed"
                reason[i] = f"component {component!r} output {variable} is {value} at t = {t:.10g} s (non-finite)"
            active = active[finite]
            filled += 1
            if filled == len(history) or not len(active):
                flush()
            if not len(active):
                break
        if filled:
            flush()
    finally:
        fleet.close()
    out = []
    for i, recorder in enumerate(recorders):
        row = recorder.row()
        if status[i] == "ok":
            bad = [key[len("final.") :] for key, v in row.items() if key.startswith("final.") and not math.isfinite(v)]
            if bad:
                status[i], reason[i] = "failed", f"{bad[0]} is not finite at t = {stop:g} s"
        out.append({**row, "status": status[i], "reason": reason[i]})
    return out


def _master_reason(error):
    """A failed FMU call as the master words a run's stop (``Master._simulation_error``)."""
    at = f" at t = {error.time:.10g} s" if error.time is not None else ""
    log = f": {error.log}" if error.log else ""
    return f"component {error.component!r} failed{at} ({error.reason}){log}"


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
    # a worker runs its share of the points as one batch (run_share): one fleet, one C call per step
    trial.batch = functools.partial(run_points, path, stop_time, step_size, algorithm, seed, fixed)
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
