"""The pythonfmu twins of the native FMUs: their variable tables, read from ``fmus/*_fmu.py``.

A native FMU has no table of its own: its names, value references, types, units,
start values, descriptions and output dependencies are those of the class of the same
model identifier in the FMU script, read by :mod:`rotorfmu.declarations` (which the
system description reads its ports from too).
"""

from .. import declarations


def twin(identifier):
    """The pythonfmu class with model identifier ``identifier`` (``"Multirotor"``, ...).

    Returns
    -------
    type
        A subclass of :class:`rotorfmu.fmu_runtime.TableSlave`; ``twin(...).table()`` is its
        :class:`rotorfmu.fmu_runtime.Table`.
    """
    return declarations.fmu_class(identifier)


def script_path(identifier):
    """The FMU script of the twin (part of the native FMU's content hash)."""
    return declarations.script_path(identifier)
