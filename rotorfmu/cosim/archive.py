"""SSP archives (``.ssp``): a zip with ``SystemStructure.ssd`` at the root and the
FMUs and ``.ssv`` files it references under ``resources/``.
"""

import copy
import hashlib
import os
import re
import shutil
import stat
import tempfile
import zipfile
from collections import Counter
from pathlib import Path

from .. import paths
from ..errors import UserError
from . import ssv, start_values
from ._xml import write
from .files import same_file, write_aside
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


def pack(structure, out, fmus=None, source=None, option="--out", parameter_set=PARAMETER_SET, step_size=None):
    """Write ``structure`` and everything it references into the archive ``out``.

    The archive is written aside and renamed into place; ``out`` may not be one of the
    files packed, nor ``source`` (refused with a UserError naming ``option``).

    Parameters
    ----------
    structure : SystemStructure
        The system, with ``base_dir`` set so its relative sources resolve.
    out : path-like
        The ``.ssp`` file to write.
    fmus : dict, optional
        ``{component name: FMU path}`` overriding where a component's FMU is taken from.
    source : path-like, optional
        The system file ``structure`` was read from.
    option : str
        How the user named ``out`` (in messages).
    parameter_set : str
        The name of the parameter set every component's values go into.
    step_size : float, optional
        The communication step the archive declares (default: the system's), in the
        DefaultExperiment's OSP annotation (libcosim, Ecos) and in OMSimulator's system
        annotation, which the archive always carries.

    Returns
    -------
    pathlib.Path
        ``out``. Component sources become ``resources/<file>.fmu``; different files with
        one name get numbered. Each component's bindings (``.ssv`` files and inline
        values) become one file ``resources/parameters/<component>.ssv`` holding one
        parameter set named ``parameter_set``, bound once: a layout that libcosim
        applies as it is and Ecos applies when told the set's name (it keeps one set
        per name and component, so values spread over several sets would be lost).
        A component's rotorfmu FMU (pythonfmu, native FMI 2.0) is packed as a copy that starts from those
        values (:mod:`.start_values`), so Ecos without ``--parameterSet`` and container
        tools that apply no parameter set run the same system.
    """
    fmus = fmus or {}
    packed = copy.deepcopy(structure)
    if step_size is not None:
        packed.default_experiment.step_size = float(step_size)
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
    values = {original.name: merged_parameters(structure, original, parameter_set) for original in structure.components}
    out = Path(out)
    inputs = [("the system file", source)] if source is not None else []
    inputs += [(f"the packed file {name}", local) for name, local in files.items()]
    inputs += [
        (f"the parameter file {b.source}", structure.resolve(b.source))
        for c in structure.components
        for b in c.bindings
        if b.source is not None
    ]
    for what, path in inputs:
        if same_file(out, path):
            raise UserError(f"{option} {out}: is {what}; writing there would destroy it, choose another name")
    handle, partial, target = write_aside(out, option)
    handle.close()
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for component in packed.components:
                component.bindings = []
                if values[component.name] is not None:
                    local = Path(tmp) / "parameters" / f"{component.name}.ssv"
                    local.parent.mkdir(exist_ok=True)
                    ssv.write_ssv(values[component.name], local)
                    component.bindings = [ParameterBinding(source=place(local, "resources/parameters"))]
            _start_from_parameters(packed, values, files, place, Path(tmp))
            ssd_file = Path(tmp) / SSD_NAME
            write(to_element(packed, openmodelica=True), ssd_file)
            with zipfile.ZipFile(partial or target, "w", zipfile.ZIP_DEFLATED) as z:
                z.write(ssd_file, SSD_NAME)
                for name, local in sorted(files.items()):
                    z.write(
                        local,
                        name,
                        compress_type=zipfile.ZIP_STORED if local.suffix == ".fmu" else zipfile.ZIP_DEFLATED,
                    )
        if partial is not None:
            os.replace(partial, target)
    except OSError as error:
        raise UserError(f"{option} {out}: cannot write: {error.strerror or error}") from None
    finally:
        if partial is not None and partial.exists():
            partial.unlink()
    return out


