"""``python -m rotorfmu.systems``: regenerate the repository's ``ssp/`` files, or check them.

::

    python -m rotorfmu.systems            # rewrite the files that are stale, print their paths
    python -m rotorfmu.systems --check    # write nothing; name the stale files, exit 1 if any

The files are generated into a temporary folder and compared with the ones in ``ssp/``
by :func:`rotorfmu.cosim.compare.xml_difference`: the same structure, numbers equal to
1e-8 relative. The LQR gains of ``quadrotor_lqr.ssv`` come out of LAPACK and their
last digits follow the CPU's BLAS kernels, so a byte comparison would call the files
stale on another machine (and a rewrite would churn them); a file within the tolerance
is left as it is.
"""

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

from ..cosim.compare import RTOL, xml_difference


def stale_files(ssp_dir=None):
    """``{relative path: why}`` of the generated files that ``ssp_dir`` lacks or holds out of date.

    Parameters
    ----------
    ssp_dir : path-like, optional
        The folder to check, default the repository's ``ssp/``.

    Returns
    -------
    dict
        Empty when every file agrees with what :func:`~rotorfmu.systems.repository.write_repository_systems`
        writes now; a value is one line, e.g. ``"missing"`` or the first difference.
    """
    stale, _ = _compare(ssp_dir)
    return stale


def _compare(ssp_dir, write=False):
    from . import repository

    ssp_dir = Path(repository.REPOSITORY_SSP if ssp_dir is None else ssp_dir)
    with tempfile.TemporaryDirectory(prefix="rotorfmu-ssp-") as scratch:
        stale = {}
        for path in repository.write_repository_systems(scratch):
            relative = path.relative_to(scratch)
            committed = ssp_dir / relative
            why = "missing" if not committed.is_file() else xml_difference(committed, path)
            if why:
                stale[relative.as_posix()] = why
                if write:
                    committed.parent.mkdir(parents=True, exist_ok=True)
                    shutil.copyfile(path, committed)
        return stale, ssp_dir


def _parser():
    parser = argparse.ArgumentParser(
        prog="python -m rotorfmu.systems",
        description=(
            "Regenerate the repository's SSP files (the .ssd systems, quadrotor_lqr.ssv and vehicles/*.ssv) "
            "from rotorfmu.systems. Files are compared as numbers (relative tolerance "
            f"{RTOL:g}): a file that agrees is not rewritten."
        ),
    )
    parser.add_argument("--check", action="store_true", help="write nothing; name the stale files and exit 1 if any")
    parser.add_argument("--dir", type=Path, default=None, help="the ssp folder (default: the repository's ssp/)")
    return parser


def main(argv=None):
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); return the exit code."""
    args = _parser().parse_args(argv)
    if args.dir is not None and not args.dir.is_dir():
        print(f"python -m rotorfmu.systems: error: --dir {args.dir}: no such folder", file=sys.stderr)
        return 2
    stale, ssp_dir = _compare(args.dir, write=not args.check)
    for relative, why in stale.items():
        if args.check:
            print(f"{ssp_dir / relative} is stale ({why}): run python -m rotorfmu.systems", file=sys.stderr)
        else:
            print(ssp_dir / relative)
    if args.check:
        return 1 if stale else 0
    if not stale:
        print(f"{ssp_dir}: up to date", file=sys.stderr)
    return 0
