"""The ``rotorfmu`` command line: a thin layer over the library.

Each sub-command lives in its own module of this package with two functions,
``add_parser(subparsers)`` and ``run(args)``. User mistakes raise
:class:`rotorfmu.errors.UserError`, which becomes one line on stderr and exit code 2.
"""

import argparse
import importlib
import sys

from .. import __version__
from ..errors import Error

SUBCOMMANDS = ("build", "simulate", "pack", "linearize", "montecarlo", "sweep")


def _make_parser():
    parser = argparse.ArgumentParser(
        prog="rotorfmu",
        description="Multirotor FMUs, SSP systems and their co-simulation.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in SUBCOMMANDS:
        module = importlib.import_module(f"{__name__}.{name}")
        module.add_parser(subparsers)
    return parser


def main(argv=None):
    """Run the command line with ``argv`` (default: ``sys.argv[1:]``); return the exit code."""
    parser = _make_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        args.run(args)
    except Error as error:  # UserError, SimulationError, BuildError, ...: each says its exit code and label
        print(f"rotorfmu: {error.label}: {error}", file=sys.stderr)
        return error.exit_code
    except KeyboardInterrupt:
        print("rotorfmu: interrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
