"""``rotorfmu sweep``: an SSP system over a grid or Latin hypercube of parameter values, on dask."""

import os
import signal
import sys
import time
from pathlib import Path

from ..errors import SimulationError, UserError

DEFAULT_OUT, DEFAULT_PLOT = "sweep.csv", "sweep.png"
WORKERS_PER_CORE = 8  # local worker processes allowed per core


def add_parser(subparsers):
    """Register the ``sweep`` sub-command."""
    p = subparsers.add_parser(
        "sweep",
        help="run an SSP system over a grid of parameter values on dask",
        description="Run SYSTEM once per point of the full grid of the --vary ranges (or of --samples points of a "
        "Latin hypercube over them) on a dask LocalCluster or an existing scheduler. Each run is what "
        "'rotorfmu simulate SYSTEM --set NAME=VALUE' gives. One CSV row per run: the varied values, "
        "status, reason, the final value and largest magnitude of every recorded vehicle output "
        "(final.vehicle.x[1], max_abs.vehicle.x[1], ...), the tracking error against the trajectory "
        "(tracking_error_rms, tracking_error_max, m) and the peak rotor speed (rad/s). A failed run is "
        "a row with its reason; the sweep goes on.",
    )
    p.add_argument("system", metavar="SYSTEM", help="system file (.ssd or .ssp)")
    p.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="COMPONENT.VARIABLE=START:STOP:N",
        help="N evenly spaced values from START to STOP (repeatable: the full grid of all); with "
        "--samples, COMPONENT.VARIABLE=START:STOP",
    )
    p.add_argument("--samples", metavar="M", help="M points of a Latin hypercube over the ranges instead of the grid")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="COMPONENT.VARIABLE=VALUE",
        help="a value for every run (repeatable)",
    )
    p.add_argument("--stop-time", metavar="T", help="stop time in s (default: the system's)")
    p.add_argument("--step", metavar="H", help="base communication step in s (default: the system's)")
    p.add_argument(
        "--algorithm",
        default="gauss-seidel",
        metavar="{gauss-seidel,jacobi}",
        help="the master's algorithm (default gauss-seidel); jacobi is refused at a step too coarse for the "
        "system's sampled loop, as by simulate",
    )
    p.add_argument(
        "--seed",
        metavar="S",
        help="the Integer parameter 'seed' of every component that has one; also seeds the Latin hypercube (default 0)",
    )
    p.add_argument("--workers", metavar="K", help="worker processes of the local cluster (default: one per core)")
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="address of an existing dask scheduler (tcp://host:port); its workers must see SYSTEM at the same path",
    )
    p.add_argument(
        "--timeout",
        default="10",
        metavar="SECONDS",
        help="how long to wait for --scheduler and its first worker (default 10 s)",
    )
    p.add_argument(
        "--out",
        metavar="sweep.csv",
        help=f"CSV, one row per run; with neither --out nor --plot, {DEFAULT_OUT} and {DEFAULT_PLOT}",
    )
    p.add_argument(
        "--max-runs",
        metavar="N",
        help="refuse a sweep of more runs than N (default 100000): a typo in N or --samples "
        "would otherwise start a sweep that cannot end",
    )
    p.add_argument("--plot", metavar="sweep.png", help="tracking error and peak rotor speed against each varied value")
    p.add_argument(
        "--no-progress", action="store_true", help="no progress bar on stderr (there is none when it is no terminal)"
    )
    p.set_defaults(run=run)


def integer(text, option, low):
    """``text`` as an int >= ``low``, or a UserError naming ``option``."""
    from ..parsing import integer as parse

    try:
        value = parse(text)
    except (TypeError, ValueError):
        raise UserError(f"{option} {text!r}: not an integer") from None
    if value < low:
        raise UserError(f"{option} {value}: must be at least {low}")
    return value


def seconds(text, option):
    """``text`` as a finite positive number, or a UserError naming ``option``."""
    from ..parsing import real

    try:
        value = real(text)
    except (TypeError, ValueError):
        raise UserError(f"{option} {text!r}: not a number") from None
    if not value > 0 or value == float("inf"):
        raise UserError(f"{option} {text!r}: must be a positive finite number of seconds")
    return value


def cluster_options(args):
    """``(workers, scheduler, timeout)`` from the shared study options, checked."""
    if args.workers is not None and args.scheduler is not None:
        raise UserError("--workers and --scheduler exclude each other: the scheduler's cluster has its own workers")
    workers = integer(args.workers, "--workers", 1) if args.workers is not None else None
    cores = os.cpu_count() or 1
    if workers is not None and workers > WORKERS_PER_CORE * cores:
        raise UserError(
            f"--workers {workers}: more than {WORKERS_PER_CORE} per core ({WORKERS_PER_CORE * cores} here), each a "
            "process of its own; for a bigger cluster start one and give --scheduler"
        )
    return workers, args.scheduler, seconds(args.timeout, "--timeout")


