"""Build rotorfmu's FMUs from ``fmus/*_fmu.py``, once per change of their sources.

For each FMU script the builder

1. stages copies of :mod:`rotorfmu.models` as ``rotorfmu_models_<tag>/`` and
   :mod:`rotorfmu.fmu_runtime` as ``rotorfmu_fmu_runtime_<tag>/`` (project files), and
   the script as ``<name>_fmu_<tag>.py``, its imports renamed to match; ``<tag>`` comes
   from the content hash, so every build carries its own equations under its own names
   and FMUs of different builds run side by side in one process;
2. runs pythonfmu 0.7.0's ``FmuBuilder.build_FMU`` in a child process (it imports the
   script and edits ``sys.path``; the caller's interpreter stays clean) with
   ``needsExecutionTool=false``, ``canGetAndSetFMUstate`` and ``canSerializeFMUstate``;
   the runtime writes the model description (units, output dependencies,
   InitialUnknowns, DefaultExperiment);
3. post-processes the zip: a guid derived from the content hash, the generation tool,
   and on Linux the status gate (``fmu_runtime/native/status_gate.c``, compiled with
   ``cc``) as ``binaries/linux64/<id>.so`` in front of pythonfmu's wrapper, so that a
   parameter error is reported as fmi2Error; the gate's source goes to
   ``documentation/status_gate.c``, and pythonfmu's wrappers for other platforms than
   the building one are dropped (on Linux the FMUs claim linux64 only, no c-code);
4. validates the result with ``fmpy.validation.validate_fmu`` (zero problems or a
   :class:`BuildError`) and moves it into place.

A content hash of the script, the equations, the runtime, the gate and this module
decides whether an FMU is up to date; it is stored as the FMU's guid.

Where things are
----------------
FMU scripts, first found of: ``$ROTORFMU_FMU_SOURCES``; the ``fmus/`` folder of the
source checkout this package was imported from (the repository, editable installs);
``rotorfmu/fmu_scripts/``, which in the repository is a symbolic link to ``../fmus``
and in a wheel (non-editable install) a copy of the scripts shipped as package data.

Built FMUs: ``out_dir`` if given, else ``$ROTORFMU_FMU_DIR``, else ``fmus/build/`` in a
source checkout (or next to ``$ROTORFMU_FMU_SOURCES``), else ``build/`` under the cache
root (:func:`rotorfmu.paths.cache_root`: ``$ROTORFMU_CACHE``, else
``$XDG_CACHE_HOME/rotorfmu``, else ``~/.cache/rotorfmu``) for an installed package. An
empty variable counts as unset.
"""

import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import uuid
import warnings
import zipfile
from pathlib import Path
from xml.etree import ElementTree

from . import __version__, errors
from .parsing import c_compiler
from .paths import cache_root, environment_path

PACKAGE = Path(__file__).resolve().parent
MODELS = PACKAGE / "models"
RUNTIME = PACKAGE / "fmu_runtime"
GATE_SOURCE = RUNTIME / "native" / "status_gate.c"
INNER_LIBRARY = "pythonfmu-export.so"
PYTHON_RECORD = "resources/rotorfmu_python.txt"
# The gate's source travels in documentation/, not sources/: a tool reads sources/*.c as
# "builds from C on any platform" (fmpy's supported_platforms says c-code), and the gate
# alone is no FMU: it needs pythonfmu's prebuilt wrapper next to it.
GATE_ENTRY = "documentation/status_gate.c"
# An FMU carries the binaries of the platform that builds it (where it is tested:
# linux64 here), not pythonfmu's other wrappers, which would run without the gate.
PLATFORM = {"win32": "win64", "darwin": "darwin64"}.get(sys.platform, "linux64")
# The FMU's own start values (rotorfmu.fmu_runtime.slave.START_VALUES): none at build time,
# a component's parameter values in an FMU that rotorfmu pack specialised
START_VALUES_ENTRY = "resources/rotorfmu_start_values.json"
# Every archive entry gets this time stamp, so that the same sources give the same bytes.
ZIP_TIME = (1980, 1, 1, 0, 0, 0)
SCRIPT_SUFFIX = "_fmu.py"
_CLASS = re.compile(r"^class\s+([A-Za-z_][A-Za-z0-9_]*)\s*\(\s*TableSlave\s*\)", re.MULTILINE)
_GUID = re.compile(rb'guid="\{?([0-9a-fA-F-]{36})\}?"')


