"""``rotorfmu sweep``: an SSP system over a grid or Latin hypercube of parameter values, on dask."""

import os
import sys
import time
from pathlib import Path

from ..errors import UserError

DEFAULT_OUT, DEFAULT_PLOT = "sweep.csv", "sweep.png"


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
        help="the master's algorithm (default gauss-seidel)",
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
    p.add_argument("--plot", metavar="sweep.png", help="tracking error and peak rotor speed against each varied value")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.set_defaults(run=run)


def integer(text, option, low):
    """``text`` as an int >= ``low``, or a UserError naming ``option``."""
    try:
        value = int(text)
    except (TypeError, ValueError):
        raise UserError(f"{option} {text!r}: not an integer") from None
    if value < low:
        raise UserError(f"{option} {value}: must be at least {low}")
    return value


def seconds(text, option):
    """``text`` as a finite positive number, or a UserError naming ``option``."""
    try:
        value = float(text)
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
    return workers, args.scheduler, seconds(args.timeout, "--timeout")


def interrupted(stop, out, what):
    """Write the finished rows of the stopped study ``stop``, say so in one line, exit 130 (SIGINT) or 143 (SIGTERM)."""
    from ..studies.output import write_csv

    table = stop.table
    if out and len(table):
        write_csv(table, out)
    kept = f"; the finished ones are in {out}" if out and len(table) else ""
    print(f"rotorfmu: interrupted after {len(table)} of {stop.total} {what}{kept}", file=sys.stderr)
    raise SystemExit(128 + stop.signum)


def run(args):
    """Check everything, run the sweep, write the CSV and the figure, print a summary."""
    from ..cli.simulate import parse_assignments
    from ..studies import StudyInterrupted, sweep
    from ..studies.design import parse_range
    from ..studies.output import check_outputs, write_csv
    from ..studies.plots import sweep_plot

    system = Path(args.system)
    if not system.is_file():
        raise UserError(f"{args.system}: no such system file")
    samples = integer(args.samples, "--samples", 1) if args.samples is not None else None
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
    check_outputs([(args.out, "--out"), (args.plot, "--plot")], inputs=[system])
    if args.plot and Path(args.plot).suffix.lower() not in (".png", ".pdf", ".svg", ".jpg", ".jpeg"):
        raise UserError(f"--plot {args.plot}: unknown figure format; use .png, .pdf, .svg or .jpg")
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
            progress=not args.no_progress,
            connect_timeout=timeout,
        )
    except StudyInterrupted as stop:
        interrupted(stop, args.out, "runs")
    elapsed = time.perf_counter() - start
    if args.out:
        write_csv(frame, args.out)
    if args.plot:
        sweep_plot(frame, list(vary), args.plot, title=f"{system.name}: {len(frame)} runs")
    ok = int((frame["status"] == "ok").sum())
    where = f"scheduler {scheduler}" if scheduler else f"{workers or os.cpu_count() or 1} local workers"
    outputs = " and ".join(p for p in (args.out, args.plot) if p)
    print(
        f"{system.name}: {len(frame)} runs ({ok} ok, {len(frame) - ok} failed); {elapsed:.1f} s on {where} -> {outputs}"
    )
