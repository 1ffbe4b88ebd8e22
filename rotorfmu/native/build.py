"""Build native FMUs: C generated from :mod:`rotorfmu.models` by casadi over one shared C runtime.

For each FMU (see :data:`MODELS`) the builder

1. reads the twin's variable table from its pythonfmu script (:mod:`.twins`);
2. builds the casadi Functions of the model module (:mod:`.models`) and writes them as
   C (``<id>_equations.c``, casadi's code generator: no main, with header, double,
   int);
3. writes ``<id>_vars.h`` (:mod:`.cgen`) and copies the hand-written runtime
   (``c/rf_*.c``) and model file (``c/<model>_model.c``) beside it, into ``sources/``;
4. compiles them with ``cc`` into ``binaries/linux64/<id>.so`` (libc and libm only),
   writes ``modelDescription.xml`` (:mod:`.description`) listing the sources, zips,
   and validates with fmpy (zero problems or :class:`BuildError`).

The guid is a hash of everything the FMU is built from (the twin's script, the
equations, the runtime, this package, casadi's version); an FMU whose guid matches is
up to date and is not rebuilt. Native FMUs go to ``<out>/native/`` beside the pythonfmu
ones (``fmus/build/native/`` in a checkout).
"""

import hashlib
import importlib
import os
import shutil
import subprocess
import sys
import tempfile
import uuid
import zipfile
from pathlib import Path
from xml.etree import ElementTree

from .. import __version__
from .. import build as python_build
from ..build import BuildError
from ..errors import ToolchainError, UnknownNameError
from . import cgen, symbolic, twins
from .description import derivative_variables, event_variables, native_description
from .description3 import build_description, fmi3_description

PACKAGE = Path(__file__).resolve().parent
C_DIR = PACKAGE / "c"
RUNTIME_FILES = (
    "rf_model.h",
    "rf_core.h",
    "rf_core.c",
    "rf_runtime.c",
    "rf_vehicle.h",
    "rf_vehicle.c",
    "rf_sampling.h",
    "rf_ground.h",
    "rf_rigid.h",
    "rf_body.h",
    "rf_start.h",
    "rf_start.c",
    "rf_values.h",
)
RUNTIME_SOURCES = ("rf_core.c", "rf_runtime.c", "rf_vehicle.c", "rf_start.c")
INTERFACE = {2: "rf_fmi2.c", 3: "rf_fmi3.c"}
PLATFORM = {2: "linux64", 3: "x86_64-linux"}
FMI_VERSIONS = (2, 3)
# modules of this package that run systems on native FMUs rather than make them
NOT_BUILT_FROM = ("coverage.py", "systems.py", "plant_system.py")

# model identifier -> module of rotorfmu.native.models
MODELS = {
    "Multirotor": "multirotor",
    "Motors": "motors",
    "SE3Controller": "se3_controller",
    "Trajectory": "trajectory",
    "IMU": "imu",
    "Mocap": "mocap",
    "Wind": "wind",
    "ControlAbstraction": "control_abstraction",
    "LinearController": "linear_controller",
    "WindUKF": "wind_ukf",
    "Aerosonde": "aerosonde",
    "Autopilot": "autopilot",
    "PwmMotorMap": "pwm_motor_map",
}
# native FMUs with no single pythonfmu twin: model identifier -> module (its table is its module's ``twin()``)
COMBINED = {
    "MultirotorPlant": "multirotor_plant",
}


def model_module(identifier):
    """The module of :mod:`rotorfmu.native.models` that generates ``identifier``."""
    modules = {**MODELS, **COMBINED}
    if identifier not in modules:
        raise UnknownNameError(f"no native FMU {identifier!r}; native FMUs: {', '.join(modules)}")
    return importlib.import_module(f"{__package__}.models.{modules[identifier]}")


def twin_of(identifier):
    """The class whose table, description and experiment the native FMU has (the pythonfmu twin's, mostly)."""
    module = model_module(identifier)
    return module.twin() if hasattr(module, "twin") else twins.twin(identifier)


