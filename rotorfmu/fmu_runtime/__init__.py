"""The thin framework every rotorfmu FMU script stands on.

An FMU script declares its variables in one table (:mod:`.table`), subclasses
:class:`.slave.TableSlave` and writes only its equations: ``check_parameters``,
``initialize``, ``step`` and, for outputs that depend on inputs, ``update_outputs``.
The base class does the FMI plumbing: value references in table order, fast batched
getters and setters, lazily recomputed feedthrough outputs, parameter checks at
``exitInitializationMode``, a JSON-safe FMU state (RNG state included) and a
``modelDescription.xml`` that passes ``fmpy validate`` (:mod:`.description`).

Standard library and pythonfmu only. Inside an FMU this package is imported as
``rotorfmu_fmu_runtime`` (the builder copies it into ``resources/``); its imports are
relative so that the rename is harmless.
"""

from .slave import TableSlave
from .table import INPUT, LOCAL, OUTPUT, PARAMETER, Table, Variable, boolean, integer, matrix, real, vector

__all__ = [
    "TableSlave",
    "Table",
    "Variable",
    "real",
    "integer",
    "boolean",
    "vector",
    "matrix",
    "PARAMETER",
    "INPUT",
    "OUTPUT",
    "LOCAL",
]