BuildError = errors.BuildError  # an FMU that could not be built, or that failed validation (rotorfmu.errors)


# --- locating sources and outputs ------------------------------------------------------


def _source_candidates():
    candidates = []
    if environment_path("ROTORFMU_FMU_SOURCES") is not None:
        candidates.append((environment_path("ROTORFMU_FMU_SOURCES"), True))
    candidates.append((PACKAGE.parent / "fmus", True))
    candidates.append((PACKAGE / "fmu_scripts", False))
    return candidates


def _find_sources():
    candidates = _source_candidates()
    for folder, checkout in candidates:
        if folder.is_dir() and any(folder.glob(f"*{SCRIPT_SUFFIX}")):
            return folder.resolve(), checkout
    raise BuildError(
        "cannot find the FMU scripts (*_fmu.py); looked in "
        + ", ".join(str(folder) for folder, _ in candidates)
        + ". Set ROTORFMU_FMU_SOURCES to the fmus/ folder of a rotorfmu checkout."
    )


def sources_dir():
    """The folder holding the FMU scripts ``*_fmu.py``.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    BuildError
        If no such folder can be found (see the module docstring for the search order).
    """
    return _find_sources()[0]


def default_out_dir():
    """Where built FMUs go by default (see the module docstring).

    Returns
    -------
    pathlib.Path
    """
    chosen = environment_path("ROTORFMU_FMU_DIR")
    if chosen is not None:
        return chosen
    folder, checkout = _find_sources()
    if checkout:
        return folder / "build"
    return cache_root() / "build"


def fmu_scripts():
    """The FMU scripts by model identifier.

    Returns
    -------
    dict
        Model identifier (e.g. ``"Multirotor"``) -> path of its ``*_fmu.py`` script, sorted.
    """
    scripts = {}
    for script in sorted(sources_dir().glob(f"*{SCRIPT_SUFFIX}")):
        classes = _CLASS.findall(script.read_text(encoding="utf-8"))
        if len(classes) != 1:
            raise BuildError(f"{script}: expected one class deriving from TableSlave, found {len(classes)}")
        scripts[classes[0]] = script
    return scripts


# A sized FMU: "range_sensor[MAX_RAYS=361]" is fmus/range_sensor_fmu.py built with the
# module-level capacity MAX_RAYS = 361 in place of its own (see sized_name).
_SIZED = re.compile(r"^(?P<name>[^\[\]]+)\[(?P<sizes>[A-Z][A-Z0-9_]*=\d+(?:,[A-Z][A-Z0-9_]*=\d+)*)\]$")


def sized_name(name, **sizes):
    """The name of FMU ``name`` built with other capacities, for :func:`build_fmu` and :func:`fmu_path`.

    An FMU script declares the sizes of its vector variables as module-level constants
    (``MAX_RAYS = 121`` in ``range_sensor_fmu.py``). A sized build stages the script with
    those lines set to the given values, so the FMU's variables have the capacity a user's
    object asks for; it is cached beside the others under ``sized/``.

    Parameters
    ----------
    name : str
        Model identifier or script name (``"range_sensor"``).
    **sizes : int
        Constant name -> value, each >= 1 (``MAX_RAYS=361``). None given: ``name`` itself.

    Returns
    -------
    str
        ``"range_sensor[MAX_RAYS=361]"`` (sizes sorted by name).
    """
    for key, value in sizes.items():
        if not re.fullmatch(r"[A-Z][A-Z0-9_]*", key) or not isinstance(value, int) or value < 1:
            raise ValueError(f"sized_name: {key}={value!r} must be an upper-case constant and an integer >= 1")
    if not sizes:
        return name
    return f"{name}[{','.join(f'{k}={sizes[k]}' for k in sorted(sizes))}]"


