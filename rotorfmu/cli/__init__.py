"""The ``rotorfmu`` command line: a thin layer over the library.

Each sub-command lives in its own module of this package with two functions,
``add_parser(subparsers)`` and ``run(args)``. Whatever ends a command becomes one
line on stderr and the exit code the exception carries (its ``exit_code``): a user
mistake (:class:`rotorfmu.errors.UserError`) 2, a run that stopped early
(:class:`rotorfmu.errors.SimulationError`) 1, SIGINT 130 and SIGTERM 143
(:class:`rotorfmu.cosim.interrupts.Interrupted`); a closed stdout (``| head``) ends
quietly.
"""

import argparse
import importlib
import sys

from .. import __version__
from ..errors import Error

SUBCOMMANDS = ("build", "simulate", "pack", "linearize", "montecarlo", "sweep", "calibrate", "replay", "cache")


class _Parser(argparse.ArgumentParser):
    """argparse's parser whose mistakes are one line on stderr (exit 2), not the usage block."""

    def error(self, message):
        self.exit(2, f"rotorfmu: error: {self.prog}: {' '.join(message.split())} (see {self.prog} --help)\n")


def _make_parser():
    parser = _Parser(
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
    from ..cosim.interrupts import Interrupted

    try:
        args.run(args)
        sys.stdout.flush()
    except Error as error:  # UserError, SimulationError, BuildError, ...: each says its exit code and label
        print(f"rotorfmu: {error.label}: {_one_line(error)}", file=sys.stderr)
        return error.exit_code
    except Interrupted as error:
        print(f"rotorfmu: {_one_line(error)}", file=sys.stderr)
        return error.exit_code
    except KeyboardInterrupt:
        print("rotorfmu: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (| head): stop quietly, no traceback at exit either
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    return 0


def _one_line(error):
    return " ".join(str(error).split())


if __name__ == "__main__":
    sys.exit(main())