def twin_scripts(identifier):
    """The FMU scripts the native FMU's table comes from (its twin's, or those a combined FMU joins)."""
    module = model_module(identifier)
    return [twins.script_path(name) for name in getattr(module, "TWINS", (identifier,))]


def fmi_headers():
    """The folder of the FMI 2.0 / 3.0 C headers (fmpy ships the standard's)."""
    import fmpy

    folder = Path(fmpy.__file__).parent / "c-code"
    if not (folder / "fmi2Functions.h").is_file():
        raise BuildError(f"the FMI headers are missing from {folder} (fmpy's c-code)")
    return folder


def default_out_dir(fmi_version=2, arrays=False):
    """``native/`` under the pythonfmu FMUs' build folder (FMI 3.0 ``native/fmi3/``, arrays ``native/fmi3-arrays/``)."""
    folder = python_build.default_out_dir() / "native"
    return folder if fmi_version == 2 else folder / ("fmi3-arrays" if arrays else "fmi3")


def fmu_path(identifier, out_dir=None, fmi_version=2, arrays=False):
    """Where the native FMU ``identifier`` is (or will be) built."""
    model_module(identifier)
    _check_version(fmi_version, arrays)
    return Path(out_dir or default_out_dir(fmi_version, arrays)) / f"{identifier}.fmu"


def _check_version(fmi_version, arrays=False):
    if fmi_version not in FMI_VERSIONS:
        raise BuildError(f"fmi_version = {fmi_version!r} violates fmi_version in {FMI_VERSIONS}")
    if arrays and fmi_version != 3:
        raise BuildError(f"arrays = True violates fmi_version == 3 (FMI {fmi_version}.0 has no arrays)")


def content_hash(identifier, fmi_version=2, arrays=False):
    """Hash of every input of the native FMU (64 hex digits)."""
    import casadi

    digest = hashlib.sha256()

    def add(label, data):
        digest.update(label.encode() + b"\0" + len(data).to_bytes(8, "little") + data)

    for script in twin_scripts(identifier):
        add("script", script.read_bytes())
    for root, prefix in ((python_build.MODELS, "models"), (python_build.RUNTIME, "runtime"), (PACKAGE, "native")):
        for path in sorted(root.rglob("*")):
            if (
                path.suffix in (".py", ".c", ".h")
                and "__pycache__" not in path.parts
                and not (root == PACKAGE and path.name in NOT_BUILT_FROM)
            ):
                add(f"{prefix}/{path.relative_to(root).as_posix()}", path.read_bytes())
    add("versions", f"rotorfmu {__version__} casadi {casadi.__version__} FMI {fmi_version}".encode())
    if arrays:
        add("arrays", b"1")
    return digest.hexdigest()


def _guid(digest):
    return "{" + str(uuid.UUID(digest[:32])) + "}"


def _built_token(path):
    """The guid (FMI 2.0) or instantiation token (FMI 3.0) of a built FMU, or None."""
    import re

    try:
        with zipfile.ZipFile(path) as archive:
            head = archive.read("modelDescription.xml")[:4096]
    except (OSError, KeyError, zipfile.BadZipFile):
        return None
    match = re.search(rb'(?:guid|instantiationToken)="(\{[0-9a-fA-F-]{36}\})"', head)
    return match.group(1).decode().lower() if match else None


def is_up_to_date(identifier, out_dir=None, fmi_version=2, arrays=False):
    """True if the native FMU exists and was built from the current sources."""
    path = fmu_path(identifier, out_dir, fmi_version, arrays)
    return _built_token(path) == _guid(content_hash(identifier, fmi_version, arrays))


