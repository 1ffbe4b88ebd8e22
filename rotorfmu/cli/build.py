"""``rotorfmu build [--native] [--out DIR] [--force]``: build the FMUs that are missing or out of date."""

from .. import build


def add_parser(subparsers):
    """Register the ``build`` sub-command."""
    parser = subparsers.add_parser(
        "build",
        help="build the FMUs from fmus/*_fmu.py",
        description="Build every FMU of fmus/*_fmu.py whose sources changed since its last build.",
    )
    parser.add_argument(
        "--out",
        metavar="DIR",
        default=None,
        help="folder for the .fmu files (default: fmus/build, or $ROTORFMU_FMU_DIR)",
    )
    parser.add_argument("--force", action="store_true", help="rebuild even the FMUs that are up to date")
    parser.add_argument(
        "--native",
        action="store_true",
        help="build the native C FMUs (rotorfmu.native; default folder fmus/build/native)",
    )
    parser.add_argument(
        "--fmi-version",
        type=int,
        choices=(2, 3),
        default=2,
        help="with --native: FMI 2.0 (default) or 3.0 (default folder fmus/build/native/fmi3)",
    )
    parser.add_argument(
        "--arrays",
        action="store_true",
        help="with --native --fmi-version 3: vectors and matrices as FMI 3.0 arrays "
        "(default folder fmus/build/native/fmi3-arrays)",
    )
    parser.set_defaults(run=run)
    return parser


def check_out_dir(out):
    """Refuse, before building, a ``--out`` that is a file, has no parent folder or cannot be written."""
    import tempfile
    from pathlib import Path

    from ..errors import UserError

    out = Path(out)
    if out.exists() and not out.is_dir():
        raise UserError(f"--out {out}: is a file, not a folder")
    if not out.exists():
        if not out.parent.is_dir():
            raise UserError(f"--out {out}: folder {out.parent} does not exist")
        try:
            out.mkdir()
        except OSError as error:
            raise UserError(f"--out {out}: cannot create the folder: {error.strerror or error}") from None
    try:
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as error:
        raise UserError(f"--out {out}: cannot write in it: {error.strerror or error}") from None
    return out


def run(args):
    """Build, printing one line per FMU."""

    def report(name, path, built):
        print(f"{name:<12} {'built' if built else 'up to date':<10} {path}")

    from ..errors import UserError

    native = getattr(args, "native", False)
    if getattr(args, "arrays", False) and not (native and args.fmi_version == 3):
        raise UserError("--arrays: FMI 3.0 arrays need --native --fmi-version 3 (FMI 2.0 has no arrays)")
    if args.fmi_version != 2 and not native:
        raise UserError(f"--fmi-version {args.fmi_version}: only the native FMUs (--native) are built for FMI 3.0")
    if args.out is not None:
        check_out_dir(args.out)
    if native:
        from ..native.build import build_all_native

        build_all_native(
            out_dir=args.out,
            force=args.force,
            report=report,
            fmi_version=args.fmi_version,
            arrays=getattr(args, "arrays", False),
        )
        return
    build.build_all(out_dir=args.out, force=args.force, report=report)
