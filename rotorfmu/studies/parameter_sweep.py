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
    row = {}
    n = len(results)
    for vehicle in vehicles:
        for name in results.columns(f"{vehicle}."):
            column = results[name]
            row[f"final.{name}"] = float(column[-1]) if n else math.nan
            row[f"max_abs.{name}"] = float(np.max(np.abs(column))) if n else math.nan
    if trajectories and vehicles:
        actual = [f"{vehicles[0]}.x[{i}]" for i in (1, 2, 3)]
        desired = [f"{trajectories[0]}.x[{i}]" for i in (1, 2, 3)]
        if all(a in results for a in actual) and all(d in results for d in desired):
            error = np.linalg.norm(np.column_stack([results[a] - results[d] for a, d in zip(actual, desired)]), axis=1)
            row["tracking_error_rms"] = float(np.sqrt(np.mean(error**2))) if n else math.nan
            row["tracking_error_max"] = float(np.max(error)) if n else math.nan
    speeds = [name for name in results.names if name.split(".", 1)[1].startswith("rotor_speeds[")]
    row["peak_rotor_speed"] = (
        float(np.max(results.values[:, [results.names.index(s) for s in speeds]])) if speeds and n else math.nan
    )
    return row


def run_point(path, stop_time, step_size, algorithm, seed, fixed, **varied):
    """One run of the sweep on a worker: the system at ``path`` with ``fixed`` and ``varied`` set.

    Returns the row's metrics with ``status`` "failed" and the master's reason if the
    run stopped early (the metrics then cover the points recorded up to there) or if a
    vehicle output is not finite.
    """
    from ..cosim.master import simulate

    system = _system(path, stop_time, step_size)
    vehicles = _components(system, "Multirotor", "vehicle")
    trajectories = _components(system, "Trajectory", "trajectory")
    status, reason = "ok", ""
    try:
        results = simulate(system, stop_time=stop_time, algorithm=algorithm, parameters={**fixed, **varied}, seed=seed)
    except SimulationError as error:
        if error.results is None:
            raise
        results, status, reason = error.results, "failed", str(error)
    row = metrics(results, vehicles, trajectories)
    if status == "ok":
        bad = [k[len("final.") :] for k, v in row.items() if k.startswith("final.") and not math.isfinite(v)]
        if bad:
            status, reason = "failed", f"{bad[0]} is not finite at t = {results.time[-1]:g} s"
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


def points(vary, samples=None, seed=None):
    """The sweep's points: the grid of ``vary`` (``{name: (start, stop, n)}``), or ``samples`` points
    of a Latin hypercube over ``{name: (start, stop)}``."""
    if not vary:
        raise UserError("sweep: nothing to vary; give at least one COMPONENT.VARIABLE=START:STOP:N")
    if samples is None:
        for name, spec in vary.items():
            if len(spec) != 3:
                raise UserError(f"--vary {name}: the grid needs (start, stop, n); or give samples")
        return grid(vary)
    if int(samples) < 1:
        raise UserError(f"--samples {samples}: must be at least 1")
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
    workers, scheduler, progress, connect_timeout
        As :func:`rotorfmu.studies.run_trials`.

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
        For a name the system does not have, a value it cannot take, or a bad range,
        before anything runs.
    StudyInterrupted
        On Ctrl-C, with the finished rows.
    """
    path = str(Path(system).resolve())
    loaded = _system(path, stop_time, step_size)  # refuses a bad system, stop time or step here, not per run
    chosen = points(vary, samples, seed)
    check_names(loaded, list(vary), lambda name: sorted({p[name] for p in chosen}))
    fixed = dict(parameters or {})
    if fixed:
        from ..cosim.master import Master

        Master(loaded, parameters=fixed, seed=seed).close()  # the fixed values checked once, here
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
    )