def split_sized(name):
    """``(name, {constant: value})`` of a :func:`sized_name` (an empty dict for a plain name)."""
    match = _SIZED.match(name)
    if match is None:
        return name, {}
    pairs = (item.split("=") for item in match.group("sizes").split(","))
    return match.group("name"), {key: int(value) for key, value in pairs}


def _script_text(name):
    """The source of FMU ``name``'s script, its capacity constants set as :func:`sized_name` asks."""
    base, sizes = split_sized(name)
    script = fmu_scripts()[_identifier(base)]
    text = script.read_text(encoding="utf-8")
    for key, value in sizes.items():
        text, count = re.subn(rf"^{key} = \d+$", f"{key} = {value}", text, flags=re.MULTILINE)
        if count != 1:
            raise BuildError(f"{script.name}: a sized build needs one line '{key} = <integer>', found {count}")
    return script, text


def model_identifier(name):
    """The model identifier of FMU ``name``: a model identifier, a script name (``"multirotor"``) or a sized name.

    Raises
    ------
    rotorfmu.errors.UnknownNameError
        If no FMU script has that name.
    """
    return _identifier(name)


def script_text(name):
    """``(script path, source)`` of FMU ``name``: what is built, a :func:`sized_name`'s capacities set."""
    return _script_text(name)


def _identifier(name):
    name = split_sized(name)[0]
    scripts = fmu_scripts()
    if name in scripts:
        return name
    for identifier, script in scripts.items():
        if name in (script.name, script.stem, script.name[: -len(SCRIPT_SUFFIX)]):
            return identifier
    raise errors.UnknownNameError(f"unknown FMU {name!r}; known FMUs: {', '.join(scripts)}")


def fmu_path(name, out_dir=None):
    """The path of the built FMU ``name`` (which may not exist yet).

    Parameters
    ----------
    name : str
        Model identifier (``"Multirotor"``) or script name (``"multirotor"``, ``"multirotor_fmu.py"``).
        A :func:`sized_name` is the FMU ``sized/<Id>.<CONSTANT>-<value>.../<Id>.fmu`` of the folder.
    out_dir : path-like, optional
        Build folder; default :func:`default_out_dir`.
    """
    identifier, sizes = _identifier(name), split_sized(name)[1]
    folder = Path(out_dir or default_out_dir())
    if sizes:
        folder = folder / "sized" / ".".join([identifier, *(f"{k}-{sizes[k]}" for k in sorted(sizes))])
    return folder / f"{identifier}.fmu"


# --- the content hash ------------------------------------------------------------------


def _gate_available():
    return sys.platform.startswith("linux") and c_compiler() is not None


def content_hash(name):
    """The hash of everything an FMU is built from.

    Covers the script, ``rotorfmu/models/*.py``, ``rotorfmu/fmu_runtime/**/*.py``, the
    status gate's source and whether it can be compiled, this module, and the rotorfmu
    and pythonfmu versions.

    Returns
    -------
    str
        64 hex digits.
    """
    return _hash([("script", _script_text(name)[1].encode("utf-8"))])


def _hash(parts):
    """:func:`content_hash` of ``[(label, bytes)]`` (the script, or a user's object) and everything else."""
    digest = hashlib.sha256()

    def add(label, data):
        digest.update(label.encode() + b"\0" + len(data).to_bytes(8, "little") + data)

    for label, data in parts:
        add(label, data)
    for root, prefix in ((MODELS, "models"), (RUNTIME, "runtime")):
        for path in sorted(root.rglob("*.py")):
            add(f"{prefix}/{path.relative_to(root).as_posix()}", path.read_bytes())
    add("gate", GATE_SOURCE.read_bytes() if _gate_available() else b"no gate")
    add("builder", Path(__file__).read_bytes())
    add("versions", f"rotorfmu {__version__} pythonfmu {_pythonfmu_version()}".encode())
    add("python", python_record().encode())
    return digest.hexdigest()