def interrupted(stop, out, what):
    """Say in one line that the study ``stop`` was stopped by a signal; exit 130 (SIGINT) or 143 (SIGTERM).

    Its finished rows are already in ``out`` (the study engine's writer kept them). The stop is
    decided: a Ctrl-C or SIGTERM that lands while the process exits is the same stop, not a kill.
    """
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)
    table = stop.table
    kept = f"; the finished ones are in {out}" if out and len(table) else ""
    print(f"rotorfmu: interrupted after {len(table)} of {stop.total} {what}{kept}", file=sys.stderr)
    raise SystemExit(128 + stop.signum)


def failed(stop, out, writer):
    """The one line of a study that stopped early (lost workers, a full disk): exit 1, finished rows kept."""
    kept = ""
    if writer is not None and writer.rows and not writer.rescued:
        kept = f"; {writer.rows} of them kept in {out} (marked partial)"
    error = SimulationError(f"{stop}{kept}")
    error.label = "study stopped"
    return error


def all_failed(frame, out):
    """The one line of a study whose every run failed (exit 1): the first reason, where the rows are."""
    where = f"; the reasons are in {out}" if out else ""
    error = SimulationError(f"all {len(frame)} runs failed, the first: {frame['reason'].iloc[0]}{where}")
    error.label = "study failed"
    return error


def run(args):
    """Check everything, run the sweep (rows streamed to the CSV), write the figure, print a summary."""
    from ..cli.simulate import parse_assignments
    from ..studies import StudyFailed, StudyInterrupted, sweep
    from ..studies.design import parse_range
    from ..studies.output import RowWriter
    from ..studies.parameter_sweep import MAX_RUNS, load
    from ..studies.plots import sweep_plot
    from .options import check_algorithm
    from .outputs import check_plot_path, guard_outputs, save_figure, system_inputs

    system = Path(args.system)
    if not system.is_file():
        raise UserError(f"{args.system}: no such system file")
    samples = integer(args.samples, "--samples", 1) if args.samples is not None else None
    max_runs = integer(args.max_runs, "--max-runs", 1) if args.max_runs is not None else MAX_RUNS
    if not args.vary:
        raise UserError("nothing to vary: give at least one --vary COMPONENT.VARIABLE=START:STOP:N")
    vary = {}
    for item in args.vary:
        name, spec = parse_range(item, samples=samples is not None)
        if name in vary:
            raise UserError(f"--vary {name}: given twice")
        vary[name] = spec
    fixed = parse_assignments(args.set)
    for name in fixed:
        if name in vary:
            raise UserError(f"--set {name}: also varied with --vary")
    stop_time = seconds(args.stop_time, "--stop-time") if args.stop_time is not None else None
    step = seconds(args.step, "--step") if args.step is not None else None
    seed = integer(args.seed, "--seed", 0) if args.seed is not None else None
    if seed is not None and seed > 2**31 - 1:
        raise UserError(f"--seed {seed}: must be at most 2147483647 (an FMI Integer)")
    workers, scheduler, timeout = cluster_options(args)
    if not args.out and not args.plot:
        args.out, args.plot = DEFAULT_OUT, DEFAULT_PLOT
    outputs = {"--out": args.out or None, "--plot": args.plot or None}
    guard_outputs(outputs, {"the system file": system})
    if args.plot:
        check_plot_path(args.plot)
    loaded = load(system, stop_time, step)
    check_algorithm(args.algorithm, loaded, fixed, vary)
    guard_outputs(outputs, system_inputs(loaded))
    writer = RowWriter(args.out, "--out") if args.out else None
    start = time.perf_counter()
    try:
        frame = sweep(
            system,
            vary,
            samples=samples,
            stop_time=stop_time,
            step_size=step,
            seed=seed,
            parameters=fixed,
            algorithm=args.algorithm,
            workers=workers,
            scheduler=scheduler,
            progress=not args.no_progress and sys.stderr.isatty(),  # a bar in a log is noise
            connect_timeout=timeout,
            max_runs=max_runs,
            writer=writer,
        )
    except StudyInterrupted as stop:
        interrupted(stop, args.out, "runs")
    except StudyFailed as stop:
        raise failed(stop, args.out, writer) from None
    except BaseException:
        if writer is not None:
            writer.discard()  # refused before it ran: nothing is written
        raise
    elapsed = time.perf_counter() - start
    ok = int((frame["status"] == "ok").sum())
    if not ok:
        raise all_failed(frame, args.out)
    if args.plot:
        save_figure(
            lambda path: sweep_plot(frame, list(vary), path, title=f"{system.name}: {len(frame)} runs"), args.plot
        )
    where = f"scheduler {scheduler}" if scheduler else f"{workers or os.cpu_count() or 1} local workers"
    outputs = " and ".join(p for p in (args.out, args.plot) if p)
    print(
        f"{system.name}: {len(frame)} runs ({ok} ok, {len(frame) - ok} failed); {elapsed:.1f} s on {where} -> {outputs}"
    )
