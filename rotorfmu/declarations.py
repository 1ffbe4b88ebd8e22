"""The FMU scripts' declarations, read without building: each script's class and variable table.

An FMU script (``fmus/*_fmu.py``) declares its FMU once: the class deriving from
:class:`rotorfmu.fmu_runtime.TableSlave` carries the variable table (names, value
references, types, units, start values, bounds, output dependencies), the description
and the default experiment that the built ``modelDescription.xml`` is written from.
The system description reads the ports from here, and the native FMUs their tables,
so neither needs a built FMU.

FMU scripts import the equations and the runtime as ``rotorfmu_models`` and
``rotorfmu_fmu_runtime`` (the names they have inside a pythonfmu FMU); :func:`fmu_class`
makes both names refer to this package's :mod:`rotorfmu.models` and
:mod:`rotorfmu.fmu_runtime` before it imports a script.
"""

import importlib
import pkgutil
import re
import sys
import types

from . import build

# Vectors with one element per rotor slot: the FMUs have room for MAX_ROTORS rotors and an Integer
# parameter ``num_rotors`` (ROTOR_COUNT) saying how many are used; the unused slots hold zeros.
PER_ROTOR = frozenset(
    {"rotor_speeds", "rotor_speeds_dot", "cmd_motor_speeds", "cmd_motor_thrusts", "motor_speeds_command"}
)
ROTOR_COUNT = "num_rotors"
_ELEMENT = re.compile(r"^(\w+)\[(\d+)\]$")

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


def fmu_class(name):
    """The class an FMU script declares, by model identifier (``"Multirotor"``), script name or sized name.

    Returns
    -------
    type
        A subclass of :class:`rotorfmu.fmu_runtime.TableSlave`; ``fmu_class(...).table()``
        is its :class:`rotorfmu.fmu_runtime.Table`.

    Raises
    ------
    rotorfmu.errors.UnknownNameError
        If no FMU script has that name.
    """
    if name not in _CACHE:
        identifier = build.model_identifier(name)
        script, text = build.script_text(name)  # a sized name's capacities set, as it is built
        if text not in _CACHE:
            _alias_packages()
            module = types.ModuleType(f"rotorfmu_declared_{script.stem}")
            module.__file__ = str(script)
            exec(compile(text, str(script), "exec"), module.__dict__)
            _CACHE[text] = getattr(module, identifier)
        _CACHE[name] = _CACHE[text]
    return _CACHE[name]


def unused_rotor_slot(name, num_rotors):
    """Whether the variable ``name`` (``"rotor_speeds[5]"``) is a rotor slot beyond ``num_rotors`` rotors.

    Parameters
    ----------
    name : str
        A variable name of an FMU.
    num_rotors : int or None
        The rotors its FMU uses (its ``num_rotors`` parameter); None for an FMU without one.

    Returns
    -------
    bool
    """
    element = _ELEMENT.match(name)
    return num_rotors is not None and element is not None and element[1] in PER_ROTOR and int(element[2]) > num_rotors


def script_path(name):
    """The FMU script that declares the FMU ``name`` (model identifier or script name)."""
    return build.fmu_scripts()[build.model_identifier(name)]