def _libpython():
    """The shared libpython of this interpreter, or None if it has none (a static build)."""
    names = [sysconfig.get_config_var(key) for key in ("INSTSONAME", "LDLIBRARY")]
    folders = [sysconfig.get_config_var("LIBDIR"), sysconfig.get_config_var("LIBPL")]
    multiarch = sysconfig.get_config_var("MULTIARCH")
    if multiarch and folders[0]:
        folders.insert(1, os.path.join(folders[0], multiarch))
    for name in names:
        if not name or not name.endswith((".so", ".dylib")) and ".so." not in name:
            continue
        for folder in folders:
            if folder and os.path.isfile(os.path.join(folder, name)):
                return os.path.realpath(os.path.join(folder, name))
    return None


def python_record():
    """The text of ``resources/rotorfmu_python.txt``: the Python the status gate loads.

    ``library`` is the shared libpython of the interpreter that builds the FMUs (the
    one whose standard library the FMU scripts were written against), ``home`` its
    prefix (the gate derives the home from the library it loaded, and uses this one if
    it cannot), ``version`` its X.Y. ``ROTORFMU_LIBPYTHON`` and ``ROTORFMU_PYTHONHOME``
    override the first two when the FMU runs.

    Returns
    -------
    str
    """
    library = _libpython() or ""
    return (
        "# The Python that binaries/*/<model>.so (rotorfmu's status gate) loads when its host runs none.\n"
        "# Override at run time with ROTORFMU_LIBPYTHON and ROTORFMU_PYTHONHOME.\n"
        f"library={library}\nhome={sys.base_prefix}\nversion={sys.version_info[0]}.{sys.version_info[1]}\n"
    )


def _pythonfmu_version():
    import pythonfmu

    return pythonfmu.__version__


def _guid(digest):
    return "{" + str(uuid.UUID(digest[:32])) + "}"


def _built_guid(path):
    try:
        with zipfile.ZipFile(path) as archive:
            head = archive.read("modelDescription.xml")[:4096]
    except (OSError, KeyError, zipfile.BadZipFile):
        return None
    match = _GUID.search(head)
    return "{" + match.group(1).decode().lower() + "}" if match else None


def is_up_to_date(name, out_dir=None):
    """True if the FMU exists and was built from the current sources."""
    return _built_guid(fmu_path(name, out_dir)) == _guid(content_hash(name))


# --- building --------------------------------------------------------------------------

_PYTHONFMU_CHILD = """
import json, sys
from pythonfmu.builder import FmuBuilder
args = json.loads(sys.argv[1])
FmuBuilder.build_FMU(args["script"], dest=args["dest"], project_files=args["project_files"],
                     needsExecutionTool=False, canGetAndSetFMUstate=True, canSerializeFMUstate=True)
"""


# Prepended to each staged script. Two copies of one build's FMU in a process (fmpy
# extracts an FMU afresh for each simulate_fmu and deletes the folder afterwards) share
# its packages in sys.modules: the first copy fixes where their submodules are looked up,
# and that folder may be gone. Adding this copy's folders to the packages' search path
# lets it import the submodules the first one did not need.
_PREAMBLE = """\
import os as _rotorfmu_os, sys as _rotorfmu_sys
for _rotorfmu_package in ("rotorfmu_models", "rotorfmu_fmu_runtime"):
    _rotorfmu_module = _rotorfmu_sys.modules.get(_rotorfmu_package)
    _rotorfmu_own = _rotorfmu_os.path.join(_rotorfmu_os.path.dirname(_rotorfmu_os.path.abspath(__file__)),
                                           _rotorfmu_package)
    if _rotorfmu_module is not None and _rotorfmu_own not in _rotorfmu_module.__path__:
        _rotorfmu_module.__path__.append(_rotorfmu_own)
# --- the FMU script as written ---
"""


