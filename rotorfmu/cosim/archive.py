"""SSP archives (``.ssp``): a zip with ``SystemStructure.ssd`` at the root and the
FMUs and ``.ssv`` files it references under ``resources/``.
"""

import copy
import hashlib
import os
import shutil
import tempfile
import zipfile
from pathlib import Path

from ..errors import UserError
from . import ssv
from ._xml import write
from .ssd import ParameterBinding, read_ssd, to_element

SSD_NAME = "SystemStructure.ssd"
# The name of the one parameter set a packed archive holds (Ecos applies the set it is
# told to: ``ecos simulate system.ssp --parameterSet default``; libcosim applies all).
PARAMETER_SET = "default"


def merged_parameters(structure, component, name=PARAMETER_SET):
    """All values bound to ``component``, in binding order, as one parameter set.

    Bindings from ``.ssv`` files and inline values are read in the order the SSD lists
    them, their ``prefix`` applied; a name bound twice keeps its place and takes the
    last value (what every SSP engine does when it applies the bindings in order).

    Returns
    -------
    ssv.ParameterSet or None
        None if nothing is bound.
    """
    merged = {}
    for binding in component.bindings:
        if binding.source is not None:
            path = structure.resolve(binding.source)
            if not path.is_file():
                raise UserError(f"component {component.name!r}: parameter file {path} not found")
            values = ssv.read_ssv(path)
        else:
            values = binding.values
        for p in values.parameters:
            merged[binding.prefix + p.name] = ssv.Parameter(binding.prefix + p.name, p.type, p.value, p.unit)
    if not merged:
        return None
    result = ssv.ParameterSet(name)
    result.parameters.extend(merged.values())
    return result


def pack(structure, out, fmus=None, parameter_set=PARAMETER_SET):
    """Write ``structure`` and everything it references into the archive ``out``.

    Parameters
    ----------
    structure : SystemStructure
        The system, with ``base_dir`` set so its relative sources resolve.
    out : path-like
        The ``.ssp`` file to write.
    fmus : dict, optional
        ``{component name: FMU path}`` overriding where a component's FMU is taken from.
    parameter_set : str
        The name of the parameter set every component's values go into.

    Returns
    -------
    pathlib.Path
        ``out``. Component sources become ``resources/<file>.fmu``; different files with
        one name get numbered. Each component's bindings (``.ssv`` files and inline
        values) become one file ``resources/parameters/<component>.ssv`` holding one
        parameter set named ``parameter_set``, bound once: a layout that libcosim
        applies as it is and Ecos applies when told the set's name (it keeps one set
        per name and component, so values spread over several sets would be lost).
    """
    fmus = fmus or {}
    packed = copy.deepcopy(structure)
    files = {}  # archive name -> local path

    def place(local, folder="resources"):
        local = Path(local).resolve()
        for name, existing in files.items():
            if existing == local:
                return name
        stem, suffix, n = local.stem, local.suffix, 1
        name = f"{folder}/{local.name}"
        while name in files:
            n += 1
            name = f"{folder}/{stem}_{n}{suffix}"
        files[name] = local
        return name

    for component, original in zip(packed.components, structure.components):
        fmu = Path(fmus.get(component.name) or structure.resolve(original.source))
        if not fmu.is_file():
            raise UserError(f"component {component.name!r}: FMU {fmu} not found")
        component.source = place(fmu)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for component, original in zip(packed.components, structure.components):
            values = merged_parameters(structure, original, parameter_set)
            component.bindings = []
            if values is not None:
                local = Path(tmp) / "parameters" / f"{component.name}.ssv"
                local.parent.mkdir(exist_ok=True)
                ssv.write_ssv(values, local)
                component.bindings = [ParameterBinding(source=place(local, "resources/parameters"))]
        ssd_file = Path(tmp) / SSD_NAME
        write(to_element(packed), ssd_file)
        partial = out.with_name(out.name + ".part")
        with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as z:
            z.write(ssd_file, SSD_NAME)
            for name, local in sorted(files.items()):
                z.write(local, name, compress_type=zipfile.ZIP_STORED if local.suffix == ".fmu" else zipfile.ZIP_DEFLATED)
        os.replace(partial, out)
    return out


def file_digest(path, chunk=1 << 20):
    """SHA-256 hex digest of a file's content."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(chunk):
            h.update(block)
    return h.hexdigest()


def cache_root():
    """Where archives and FMUs are extracted (``$ROTORFMU_CACHE`` or ``~/.cache/rotorfmu``)."""
    return Path(os.environ.get("ROTORFMU_CACHE", Path.home() / ".cache" / "rotorfmu"))


def extract_cached(path, kind):
    """Extract the zip ``path`` once into a folder named after its content hash; return the folder."""
    path = Path(path)
    try:
        digest = file_digest(path)
    except FileNotFoundError:
        raise UserError(f"{path}: no such file") from None
    target = cache_root() / kind / digest
    if (target / ".complete").is_file():
        return target
    target.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=digest[:12] + ".", dir=target.parent))
    try:
        with zipfile.ZipFile(path) as z:
            for member in z.namelist():
                resolved = (staging / member).resolve()
                if not str(resolved).startswith(str(staging.resolve())):
                    raise UserError(f"{path}: archive entry {member!r} points outside the archive")
            z.extractall(staging)
    except zipfile.BadZipFile:
        shutil.rmtree(staging, ignore_errors=True)
        raise UserError(f"{path}: not a zip archive") from None
    (staging / ".complete").touch()
    try:
        os.rename(staging, target)
    except OSError:  # another process got there first
        shutil.rmtree(staging, ignore_errors=True)
    return target


def open_ssp(path, ssd_name=SSD_NAME):
    """Extract an ``.ssp`` (cached by content) and read its system structure."""
    folder = extract_cached(path, "ssp")
    ssd_file = folder / ssd_name
    if not ssd_file.is_file():
        raise UserError(f"{path}: archive has no {ssd_name}")
    return read_ssd(ssd_file)
