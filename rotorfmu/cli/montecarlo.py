"""``rotorfmu montecarlo wind-ukf``: the wind-UKF Monte Carlo study on the study engine (dask)."""

import os
import sys
import time

from ..errors import UserError

STUDIES = ("wind-ukf",)
DEFAULT_OUT, DEFAULT_PLOT = "montecarlo.csv", "montecarlo.png"
MAX_TRIALS = 100_000  # trials a study makes unless --max-trials allows more


def add_parser(subparsers):
    """Register the ``montecarlo`` sub-command."""
    p = subparsers.add_parser(
        "montecarlo",
        help="run a Monte Carlo study (wind-ukf) on dask",
        description="The paper's wind-estimation case study: per trial a randomised vehicle (mass x U(0.75, 1.25), "
        "c_D x U(0, 2), k_d and k_z x U(0, 10)), a calibration flight, then 10 s of hover in Dryden "
        "gusts with the wind UKF at 100 Hz; per-axis RMSE of the estimated wind (world frame). Trial i "
        "uses seed S + i, so results do not depend on the worker count. Runs on a dask LocalCluster "
        "(one worker process per core) or on an existing scheduler.",
    )
    p.add_argument("study", metavar="STUDY", help="the study: wind-ukf")
    p.add_argument("--trials", default="50", metavar="N", help="number of trials (default 50)")
    p.add_argument("--seed", default="0", metavar="S", help="seed of trial 0 (default 0)")
    p.add_argument("--workers", metavar="K", help="worker processes of the local cluster (default: one per core)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="address of an existing dask scheduler (tcp://host:port)")
    p.add_argument("--timeout", default="10", metavar="SECONDS", help="how long to wait for --scheduler (default 10 s)")
    p.add_argument(
        "--vehicle",
        default="hummingbird",
        metavar="NAME",
        help="vehicle parameter set (default hummingbird; crazyflie, ...)",
    )
    p.add_argument(
        "--gusts",
        default="mil-f-8785c",
        metavar="MODEL",
        help="gust model: mil-f-8785c (default; standard deviations U(0.6, 1.0) m/s) or rotorpy "
        "(RotorPy's Dryden discretisation with its sig U(30, 60), as its wind example)",
    )
    p.add_argument(
        "--filter",
        default="ours",
        metavar="WHICH",
        help="filter scored: ours (default), rotorpy (RotorPy 3.0.0's own WindUKF, needs filterpy) or "
        "both (both on the same flights, printed side by side)",
    )
    p.add_argument(
        "--mismatch",
        default="0",
        metavar="F",
        help="the filter's mass, inertia, k_eta, k_m off the truth by U(1-F, 1+F), and blade flapping, "
        "motor noise and IMU bias walk on in the truth (default 0: none)",
    )
    p.add_argument(
        "--given-thrust",
        action="store_true",
        help="our calibration takes k_eta as known instead of fitting it with the drag (the filter before "
        "the thrust fit; RotorPy's filter is not affected)",
    )
    p.add_argument(
        "--fmus",
        default="native",
        metavar="KIND",
        help="native (default: the C FMUs; each worker flies its share of trials as one fleet) or pythonfmu "
        "(their Python twins, one trial at a time: slower, other noise streams, the same statistics)",
    )
    p.add_argument(
        "--out",
        metavar="mc.csv",
        help="CSV, one row per trial (drawn parameters, rmse_x, rmse_y, "
        f"rmse_z, status, reason); with neither --out nor --plot, "
        f"{DEFAULT_OUT} and {DEFAULT_PLOT}",
    )
    p.add_argument(
        "--max-trials",
        metavar="N",
        help=f"refuse a study of more trials than N (default {MAX_TRIALS})",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="keep the trials already in --out (a study stopped by Ctrl-C, a full disk or lost workers, "
        "made with the same options) and run only the others",
    )
    p.add_argument("--plot", metavar="mc.png", help="box plot of the per-axis RMSEs with the 0.5 m/s line")
    p.add_argument(
        "--no-progress", action="store_true", help="no progress bar on stderr (there is none when it is no terminal)"
    )
    p.set_defaults(run=run)


def native_fmus(vehicle):
    """``{component: native FMU}`` of the study's hover system (the calibration's components are among
    them), built once here rather than in every worker at the same time."""
    from .. import parameters as vehicles
    from ..estimation.wind_study import hover_environment

    quad_params = vehicles.get(vehicle)
    env = hover_environment(quad_params, quad_params, [0.0, 0.0, 0.0], [0.8, 0.8, 0.8], 0, fmus="native")
    return env._native_fmus(env.layout(), env.parameter_values(0))


def resumed(path, seed, trials, settings):
    """``{i: row}`` of the finished trials in the table at ``path`` (none if there is no file yet).

    A trial whose worker died is not finished: it runs again.

    A UserError for a file that is no table of this study: unreadable, without ``seed`` and
    ``status``, a seed twice or outside ``seed .. seed + trials - 1``, or an ok row made with
    other ``settings`` (``{column: value}``).
    """
    import math
    from pathlib import Path

    import pandas as pd

    if not Path(path).is_file():
        return {}
    try:
        frame = pd.read_csv(path)
    except Exception as error:  # noqa: BLE001 - pandas' parser errors, an empty file, ...
        raise UserError(f"--resume: cannot read {path} as a table ({type(error).__name__}: {error})") from None
    missing = [c for c in ("seed", "status") if c not in frame]
    if missing:
        raise UserError(f"--resume: {path} is not a table of this study (no {missing[0]} column)")
    rows = {}
    for row in frame.to_dict("records"):
        s = row["seed"]
        if not (isinstance(s, (int, float)) and float(s).is_integer() and seed <= s < seed + trials):
            raise UserError(f"--resume: {path} holds seed {s}, outside --seed {seed} --trials {trials}")
        i = int(s) - seed
        if i in rows:
            raise UserError(f"--resume: {path} holds seed {int(s)} twice")
        row = {k: v for k, v in row.items() if not (isinstance(v, float) and math.isnan(v))}
        row.update(seed=int(s), reason=row.get("reason", ""))
        if str(row["reason"]).startswith("worker died"):  # not the trial's doing: it runs again
            continue
        if row["status"] == "ok":
            for column, value in settings.items():
                if column not in row:
                    raise UserError(f"--resume: {path} does not say its {column} (no {column} column)")
                same = math.isclose(row[column], value) if isinstance(value, float) else row[column] == value
                if not same:
                    raise UserError(
                        f"--resume: {path} was made with {column} {row[column]!r}, this study's is {value!r}"
                    )
        rows[i] = row
    return rows


def run(args):
    """Check the arguments, run the study, write the CSV and the figure, print a summary."""
    from .. import parameters as vehicles
    from ..environment import FMU_KINDS
    from ..estimation import WindUkfTrial, run_study
    from ..estimation.report import box_plot, by_filter, describe
    from ..estimation.wind_study import FILTERS, GUSTS
    from ..frontend.arguments import number
    from ..frontend.system import fmu_paths
    from ..studies import StudyFailed, StudyInterrupted
    from ..studies.output import RowWriter
    from .outputs import check_plot_path, guard_outputs, save_figure
    from .sweep import cluster_options, failed, integer, interrupted

    if args.study not in STUDIES:
        raise UserError(f"unknown study {args.study!r}; known studies: {', '.join(STUDIES)}")
    trials = integer(args.trials, "--trials", 1)
    max_trials = integer(args.max_trials, "--max-trials", 1) if args.max_trials is not None else MAX_TRIALS
    if trials > max_trials:
        raise UserError(
            f"--trials {trials}: more than the limit of {max_trials}; give --max-trials {trials} to allow them"
        )
    seed = integer(args.seed, "--seed", 0)
    workers, _, timeout = cluster_options(args)
    vehicles.get(args.vehicle)  # a UserError naming the known vehicles
    if args.gusts not in GUSTS:
        raise UserError(f"--gusts {args.gusts!r}: expected one of {', '.join(GUSTS)}")
    if args.filter not in FILTERS:
        raise UserError(f"--filter {args.filter!r}: expected one of {', '.join(FILTERS)}")
    if args.fmus not in FMU_KINDS:
        raise UserError(f"--fmus {args.fmus!r}: expected one of {', '.join(FMU_KINDS)}")
    mismatch = number(args.mismatch, "--mismatch", nonnegative=True)
    if mismatch >= 1:
        raise UserError(f"--mismatch {args.mismatch}: must be below 1 (a factor within 1 +- F must stay positive)")
    if args.filter != "ours":
        from ..estimation.wind_study import rotorpy_filter

        rotorpy_filter(vehicles.get(args.vehicle), [0, 0, 0])  # a UserError if RotorPy or filterpy is missing
    if args.resume and args.filter == "both":
        raise UserError("--resume: not with --filter both (its table has two rows per trial)")
    if not args.out and not args.plot:
        args.out, args.plot = DEFAULT_OUT, DEFAULT_PLOT
    if args.resume and not args.out:
        raise UserError("--resume needs --out, the table to resume")
    outputs = {"--out": args.out or None, "--plot": args.plot or None}
    guard_outputs(outputs, {})
    if args.plot:
        check_plot_path(args.plot)
    # build missing FMUs once here, not in every worker at the same time
    fmus = {f"the FMU of {name}": path for name, path in fmu_paths().items()}
    if args.fmus == "native":
        fmus.update({f"the native FMU of {name}": path for name, path in native_fmus(args.vehicle).items()})
    guard_outputs(outputs, fmus)
    settings = {"vehicle": args.vehicle, "gusts": args.gusts, "filter": args.filter, "mismatch": float(mismatch)}
    settings.update(fit_thrust=not args.given_thrust, fmus=args.fmus)
    finished = resumed(args.out, seed, trials, settings) if args.resume else None
    writer = RowWriter(args.out, "--out", transform=lambda rows: by_filter(rows, args.filter)) if args.out else None
    start = time.perf_counter()
    try:
        trial = WindUkfTrial(
            vehicle=args.vehicle,
            gusts=args.gusts,
            filter=args.filter,
            mismatch=mismatch,
            fit_thrust=not args.given_thrust,
            fmus=args.fmus,
        )
        frame = run_study(
            trial,
            trials,
            seed,
            workers=workers,
            scheduler=args.scheduler,
            progress=not args.no_progress and sys.stderr.isatty(),  # a bar in a log is noise
            connect_timeout=timeout,
            writer=writer,
            finished=finished,
        )
    except StudyInterrupted as stop:
        interrupted(stop, args.out, "trials")
    except StudyFailed as stop:
        raise failed(stop, args.out, writer) from None
    except BaseException:
        if writer is not None:
            writer.discard()
        raise
    elapsed = time.perf_counter() - start
    frame = by_filter(frame, args.filter)
    if args.plot:
        save_figure(lambda path: box_plot(frame, path), args.plot)
    where = f"scheduler {args.scheduler}" if args.scheduler else f"{workers or os.cpu_count() or 1} local workers"
    outputs = " and ".join(p for p in (args.out, args.plot) if p)
    setting = f"{args.gusts} gusts, mismatch {mismatch:g}" + (", k_eta given" if args.given_thrust else "")
    if "filter" in frame and frame["filter"].nunique() > 1:
        for name in sorted(frame["filter"].unique()):
            print(f"{args.vehicle} filter {name}: {describe(frame[frame['filter'] == name])}; {setting}")
        print(f"{elapsed:.1f} s on {where} -> {outputs}")
    else:
        print(
            f"{args.vehicle}: {describe(frame)}; filter {args.filter}, {setting}; {elapsed:.1f} s on {where} "
            f"-> {outputs}"
        )
