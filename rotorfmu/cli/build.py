"""``rotorfmu build [--native] [--out DIR] [--force]``: build the FMUs that are missing or out of date."""

from .. import build


def add_parser(subparsers):
    """Register the ``build`` sub-command."""
    parser = subparsers.add_parser(
        "build", help="build the FMUs from fmus/*_fmu.py",
        description="Build every FMU of fmus/*_fmu.py whose sources changed since its last build.")
    parser.add_argument("--out", metavar="DIR", default=None,
                        help="folder for the .fmu files (default: fmus/build, or $ROTORFMU_FMU_DIR)")
    parser.add_argument("--force", action="store_true", help="rebuild even the FMUs that are up to date")
    parser.add_argument("--native", action="store_true",
                        help="build the native C FMUs (rotorfmu.native; default folder fmus/build/native)")
    parser.add_argument("--fmi-version", type=int, choices=(2, 3), default=2,
                        help="with --native: FMI 2.0 (default) or 3.0 (default folder fmus/build/native/fmi3)")
    parser.set_defaults(run=run)
    return parser


def run(args):
    """Build, printing one line per FMU."""
    def report(name, path, built):
        print(f"{name:<12} {'built' if built else 'up to date':<10} {path}")

    if getattr(args, "native", False):
        from ..native.build import build_all_native

        build_all_native(out_dir=args.out, force=args.force, report=report, fmi_version=args.fmi_version)
        return
    build.build_all(out_dir=args.out, force=args.force, report=report)