def _start_from_parameters(packed, values, files, place, tmp):
    """Give each component whose FMU can carry them (:mod:`.start_values`) its parameter values as the
    FMU's own start values: hosts that apply no parameter set (Ecos unless told, container tools) run
    the system too. A component sharing its FMU with another gets a copy of its own."""
    shared = Counter(c.source for c in packed.components)
    for component in packed.components:
        parameters = values[component.name]
        local = files[component.source]
        if parameters is None or not start_values.carries_start_values(local):
            continue
        special = tmp / "fmus" / component.name / local.name
        special.parent.mkdir(parents=True)
        start_values.with_start_values(local, parameters.parameters, special)
        if shared[component.source] == 1:
            files[component.source] = special
        else:
            component.source = place(special)
    used = {c.source for c in packed.components}
    for name in [n for n, local in files.items() if local.suffix == ".fmu" and n not in used]:
        del files[name]  # every component got a copy of its own


def file_digest(path, chunk=1 << 20):
    """SHA-256 hex digest of a file's content."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(chunk):
            h.update(block)
    return h.hexdigest()


def cache_root():
    """Where archives and FMUs are extracted (``fmu/``, ``ssp/`` under it): :func:`rotorfmu.paths.cache_root`."""
    return paths.cache_root()


# Extraction limits: an archive that would exceed them is refused before anything is written.
MAX_BYTES = 1 << 30  # total extracted size (override: $ROTORFMU_MAX_EXTRACT_BYTES)
MAX_RATIO = 100  # extracted size / archive size, for the archive and for any member over 1 MB
MAX_MEMBERS = 10000
KINDS = ("fmu", "ssp")
_ENTRY = re.compile(r"[0-9a-f]{64}|[0-9a-f]{12}\..+")  # an extraction, finished or staging
COMPLETE = ".complete"  # marks a finished extraction; its mtime is the entry's last use


def _limits():
    try:
        return int(os.environ.get("ROTORFMU_MAX_EXTRACT_BYTES", "").strip() or MAX_BYTES)  # empty is unset
    except ValueError:
        raise UserError(
            f"ROTORFMU_MAX_EXTRACT_BYTES={os.environ['ROTORFMU_MAX_EXTRACT_BYTES']!r}: not a number of bytes"
        ) from None


def _check_members(path, z):
    """Refuse members that leave the archive, links, and sizes or ratios over the limits; return the files."""
    members = z.infolist()
    if len(members) > MAX_MEMBERS:
        raise UserError(f"{path}: {len(members)} archive entries, more than the limit of {MAX_MEMBERS}")
    total = 0
    for m in members:
        name = m.filename
        parts = Path(name.replace("\\", "/")).parts
        if name.startswith(("/", "\\")) or ".." in parts or (parts and ":" in parts[0]):
            raise UserError(f"{path}: archive entry {name!r} points outside the archive")
        if stat.S_ISLNK(m.external_attr >> 16):
            raise UserError(f"{path}: archive entry {name!r} is a symbolic link; links are not extracted")
        total += m.file_size
        if m.file_size > (1 << 20) and m.file_size > MAX_RATIO * max(m.compress_size, 1):
            raise UserError(
                f"{path}: archive entry {name!r} expands {m.file_size / max(m.compress_size, 1):.0f} "
                f"times (limit {MAX_RATIO}); refused as a likely zip bomb"
            )
    limit = _limits()
    if total > limit:
        raise UserError(
            f"{path}: extracting it would write {total} bytes, more than the limit of {limit} "
            "(ROTORFMU_MAX_EXTRACT_BYTES)"
        )
    size = max(path.stat().st_size, 1)
    if total > (1 << 20) and total > MAX_RATIO * size:
        raise UserError(
            f"{path}: it expands {total / size:.0f} times when extracted (limit {MAX_RATIO}); "
            "refused as a likely zip bomb"
        )
    return [m for m in members if not m.is_dir()]


def _extract(z, members, folder):
    """Write ``members`` under ``folder``, never more bytes than each one declares."""
    for m in members:
        target = folder / m.filename
        target.parent.mkdir(parents=True, exist_ok=True)
        left = m.file_size
        with z.open(m) as src, open(target, "wb") as dst:
            while block := src.read(min(1 << 20, left + 1) if left >= 0 else 0):
                left -= len(block)
                if left < 0:
                    raise UserError(f"archive entry {m.filename!r} holds more than the {m.file_size} bytes it declares")
                dst.write(block)


def _intact(folder, members):
    """Whether every file of the archive is in ``folder`` with its size (a truncated cache entry is not)."""
    try:
        return all((folder / m.filename).stat().st_size == m.file_size for m in members)
    except OSError:
        return False


def extract_cached(path, kind):
    """Extract the zip ``path`` once into a folder named after its content hash; return the folder.

    The archive is checked first (every entry inside it, no links, the size and ratio
    limits); a refused archive leaves nothing in the cache. A cached folder whose files
    do not have their sizes (damaged) is extracted again.
    """
    path = Path(path)
    try:
        digest = file_digest(path)
    except FileNotFoundError:
        raise UserError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise UserError(f"{path}: is a folder, not an archive") from None
    target = cache_root() / kind / digest
    try:
        with zipfile.ZipFile(path) as z:
            members = _check_members(path, z)
            if (target / COMPLETE).is_file():
                if _intact(target, members):
                    (target / COMPLETE).touch()
                    return target
                shutil.rmtree(target, ignore_errors=True)
            target.parent.mkdir(parents=True, exist_ok=True)
            staging = Path(tempfile.mkdtemp(prefix=digest[:12] + ".", suffix=".staging", dir=target.parent))
            try:
                _extract(z, members, staging)
            except BaseException:
                shutil.rmtree(staging, ignore_errors=True)
                raise
    except zipfile.BadZipFile:
        raise UserError(f"{path}: not a zip archive") from None
    except UserError as error:
        message = str(error)
        raise UserError(message if message.startswith(str(path)) else f"{path}: {message}") from None
    except (OSError, zipfile.LargeZipFile, NotImplementedError, EOFError) as error:
        raise UserError(f"{path}: cannot be extracted into {target.parent}: {error}") from None
    (staging / COMPLETE).touch()
    try:
        os.rename(staging, target)
    except OSError:  # another process got there first
        shutil.rmtree(staging, ignore_errors=True)
    return target


def check_inside(structure, folder, where):
    """Refuse a component source or parameter file of ``structure`` that resolves outside ``folder``."""
    root = Path(folder).resolve()
    for component in structure.components:
        uris = [("FMU", component.source)] + [
            ("parameter file", b.source) for b in component.bindings if b.source is not None
        ]
        for what, uri in uris:
            if uri is None:
                continue
            resolved = structure.resolve(uri).resolve()
            if not resolved.is_relative_to(root):
                raise UserError(f"{where}: component {component.name!r}: its {what} {uri!r} is outside the archive")


def cache_entries():
    """Every folder in the cache: ``(kind, folder, bytes, last use as a timestamp, complete)``."""
    root = cache_root()
    for kind in KINDS:
        folder = root / kind
        if not folder.is_dir():
            continue
        for entry in sorted(folder.iterdir()):
            if not entry.is_dir() or not _ENTRY.fullmatch(entry.name):  # only what extract_cached makes
                continue
            complete = (entry / COMPLETE).is_file()
            stamp = (entry / COMPLETE) if complete else entry
            try:
                used = stamp.stat().st_mtime
            except OSError:
                continue
            yield kind, entry, _tree_size(entry), used, complete


def _tree_size(folder):
    total = 0
    for dirpath, _, files in os.walk(folder):
        for name in files:
            try:
                total += os.lstat(os.path.join(dirpath, name)).st_size
            except OSError:
                pass
    return total


def prune(older_than=None, everything=False, now=None, stale_after=3600.0):
    """Remove cache folders; return ``[(folder, bytes)]`` removed.

    Parameters
    ----------
    older_than : float, optional
        Seconds: remove complete entries not used for that long.
    everything : bool
        Remove every entry.
    stale_after : float
        Unfinished extractions (left by a killed process) older than this are always removed.
    """
    import time

    now = time.time() if now is None else now
    removed = []
    for _, folder, size, used, complete in list(cache_entries()):
        if (
            everything
            or (not complete and now - used > stale_after)
            or (complete and older_than is not None and now - used > older_than)
        ):
            shutil.rmtree(folder, ignore_errors=True)
            removed.append((folder, size))
    return removed


def open_ssp(path, ssd_name=SSD_NAME):
    """Extract an ``.ssp`` (cached by content) and read its system structure.

    Every FMU and parameter file it names must be inside the archive; an archive
    refused for its content is removed from the cache again.
    """
    folder = extract_cached(path, "ssp")
    try:
        ssd_file = folder / ssd_name
        if not ssd_file.is_file():
            raise UserError(f"{path}: archive has no {ssd_name}")
        structure = read_ssd(ssd_file)
        check_inside(structure, folder, str(path))
    except UserError:
        shutil.rmtree(folder, ignore_errors=True)
        raise
    return structure
