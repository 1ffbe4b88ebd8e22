"""``rotorfmu pack``: write a self-contained ``.ssp`` archive of a system."""

from pathlib import Path

from ..errors import UserError

# rotorfmu.cosim.archive.PARAMETER_SET, restated so that the CLI starts without lxml (a test compares them)
PARAMETER_SET = "default"


def add_parser(subparsers):
    """Register the ``pack`` sub-command."""
    p = subparsers.add_parser(
        "pack",
        help="pack an .ssd with its FMUs and .ssv files into an .ssp",
        description="Write an SSP archive: SystemStructure.ssd with every FMU under resources/ and each "
        "component's parameter values as one parameter set, resources/parameters/<component>.ssv, "
        f"named '{PARAMETER_SET}' in every component (libcosim applies it as it is, Ecos when told: "
        f"--parameterSet {PARAMETER_SET}). rotorfmu's FMUs (pythonfmu and native C FMI 2.0) are packed "
        "as copies that start from their component's values, so hosts that apply no parameter set "
        "(ecos simulate --path FILE.ssp, container tools) run the same system; other FMUs cannot, and "
        "the command names them. The archive declares its communication step (OSP's DefaultExperiment "
        "annotation and OMSimulator's system annotation): by default the step at which fixed-step Jacobi "
        "hosts (libcosim, Ecos) fly the system, a fifth of the period of its fastest sampled component "
        "on a feedback loop and no more than the system's step; the sampled components keep their rates, "
        "so a Gauss-Seidel host flies the system's own flight at it. FMUs of rotorfmu that are missing or "
        "out of date are built first.",
    )
    p.add_argument("system", metavar="SYSTEM.ssd")
    p.add_argument("--out", metavar="FILE.ssp", help="archive to write (default: SYSTEM.ssp in the current folder)")
    p.add_argument(
        "--step", metavar="H", help="communication step the archive declares, s (default: the Jacobi hosts' step)"
    )
    p.set_defaults(run=run)


def run(args):
    """Pack the system and check the archived SSD against the SSP 1.0 schema."""
    import zipfile

    from lxml import etree

    from ..cosim import archive, schema
    from ..cosim.ssd import read_ssd
    from ..cosim.start_values import carries_start_values
    from ..provision import build_on_demand

    system = Path(args.system)
    if system.suffix.lower() != ".ssd":
        raise UserError(f"{system}: pack takes an .ssd file")
    structure = read_ssd(system)
    fmus = {c.name: build_on_demand(structure.resolve(c.source)) for c in structure.components}
    step = _step(args.step, system, fmus)
    out = Path(args.out) if args.out else Path(system.stem + ".ssp")
    from .outputs import guard_outputs

    sources = {"the system file": system}
    for c in structure.components:
        sources[f"the FMU of component {c.name!r}"] = fmus[c.name]
        for binding in c.bindings:
            if binding.source is not None:
                sources[f"a parameter file of component {c.name!r}"] = structure.resolve(binding.source)
    guard_outputs({"--out": out}, sources)
    archive.pack(structure, out, fmus, source=system, step_size=step)  # refuses an --out that is an input
    with zipfile.ZipFile(out) as z:
        errors = schema.validate_element(etree.fromstring(z.read(archive.SSD_NAME)), f"{out}:{archive.SSD_NAME}")
    if errors:
        raise UserError(errors[0])
    print(f"{out}: {len(structure.components)} components, parameter set '{PARAMETER_SET}', step {step:g} s")
    fixed = [c.name for c in structure.components if c.bindings and not carries_start_values(fmus[c.name])]
    if fixed:
        print(
            f"{out}: the FMUs of {', '.join(fixed)} cannot start from the system's values: hosts that apply "
            f"no parameter set run them with their own defaults (Ecos: --parameterSet {PARAMETER_SET})"
        )


def _step(text, system, fmus):
    """The step the archive declares: ``--step`` (checked against the system's grid) or the Jacobi hosts' step."""
    from ..cosim.system import check_grid, load_system
    from ..systems.hosts import jacobi_step
    from .simulate import _number

    loaded = load_system(system, fmus=fmus)
    step = _number(text, "--step")
    if step is None:
        return jacobi_step(loaded)
    if not step > 0:
        raise UserError(f"--step {text}: the step must be > 0")
    check_grid(loaded.start_time, loaded.stop_time, step, f"--step {text}")
    return step
