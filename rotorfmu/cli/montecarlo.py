"""``rotorfmu montecarlo wind-ukf``: the wind-UKF Monte Carlo study on dask."""

import functools
import os
import time

from ..errors import UserError

STUDIES = ("wind-ukf",)
DEFAULT_OUT, DEFAULT_PLOT = "montecarlo.csv", "montecarlo.png"


def add_parser(subparsers):
    """Register the ``montecarlo`` sub-command."""
    p = subparsers.add_parser(
        "montecarlo", help="run a Monte Carlo study (wind-ukf) on dask",
        description="The paper's wind-estimation case study: per trial a randomised vehicle (mass x U(0.75, 1.25), "
                    "c_D x U(0, 2), k_d and k_z x U(0, 10)), a calibration flight, then 10 s of hover in Dryden "
                    "gusts with the wind UKF at 100 Hz; per-axis RMSE of the estimated wind (world frame). Trial i "
                    "uses seed S + i, so results do not depend on the worker count. Runs on a dask LocalCluster "
                    "(one worker process per core) or on an existing scheduler.")
    p.add_argument("study", metavar="STUDY", help="the study: wind-ukf")
    p.add_argument("--trials", default="50", metavar="N", help="number of trials (default 50)")
    p.add_argument("--seed", default="0", metavar="S", help="seed of trial 0 (default 0)")
    p.add_argument("--workers", metavar="K", help="worker processes of the local cluster (default: one per core)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="address of an existing dask scheduler (tcp://host:port)")
    p.add_argument("--timeout", default="10", metavar="SECONDS",
                   help="how long to wait for --scheduler (default 10 s)")
    p.add_argument("--vehicle", default="hummingbird", metavar="NAME",
                   help="vehicle parameter set (default hummingbird; crazyflie, ...)")
    p.add_argument("--out", metavar="mc.csv", help="CSV, one row per trial (drawn parameters, rmse_x, rmse_y, "
                                                   f"rmse_z, status, reason); with neither --out nor --plot, "
                                                   f"{DEFAULT_OUT} and {DEFAULT_PLOT}")
    p.add_argument("--plot", metavar="mc.png", help="box plot of the per-axis RMSEs with the 0.5 m/s line")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.set_defaults(run=run)


def _integer(text, option, low):
    try:
        value = int(text)
    except (TypeError, ValueError):
        raise UserError(f"{option} {text!r}: not an integer") from None
    if value < low:
        raise UserError(f"{option} {value}: must be at least {low}")
    return value


def _seconds(text, option):
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise UserError(f"{option} {text!r}: not a number") from None
    if not value > 0 or value == float("inf"):
        raise UserError(f"{option} {text!r}: must be a positive number of seconds")
    return value


def _writable(path, option):
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UserError(f"{option} {path}: the folder {folder} does not exist")


def run(args):
    """Check the arguments, run the study, write the CSV and the figure, print a summary."""
    from .. import vehicles
    from ..estimation import run_study, wind_ukf_trial
    from ..estimation.report import box_plot, describe
    from ..frontend.system import fmu_paths

    if args.study not in STUDIES:
        raise UserError(f"unknown study {args.study!r}; known studies: {', '.join(STUDIES)}")
    trials = _integer(args.trials, "--trials", 1)
    seed = _integer(args.seed, "--seed", 0)
    if args.workers is not None and args.scheduler is not None:
        raise UserError("--workers and --scheduler exclude each other: the scheduler's cluster has its own workers")
    workers = _integer(args.workers, "--workers", 1) if args.workers is not None else None
    timeout = _seconds(args.timeout, "--timeout")
    vehicles.get(args.vehicle)  # a UserError naming the known vehicles
    if not args.out and not args.plot:
        args.out, args.plot = DEFAULT_OUT, DEFAULT_PLOT
    for path, option in ((args.out, "--out"), (args.plot, "--plot")):
        if path:
            _writable(path, option)
    if args.scheduler is None:
        fmu_paths()  # build missing FMUs once here, not in every worker at the same time
    start = time.perf_counter()
    frame = run_study(functools.partial(wind_ukf_trial, vehicle=args.vehicle), trials, seed, workers=workers,
                      scheduler=args.scheduler, progress=not args.no_progress, connect_timeout=timeout)
    elapsed = time.perf_counter() - start
    if args.out:
        frame.to_csv(args.out, index=False)
    if args.plot:
        box_plot(frame, args.plot)
    where = f"scheduler {args.scheduler}" if args.scheduler else f"{workers or os.cpu_count() or 1} local workers"
    outputs = " and ".join(p for p in (args.out, args.plot) if p)
    print(f"{args.vehicle}: {describe(frame)}; {elapsed:.1f} s on {where} -> {outputs}")
