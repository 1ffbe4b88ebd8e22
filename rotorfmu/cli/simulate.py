"""``rotorfmu simulate``: run an SSP system with rotorfmu's master."""

from pathlib import Path

from ..errors import SimulationError, UserError
from ..paths import default_system

DEFAULT_SYSTEM = default_system()
DEFAULT_OUT, DEFAULT_PLOT = "results.csv", "results.png"


def add_parser(subparsers):
    """Register the ``simulate`` sub-command."""
    p = subparsers.add_parser(
        "simulate", help="run an SSP system (.ssd or .ssp)",
        description="Run an SSP system with rotorfmu's fixed-step master. FMUs of rotorfmu that are missing "
                    "or out of date are built first.")
    p.add_argument("system", nargs="?", metavar="SYSTEM", help=f"system file (default: {DEFAULT_SYSTEM})")
    p.add_argument("--stop-time", metavar="T", help="stop time in s (default: the system's DefaultExperiment)")
    p.add_argument("--step", metavar="H", help="base communication step in s (default: the system's)")
    p.add_argument("--algorithm", default="gauss-seidel", metavar="{gauss-seidel,jacobi}",
                   help="gauss-seidel (feedthrough resolved at each point, default) or jacobi (libcosim's)")
    p.add_argument("--set", action="append", default=[], metavar="COMPONENT.VARIABLE=VALUE",
                   help="set a parameter or input start value (repeatable)")
    p.add_argument("--seed", metavar="N", help="set the Integer parameter 'seed' of every component that has one")
    p.add_argument("--out", metavar="results.csv",
                   help="write the results as CSV (header: time, component.variable); with neither --out nor "
                        f"--plot, {DEFAULT_OUT} and {DEFAULT_PLOT} in the current folder")
    p.add_argument("--plot", metavar="results.png",
                   help="save a figure of position (and desired), attitude, rotor speeds and wind")
    p.set_defaults(run=run)


def _number(text, option, kind=float):
    if text is None:
        return None
    try:
        return kind(text)
    except ValueError:
        raise UserError(f"{option} {text!r}: not {'an integer' if kind is int else 'a number'}") from None


def parse_assignments(items):
    """``["a.b=1", ...]`` as ``{"a.b": "1"}``; a UserError for an item without ``=``."""
    result = {}
    for item in items:
        key, eq, value = item.partition("=")
        if not eq or not key.strip():
            raise UserError(f"--set {item!r}: expected COMPONENT.VARIABLE=VALUE")
        result[key.strip()] = value.strip()
    return result


def run(args):
    """Run the system, write the CSV and the figure, print a one-line summary."""
    from ..cosim.master import simulate
    from ..cosim.provision import build_on_demand

    system = Path(args.system) if args.system else DEFAULT_SYSTEM
    stop_time = _number(args.stop_time, "--stop-time")
    step = _number(args.step, "--step")
    seed = _number(args.seed, "--seed", int)
    parameters = parse_assignments(args.set)
    if not args.out and not args.plot:
        args.out, args.plot = DEFAULT_OUT, DEFAULT_PLOT
    try:
        results = simulate(system, stop_time=stop_time, step_size=step, algorithm=args.algorithm,
                           parameters=parameters, seed=seed, resolve_fmu=build_on_demand)
    except SimulationError as error:
        if error.results is not None:
            _write(error.results, args, system)
        raise
    _write(results, args, system)
    print(f"{system.name}: {len(results)} points, t = {results.time[0]:g} .. {results.time[-1]:g} s, "
          f"{len(results.names)} variables, {args.algorithm}"
          + (f" -> {', '.join(str(p) for p in (args.out, args.plot) if p)}" if args.out or args.plot else ""))


def _write(results, args, system):
    if args.out:
        results.to_csv(args.out)
    if args.plot and len(results):
        from ..systems.plots import plot_results

        plot_results(results, args.plot, title=system.name)