_VENDORED = re.compile(r"\b(rotorfmu_models|rotorfmu_fmu_runtime)\b")


def build_tag(digest):
    """The suffix of one build's package and module names: 12 hex digits of its content hash."""
    return digest[:12]


def _per_build(text, tag):
    return _VENDORED.sub(lambda m: f"{m.group(1)}_{tag}", text)


def _stage(script, folder, digest):
    """Stage the script and its vendored packages under names of this build alone.

    ``rotorfmu_models`` becomes ``rotorfmu_models_<tag>``, ``rotorfmu_fmu_runtime``
    ``rotorfmu_fmu_runtime_<tag>`` and the script ``<name>_fmu_<tag>.py`` (``tag``: see
    :func:`build_tag`), and the imports in the script and the runtime are renamed to
    match, so FMUs from different builds in one process each run their own equations.
    """
    tag = build_tag(digest)
    models = folder / f"rotorfmu_models_{tag}"
    runtime = folder / f"rotorfmu_fmu_runtime_{tag}"
    for source, target in ((MODELS, models), (RUNTIME, runtime)):
        for path in sorted(source.rglob("*.py")):
            destination = target / path.relative_to(source)
            destination.parent.mkdir(parents=True, exist_ok=True)
            destination.write_text(_per_build(path.read_text(encoding="utf-8"), tag), encoding="utf-8")
    source = script.read_text(encoding="utf-8")
    if "from __future__" in source:
        raise BuildError(f"{script}: 'from __future__' imports are not supported in FMU scripts")
    staged = folder / f"{script.stem}_{tag}.py"
    staged.write_text(_per_build(_PREAMBLE + source, tag), encoding="utf-8")
    return staged, [models, runtime]


def _run_pythonfmu(staged, project_files, dest):
    args = json.dumps({"script": str(staged), "dest": str(dest), "project_files": [str(p) for p in project_files]})
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    result = subprocess.run(
        [sys.executable, "-c", _PYTHONFMU_CHILD, args], cwd=staged.parent, env=env, capture_output=True, text=True
    )
    if result.returncode != 0:
        raise BuildError(f"pythonfmu could not build {staged.name}:\n{result.stderr.strip()}")


def _compile_gate(folder):
    output = folder / "status_gate.so"
    command = [*(c_compiler() or ["cc"]), "-shared", "-fPIC", "-O2", "-o", str(output), str(GATE_SOURCE), "-ldl"]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise BuildError(f"cannot compile the status gate ({' '.join(command)}):\n{result.stderr.strip()}")
    return output


def _entry(name, executable=False):
    info = zipfile.ZipInfo(name, date_time=ZIP_TIME)
    info.compress_type = zipfile.ZIP_DEFLATED
    info.create_system = 3  # Unix, so that the permissions below are read
    info.external_attr = (0o100755 if executable else 0o100644) << 16
    return info


LICENSE_ENTRY = "documentation/licenses/LICENSE.txt"


def license_text():
    """rotorfmu's licence with the notices of the pythonfmu parts every FMU carries.

    Read from the ``LICENSE`` of the source checkout this package was imported from, or
    else from the installed distribution's metadata. Every built FMU carries it as
    ``documentation/licenses/LICENSE.txt``.

    Returns
    -------
    str or None
        None if neither is found.
    """
    checkout = PACKAGE.parent
    if (checkout / "pyproject.toml").is_file() and (checkout / "LICENSE").is_file():
        return (checkout / "LICENSE").read_text(encoding="utf-8")
    from importlib.metadata import PackageNotFoundError, distribution

    try:
        return distribution("rotorfmu").read_text("licenses/LICENSE")
    except PackageNotFoundError:
        return None