def _check_vehicle_block(table):
    """The C vehicle checks address the vehicle block by offsets from ``mass`` (rf_vehicle.h)."""
    if "mass" not in table.slots or "rotor_pos" not in table.slots:
        return  # no multirotor's vehicle block (the fixed wing has a mass but no rotors)
    order = (
        ["mass", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz", "num_rotors"]
        + table.names("rotor_pos")
        + table.names("rotor_directions")
        + ["k_eta", "k_m", "g"]
    )
    first = table.index["mass"]
    if [table.variables[first + k].name for k in range(len(order))] != order:
        raise BuildError("the vehicle parameters are not in the order rf_vehicle.h expects")
    if "c_Dx" in table.slots:
        drag = ["c_Dx", "c_Dy", "c_Dz", "k_d", "k_z", "k_h", "k_flap"]
        first = table.index["c_Dx"]
        if [table.variables[first + k].name for k in range(len(drag))] != drag:
            raise BuildError("the drag parameters are not in the order rf_vehicle.h expects")


def write_sources(identifier, folder, guid, fmi_version=2, arrays=False):
    """Generate and copy all C sources of ``identifier`` into ``folder``; return the files to compile."""
    module = model_module(identifier)
    twin = twin_of(identifier)
    table = twin.table()
    _check_vehicle_block(table)
    folder.mkdir(parents=True, exist_ok=True)
    values = symbolic.Values(table)
    work = symbolic.generate(module.functions(values), folder, f"{identifier}_equations")
    variables = list(table.variables)
    computed = set(table.feedthrough)
    states = tuple(getattr(module, "STATE_VARIABLES", ()))
    if states:
        derivatives = derivative_variables(table, states)
        computed.update(range(len(variables), len(variables) + len(derivatives)))
        variables += derivatives
        if getattr(module, "GROUND_EVENT", False):
            variables += event_variables()
            computed.add(len(variables) - 1)  # the indicator; landed is a discrete state
    constants = module.constants(values) if hasattr(module, "constants") else None
    (folder / f"{identifier}_vars.h").write_text(
        cgen.vars_header(identifier, guid, variables, computed, work, constants, arrays)
    )
    for name in RUNTIME_FILES + (INTERFACE[fmi_version], module.MODEL_FILE):
        shutil.copyfile(C_DIR / name, folder / name)
    return [INTERFACE[fmi_version], *RUNTIME_SOURCES, module.MODEL_FILE, f"{identifier}_equations.c"]


def compile_binary(sources_dir, files, output):
    """``cc`` the sources into a shared library exporting only the FMI functions."""
    from ..parsing import c_compiler

    compiler = c_compiler()
    if compiler is None:
        given = os.environ.get("CC", "").strip() or "cc"
        raise ToolchainError(f"no C compiler ({given}): native FMUs need one (set CC)")
    command = [
        *compiler,
        "-shared",
        "-fPIC",
        "-O2",
        "-fvisibility=hidden",
        "-std=c99",
        "-I",
        str(sources_dir),
        "-I",
        str(fmi_headers()),
        "-o",
        str(output),
        *(str(sources_dir / f) for f in files),
        "-lm",
    ]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise BuildError(f"cannot compile {output.name}:\n{result.stderr.strip()[-4000:]}")


def build_native_fmu(identifier, out_dir=None, force=False, fmi_version=2, arrays=False):
    """Build one native FMU if it is missing or out of date.

    Parameters
    ----------
    identifier : str
        Model identifier of the twin (``"Multirotor"``, ...).
    out_dir : path-like, optional
        Default :func:`default_out_dir`.
    force : bool
        Rebuild even if up to date.
    fmi_version : {2, 3}
        FMI 2.0 (``binaries/linux64``, default) or FMI 3.0 (``binaries/x86_64-linux``,
        ``sources/buildDescription.xml``); both Co-Simulation, and Model Exchange where
        the model has continuous states.
    arrays : bool
        FMI 3.0 only: vectors and matrices as arrays (one value reference each, with
        ``Dimension``s; default folder ``native/fmi3-arrays/``) rather than scalars.

    Returns
    -------
    pathlib.Path
        The FMU.

    Raises
    ------
    BuildError
        If generation or compilation fails, or the FMU fails fmpy's validation.
    """
    path = fmu_path(identifier, out_dir, fmi_version, arrays)
    digest = content_hash(identifier, fmi_version, arrays)
    guid = _guid(digest)
    if not force and _built_token(path) == guid:
        return path
    if not sys.platform.startswith("linux"):
        raise BuildError("native FMUs are built on Linux here; elsewhere compile the sources/ of a built one")
    path.parent.mkdir(parents=True, exist_ok=True)
    module = model_module(identifier)
    twin = twin_of(identifier)
    ground_event = getattr(module, "GROUND_EVENT", False)
    with tempfile.TemporaryDirectory(prefix=f"rotorfmu_native_{identifier}_") as temp:
        root = Path(temp) / "fmu"
        sources = root / "sources"
        files = write_sources(identifier, sources, guid, fmi_version, arrays)
        binary = root / "binaries" / PLATFORM[fmi_version] / f"{identifier}.so"
        binary.parent.mkdir(parents=True)
        compile_binary(sources, files, binary)
        description = native_description(
            twin,
            identifier,
            guid,
            files,
            getattr(module, "STATE_VARIABLES", ()),
            generation_tool=f"rotorfmu {__version__} (native, casadi)",
            ground_event=ground_event,
        )
        if fmi_version == 3:
            description = fmi3_description(description, ("ground_indicator",) if ground_event else (), arrays)
            build = build_description(identifier, files)
            ElementTree.indent(build)
            (sources / "buildDescription.xml").write_bytes(
                ElementTree.tostring(build, encoding="UTF-8", xml_declaration=True)
            )
        if fmi_version == 2:  # the runtime reads it (rf_start.h); `rotorfmu pack` writes copies with values
            (root / python_build.START_VALUES_ENTRY).parent.mkdir(parents=True, exist_ok=True)
            (root / python_build.START_VALUES_ENTRY).write_bytes(b"{}\n")
        ElementTree.indent(description)
        (root / "modelDescription.xml").write_bytes(
            ElementTree.tostring(description, encoding="UTF-8", xml_declaration=True)
        )
        archive = Path(temp) / f"{identifier}.fmu"
        with zipfile.ZipFile(archive, "w", zipfile.ZIP_DEFLATED) as z:
            for item in sorted(root.rglob("*")):
                if item.is_file():
                    z.write(item, item.relative_to(root).as_posix())
        python_build._validate(archive)
        partial = path.with_name(f".{path.name}.{os.getpid()}.partial")
        shutil.copyfile(archive, partial)
        os.replace(partial, path)
    return path


def build_all_native(out_dir=None, force=False, report=None, fmi_version=2, arrays=False):
    """Build every native FMU that is missing or out of date.

    Parameters
    ----------
    out_dir : path-like, optional
    force : bool
    report : callable, optional
        ``report(identifier, path, built)`` after each FMU.
    fmi_version : {2, 3}
    arrays : bool
        See :func:`build_native_fmu`.

    Returns
    -------
    dict
        Model identifier -> path.
    """
    paths = {}
    for identifier in (*MODELS, *COMBINED):
        built = force or not is_up_to_date(identifier, out_dir, fmi_version, arrays)
        paths[identifier] = build_native_fmu(identifier, out_dir, force=force, fmi_version=fmi_version, arrays=arrays)
        if report is not None:
            report(identifier, paths[identifier], built)
    return paths


def is_native_path(path):
    """True if ``path`` is where :mod:`rotorfmu.native.build` puts a native FMU of ours.

    That is :func:`fmu_path`, or ``native/`` of the folder the shipped systems name
    (:func:`rotorfmu.paths.shipped_fmu_dir`), which in an installed package stands for it
    (``ssp/quadrotor_native.ssd`` names ``../fmus/build/native/<id>.fmu``).
    """
    from ..paths import shipped_fmu_dir

    path = Path(path)
    if path.stem not in MODELS and path.stem not in COMBINED:
        return False
    try:
        return (
            fmu_path(path.stem).resolve() == path.resolve()
            or path.resolve().parent == (shipped_fmu_dir() / "native").resolve()
        )
    except Exception:
        return False
