"""``rotorfmu simulate``: run an SSP system with rotorfmu's master.

Everything is checked before the run: the system, the values, the output paths (an
output never replaces an input). Rows are streamed to the CSV as they are computed,
into a file written aside and renamed at the end; a run that stops early (a component
fails, an output is not finite, the disk fills up, SIGINT or SIGTERM) keeps every row
written, marks the file as partial (``NAME.partial`` beside it) and says so in one line.
"""

import math
import sys
from pathlib import Path

from .. import parsing
from ..errors import SimulationError, UserError
from ..paths import default_system

DEFAULT_SYSTEM = default_system()
DEFAULT_OUT, DEFAULT_PLOT = "results.csv", "results.png"
PLOT_POINTS = 5000  # rows kept in memory for the figure (evenly thinned)
PROGRESS_DELAY = 2.0  # s of wall time before the progress bar shows
PROGRESS_INTERVAL = 0.5  # s between its updates, at least
MAX_MEMORY = 2e9  # bytes of recorded points a run may keep in memory (ROTORFMU_MAX_MEMORY allows more)


def add_parser(subparsers):
    """Register the ``simulate`` sub-command."""
    p = subparsers.add_parser(
        "simulate",
        help="run an SSP system (.ssd or .ssp)",
        description="Run an SSP system with rotorfmu's fixed-step master. FMUs of rotorfmu that are missing "
        "or out of date are built first. A system with a 'vehicle' ends as RotorPy's flights do when it "
        "leaves the world (OVER_SPEED: |v_i| > 20 m/s, OVER_SPIN: |w_i| > 100 rad/s). --algorithm jacobi "
        "is refused at a step too coarse for the system's sampled loop (a fifth of its sample period; "
        "'rotorfmu pack' declares that step). "
        "Exit status: 0 done, 1 the run stopped early (a safety exit, a component failed or an output was "
        "not finite; the rows so far are kept, the file marked partial), 2 a mistake in the input "
        "(nothing was run), 130 / 143 interrupted by SIGINT / SIGTERM (the rows so far are kept).",
    )
    p.add_argument("system", nargs="?", metavar="SYSTEM", help=f"system file (default: {DEFAULT_SYSTEM})")
    p.add_argument("--stop-time", metavar="T", help="stop time in s (default: the system's DefaultExperiment)")
    p.add_argument("--step", metavar="H", help="base communication step in s (default: the system's)")
    p.add_argument(
        "--algorithm",
        default="gauss-seidel",
        metavar="{gauss-seidel,jacobi}",
        help="gauss-seidel (feedthrough resolved at each point, default) or jacobi (libcosim's)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="COMPONENT.VARIABLE=VALUE",
        help="set a parameter or an unconnected input's start value (repeatable)",
    )
    p.add_argument("--seed", metavar="N", help="set the Integer parameter 'seed' of every component that has one")
    p.add_argument(
        "--out",
        metavar="results.csv",
        help="write the results as CSV (header: time, component.variable); with neither --out nor "
        f"--plot, {DEFAULT_OUT} and {DEFAULT_PLOT} in the current folder",
    )
    p.add_argument(
        "--plot", metavar="results.png", help="save a figure of position (and desired), attitude, rotor speeds and wind"
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary line")
    p.add_argument(
        "--animate",
        metavar="FILE",
        help="save a 3-D animation of the vehicle's flight (.mp4 or .gif; needs vehicle.x and vehicle.q)",
    )
    p.set_defaults(run=run)


def _number(text, option, kind=float):
    if text is None:
        return None
    from .. import parsing

    try:
        value = (parsing.integer if kind is int else parsing.real)(text)
    except ValueError:
        raise UserError(f"{option} {text!r}: not {'an integer' if kind is int else 'a number'}") from None
    if kind is float and not math.isfinite(value):
        raise UserError(f"{option} {text!r}: not a finite number")
    return value


def parse_assignments(items):
    """``["a.b=1", ...]`` as ``{"a.b": "1"}``; a UserError for an item without ``=``."""
    result = {}
    for item in items:
        key, eq, value = item.partition("=")
        if not eq or not key.strip():
            raise UserError(f"--set {item!r}: expected COMPONENT.VARIABLE=VALUE")
        result[key.strip()] = value.strip()
    return result


def check_memory(points, columns, option, value):
    """Refuse a run that would keep ``points`` rows of ``columns`` in memory beyond the limit (UserError)."""
    import os

    from .outputs import _size

    text = os.environ.get("ROTORFMU_MAX_MEMORY", "").strip()
    try:
        limit = parsing.real(text) if text else MAX_MEMORY
    except ValueError:
        raise UserError(f"ROTORFMU_MAX_MEMORY={text!r}: not a number of bytes") from None
    need = points * (columns + 1) * 8.0
    if need > limit:
        raise UserError(
            f"{option} {value}: it keeps every point, {points} points of {columns} variables, about {_size(need)} "
            f"of memory, more than the limit of {_size(limit)}; shorten --stop-time, or set ROTORFMU_MAX_MEMORY "
            f"to at least {int(need)}"
        )


class _Progress:
    """A tqdm bar of simulated time on stderr, fed by the master's row chunks."""

    def __init__(self, start, stop, name):
        from tqdm import tqdm

        self.bar = tqdm(
            total=stop,
            initial=start,
            file=sys.stderr,
            delay=PROGRESS_DELAY,
            leave=False,
            desc=name,
            mininterval=PROGRESS_INTERVAL,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| t = {n:.6g} of {total:.6g} s [{elapsed}<{remaining}]",
        )

    def write(self, time, values):
        if len(time):
            self.bar.update(time[-1] - self.bar.n)

    def close(self):
        self.bar.close()


def run(args):
    """Check, run, stream the CSV, save the figure, print a one-line summary."""
    from ..cosim.interrupts import Interrupted, SignalGuard
    from ..cosim.master import Master
    from ..cosim.recording import recorded_outputs
    from ..cosim.results import CsvWriter
    from ..cosim.system import check_grid, load_system
    from ..frontend.exits import SafetyExit
    from ..provision import build_on_demand
    from .options import check_algorithm
    from .outputs import check_disk_space, check_plot_path, guard_outputs, system_inputs

    system_path = Path(args.system) if args.system else DEFAULT_SYSTEM
    stop_time = _number(args.stop_time, "--stop-time")
    step = _number(args.step, "--step")
    seed = _number(args.seed, "--seed", int)
    parameters = parse_assignments(args.set)
    animation = getattr(args, "animate", None)
    if animation and Path(animation).suffix.lower() not in (".mp4", ".gif"):
        raise UserError(f"--animate {animation}: an animation is saved as .mp4 or .gif")
    for option, value in (("--out", args.out), ("--plot", args.plot)):
        if value is not None and not value.strip():
            raise UserError(f"{option} {value!r}: not a file name")
    if not args.out and not args.plot:
        args.out, args.plot = DEFAULT_OUT, DEFAULT_PLOT
    outputs = {"--out": args.out or None, "--plot": args.plot or None, "--animate": animation or None}
    checked = guard_outputs(outputs, {"the system file": system_path})
    out, plot = checked["--out"], checked["--plot"]
    if plot:
        check_plot_path(plot)
    system = load_system(system_path, stop_time=stop_time, step_size=step, resolve_fmu=build_on_demand)
    check_algorithm(args.algorithm, system, parameters)
    guard_outputs(outputs, system_inputs(system))
    points = check_grid(system.start_time, system.stop_time, system.step_size, str(system_path)) + 1
    keep = PLOT_POINTS if plot else 2  # rows kept in memory: what the figure needs, else the last
    if animation:
        keep = None  # every point: the animation samples them at 30 frames per second
    record = recorded_outputs(system, parameters)  # a quadrotor's four rotors, not eight slots
    with Master(
        system, algorithm=args.algorithm, parameters=parameters, seed=seed, max_points=keep, record=record
    ) as master:
        if keep is None:
            check_memory(points, len(master.names), "--animate", animation)
        with SignalGuard() as guard:
            writer = CsvWriter(out, master.names, master.types, "--out") if out else None
            if writer and writer.aside is not None:  # a file (not a device or pipe)
                try:
                    check_disk_space(out, points, len(master.names))
                except UserError:
                    writer.discard()
                    raise
            progress = None
            if not args.quiet and sys.stderr.isatty():
                progress = _Progress(system.start_time, system.stop_time, system_path.name)
                master.add_writer(progress)
            if writer:
                master.add_writer(writer)
            stopped = None
            safety = SafetyExit.for_names(master.names)
            try:
                master.run(until=safety)
                if safety is not None and safety.status is not None:
                    stopped = SimulationError(safety.describe(master.time))
            except (SimulationError, Interrupted) as error:
                stopped = error
            except BaseException:
                if writer:
                    writer.discard()
                raise
            finally:
                if progress:
                    progress.close()
            if stopped is None and guard.received:  # a signal between the run and here
                stopped = Interrupted(guard.received, master.time)
            note = None if stopped is None else str(stopped)
            results = master.results(note)
            written = [str(writer.close(note))] if writer else []
            if plot and len(results):
                written.append(str(_save_plot(results, plot, system_path.name)))
            if animation and len(results):
                from ..utils.animate import animate_master_results

                written.append(animate_master_results(results, animation))
        if stopped is not None:
            rows = writer.rows if writer and writer.failure else master.rows  # a full disk: what it took
            kept = f"{rows} point{'s' if rows != 1 else ''} kept"
            detail = kept + (f" in {', '.join(written)}" if written else "") + (" (marked partial)" if writer else "")
            if isinstance(stopped, Interrupted):
                raise Interrupted(stopped.signum, stopped.time, results, detail) from None
            error = SimulationError(f"{stopped}; {detail}", results)
            error.exit_code = getattr(stopped, "exit_code", 1)
            raise error from None
    if not args.quiet:
        print(
            f"{system_path.name}: {master.rows} point{'s' if master.rows != 1 else ''}, "
            f"t = {system.start_time:g} .. {master.time:g} s, "
            f"{len(master.names)} variables, {args.algorithm}" + (f" -> {', '.join(written)}" if written else "")
        )


def _save_plot(results, path, title):
    """The figure, saved aside and renamed into place."""
    from ..systems.plots import plot_results
    from .outputs import save_figure

    return save_figure(lambda file: plot_results(results, file, title=title), path)