def _other_platform(entry):
    return entry.startswith("binaries/") and not entry.startswith(f"binaries/{PLATFORM}/")


def _patch(raw_fmu, final_fmu, digest, identifier, gate):
    """Copy ``raw_fmu`` to ``final_fmu`` with the guid, generation tool, gate and Python record set.

    Entries are written sorted by name with fixed time stamps and permissions, and the
    model description carries no generation date, so equal sources give equal bytes.
    Binaries of platforms other than :data:`PLATFORM` are left out.
    """
    entries = {}
    with zipfile.ZipFile(raw_fmu) as source:
        for item in source.infolist():
            if item.is_dir() or _other_platform(item.filename):
                continue
            data = source.read(item.filename)
            if item.filename == "modelDescription.xml":
                root = ElementTree.fromstring(data)
                root.set("guid", _guid(digest))
                root.set("generationTool", f"rotorfmu {__version__} (PythonFMU {_pythonfmu_version()})")
                root.attrib.pop("generationDateAndTime", None)
                ElementTree.indent(root)
                data = ElementTree.tostring(root, encoding="UTF-8", xml_declaration=True)
            elif gate is not None and item.filename == f"binaries/linux64/{identifier}.so":
                entries[f"binaries/linux64/{INNER_LIBRARY}"] = data
                data = gate.read_bytes()
            entries[item.filename] = data
    entries[PYTHON_RECORD] = python_record().encode()
    entries[START_VALUES_ENTRY] = b"{}\n"
    entries[GATE_ENTRY] = GATE_SOURCE.read_bytes()
    notices = license_text()
    if notices is not None:
        entries[LICENSE_ENTRY] = notices.encode()
    with zipfile.ZipFile(final_fmu, "w") as target:
        for name in sorted(entries):
            target.writestr(_entry(name, executable=name.startswith("binaries/")), entries[name])


def _validate(path):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(path))
    if problems:
        raise BuildError(
            f"{path.name} fails fmpy validate with {len(problems)} problem(s):\n  " + "\n  ".join(problems)
        )


def gate_pythonfmu(raw_fmu, final_fmu, digest, identifier):
    """Turn the pythonfmu FMU ``raw_fmu`` into ``final_fmu`` as :func:`build_fmu` turns its own.

    The status gate in front of pythonfmu's wrapper (if a C compiler is there, on Linux;
    else a warning), the record of this Python, the gate's source, the guid from
    ``digest`` and reproducible archive entries; then ``fmpy validate``. The last steps of
    :func:`build_script`.

    Parameters
    ----------
    raw_fmu, final_fmu : path-like
    digest : str
        Hex digits (at least 32) of a hash of everything the FMU is made from.
    identifier : str
        The model identifier (the name of ``binaries/linux64/<identifier>.so``).

    Raises
    ------
    BuildError
        If the gate does not compile or the result fails validation.
    """
    with tempfile.TemporaryDirectory(prefix=f"rotorfmu_gate_{identifier}_") as temp:
        gate = None
        if _gate_available():
            gate = _compile_gate(Path(temp))
        else:
            warnings.warn(
                f"{identifier}: no C compiler (cc) or not Linux: the FMU is made without the status "
                "gate, so C hosts need a libpython preloaded and errors may not reach them",
                stacklevel=3,
            )
        _patch(raw_fmu, final_fmu, digest, identifier, gate)
    _validate(Path(final_fmu))
    return Path(final_fmu)


