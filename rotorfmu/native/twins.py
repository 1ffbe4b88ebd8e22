"""The pythonfmu twins of the native FMUs: their variable tables, read from ``fmus/*_fmu.py``.

A native FMU has no table of its own: its names, value references, types, units,
start values, descriptions and output dependencies are those of the class of the same
model identifier in the FMU script, imported here. FMU scripts import the equations
and the runtime as ``rotorfmu_models`` and ``rotorfmu_fmu_runtime`` (the names they have
inside a pythonfmu FMU); :func:`twin` makes both names refer to this package's
:mod:`rotorfmu.models` and :mod:`rotorfmu.fmu_runtime` before it imports a script.
"""

import importlib
import importlib.util
import pkgutil
import sys

from .. import build

_ALIASES = {"rotorfmu_models": "rotorfmu.models", "rotorfmu_fmu_runtime": "rotorfmu.fmu_runtime"}


def _alias_packages():
    for alias, name in _ALIASES.items():
        if alias in sys.modules:
            continue
        package = importlib.import_module(name)
        sys.modules[alias] = package
        for info in pkgutil.iter_modules(package.__path__):
            sys.modules[f"{alias}.{info.name}"] = importlib.import_module(f"{name}.{info.name}")


_CACHE = {}


def twin(identifier):
    """The pythonfmu class with model identifier ``identifier`` (``"Multirotor"``, ...).

    Returns
    -------
    type
        A subclass of :class:`rotorfmu.fmu_runtime.TableSlave`; ``twin(...).table()`` is its
        :class:`rotorfmu.fmu_runtime.Table`.
    """
    if identifier not in _CACHE:
        _alias_packages()
        script = build.fmu_scripts()[identifier]
        spec = importlib.util.spec_from_file_location(f"rotorfmu_native_twin_{script.stem}", script)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        _CACHE[identifier] = getattr(module, identifier)
    return _CACHE[identifier]


def script_path(identifier):
    """The FMU script of the twin (part of the native FMU's content hash)."""
    return build.fmu_scripts()[identifier]
