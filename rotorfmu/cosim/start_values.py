"""An FMU that starts from a component's parameter values, for hosts that apply no parameter set.

Ecos applies an SSP parameter set only when told its name, and fmu-manipulation-toolbox's
container applies none, so in those hosts a component runs with its FMU's own start
values. rotorfmu's pythonfmu FMUs read their start values from
``resources/rotorfmu_start_values.json`` (:mod:`rotorfmu.fmu_runtime.slave`; the build
writes ``{}``): :func:`with_start_values` writes a copy whose file holds the component's
values and whose ``modelDescription.xml`` states them as ``start``, with a guid of its own.
rotorfmu's native C FMUs (FMI 2.0) read the same file (``rotorfmu/native/c/rf_start.h``) and
accept the copy's guid, which :func:`copy_guid` derives from their own and the file's bytes.
Anyone else's FMUs cannot be told; :func:`carries_start_values` says which are which.
"""

import json
import uuid
import zipfile
from xml.etree import ElementTree

from ..build import START_VALUES_ENTRY

# Causalities whose start value a host may rely on and the FMU applies
_STARTED = ("parameter", "input")


def carries_start_values(fmu):
    """True if ``fmu`` reads its start values from ``resources/rotorfmu_start_values.json``."""
    try:
        with zipfile.ZipFile(fmu) as z:
            return START_VALUES_ENTRY in z.namelist()
    except (OSError, zipfile.BadZipFile):
        return False


_FNV_PRIME = 0x100000001B3
_FNV_BASIS = 0xCBF29CE484222325


def _fnv1a(h, data):
    for byte in data:
        h = ((h ^ byte) * _FNV_PRIME) & 0xFFFFFFFFFFFFFFFF
    return h


def copy_guid(guid, start_values):
    """The guid of a copy of the FMU ``guid`` whose start-values file holds the bytes ``start_values``.

    Two chained 64-bit FNV-1a hashes of the guid, a NUL and the bytes: what the native runtime
    computes (``rf_copy_guid``) to accept the copy's guid.

    Parameters
    ----------
    guid : str
        The original FMU's guid.
    start_values : bytes
        The copy's ``resources/rotorfmu_start_values.json``.

    Returns
    -------
    str
        ``"{8-4-4-4-12}"``, lower-case hex.
    """
    data = guid.encode() + b"\0" + start_values
    first = _fnv1a(_FNV_BASIS, data)
    second = _fnv1a(first, data)
    return "{" + str(uuid.UUID(f"{first:016x}{second:016x}")) + "}"


def _text(kind, value):
    if kind == "Boolean":
        return "true" if value else "false"
    if kind == "Integer":
        return str(int(value))
    return repr(float(value))


def _json(kind, value):
    return bool(value) if kind == "Boolean" else int(value) if kind == "Integer" else float(value)


def with_start_values(fmu, parameters, out):
    """Copy ``fmu`` to ``out`` with ``parameters`` as its start values.

    Parameters
    ----------
    fmu, out : path-like
        An FMU for which :func:`carries_start_values` is true, and the copy to write.
    parameters : iterable of rotorfmu.cosim.ssv.Parameter
        Values by variable name; those that name no parameter or input of the FMU are
        left out (the SSP's parameter set still carries them).

    Returns
    -------
    list of str
        The names whose start value the copy carries.
    """
    with zipfile.ZipFile(fmu) as source:
        items = [(item, source.read(item.filename)) for item in source.infolist()]
    wanted = {p.name: p for p in parameters}
    applied = {}
    for index, (item, data) in enumerate(items):
        if item.filename != "modelDescription.xml":
            continue
        root = ElementTree.fromstring(data)
        for variable in root.iter("ScalarVariable"):
            parameter = wanted.get(variable.get("name"))
            if parameter is None or variable.get("causality") not in _STARTED or len(variable) == 0:
                continue
            kind = variable[0].tag
            if kind not in ("Real", "Integer", "Boolean"):
                continue
            variable[0].set("start", _text(kind, parameter.value))
            applied[parameter.name] = _json(kind, parameter.value)
        own = (json.dumps(applied, indent=1, sort_keys=True) + "\n").encode()
        root.set("guid", copy_guid(root.get("guid", ""), own))
        items[index] = (item, ElementTree.tostring(root, encoding="UTF-8", xml_declaration=True))
    with zipfile.ZipFile(out, "w") as target:
        for item, data in items:
            if item.filename == START_VALUES_ENTRY:
                data = own
            target.writestr(item, data)
    return sorted(applied)