def build_script(script, out, identifier, project_files=(), parts=()):
    """Build the FMU of a :class:`~rotorfmu.fmu_runtime.TableSlave` script that is not one of ``fmus/``.

    The same steps as :func:`build_fmu`: the runtime and the equations staged under this
    build's names, pythonfmu in a child process, the status gate, the Python record,
    validation and an atomic move to ``out``. Used for an FMU made from a user's object
    (:func:`rotorfmu.frontend.export_component.export_component`).

    Parameters
    ----------
    script : path-like
        The FMU script; its class is the model identifier ``identifier``.
    out : path-like
        The FMU to write.
    identifier : str
    project_files : sequence of path-like
        Further files for ``resources/``.
    parts : sequence of (str, bytes)
        Further content the guid is derived from (e.g. the pickled object).

    Returns
    -------
    pathlib.Path
        ``out``.
    """
    script, out = Path(script), Path(out)
    digest = _hash([("script", script.read_bytes()), *parts])
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"rotorfmu_build_{identifier}_") as temp:
        temp = Path(temp)
        staged, vendored = _stage(script, temp / "stage", digest)
        raw = temp / "raw" / f"{identifier}.fmu"
        raw.parent.mkdir()
        _run_pythonfmu(staged, [*vendored, *map(Path, project_files)], raw)
        final = gate_pythonfmu(raw, temp / f"{identifier}.fmu", digest, identifier)
        partial = out.with_name(f".{out.name}.{os.getpid()}.partial")
        shutil.copyfile(final, partial)
        os.replace(partial, out)
    return out


def build_fmu(name, out_dir=None, force=False):
    """Build one FMU if it is missing or out of date.

    Parameters
    ----------
    name : str
        Model identifier (``"Multirotor"``) or script name (``"multirotor"``), or a :func:`sized_name`.
    out_dir : path-like, optional
        Build folder; default :func:`default_out_dir`.
    force : bool
        Rebuild even if the FMU is up to date.

    Returns
    -------
    pathlib.Path
        The FMU.

    Raises
    ------
    BuildError
        If pythonfmu fails, the gate does not compile or the FMU fails validation.
    """
    identifier = _identifier(name)
    path = fmu_path(name, out_dir)
    digest = content_hash(name)
    if not force and _built_guid(path) == _guid(digest):
        return path
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"rotorfmu_build_{identifier}_") as temp:
        temp = Path(temp)
        script, text = _script_text(name)
        if split_sized(name)[1]:
            script = temp / "sized" / script.name
            script.parent.mkdir()
            script.write_text(text, encoding="utf-8")
        staged, project_files = _stage(script, temp / "stage", digest)
        raw = temp / "raw" / f"{identifier}.fmu"
        raw.parent.mkdir()
        _run_pythonfmu(staged, project_files, raw)
        gate = None
        if _gate_available():
            gate = _compile_gate(temp)
        else:
            warnings.warn(
                f"{identifier}: no C compiler (cc) or not Linux: the FMU is built without the status "
                "gate, so parameter errors show as an error log and a discarded doStep, not fmi2Error",
                stacklevel=2,
            )
        final = temp / f"{identifier}.fmu"
        _patch(raw, final, digest, identifier, gate)
        _validate(final)
        # a private name, then an atomic rename: parallel builds never see half an FMU
        partial = path.with_name(f".{path.name}.{os.getpid()}.partial")
        shutil.copyfile(final, partial)
        os.replace(partial, path)
    return path


def build_all(out_dir=None, force=False, report=None):
    """Build every FMU of ``fmus/*_fmu.py`` that is missing or out of date.

    Parameters
    ----------
    out_dir : path-like, optional
        Build folder; default :func:`default_out_dir` (``fmus/build/``).
    force : bool
        Rebuild all.
    report : callable, optional
        Called as ``report(name, path, built)`` after each FMU; ``built`` is False if it
        was up to date.

    Returns
    -------
    dict
        Model identifier -> path of the FMU.
    """
    paths = {}
    for identifier in fmu_scripts():
        built = force or not is_up_to_date(identifier, out_dir)
        paths[identifier] = build_fmu(identifier, out_dir, force=force)
        if report is not None:
            report(identifier, paths[identifier], built)
    return paths
