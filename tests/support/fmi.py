"""One FMU instance driven through fmpy's FMU2Slave, variables by name, log captured."""

import functools
import hashlib
import itertools
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    calloc,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    free,
)

_COUNTER = itertools.count()
_UNZIPPED = {}
_CAST = {"Real": float, "Integer": int, "Boolean": bool}


def unzipped(path):
    """The FMU at ``path`` extracted once per process."""
    key = str(path)
    if key not in _UNZIPPED:
        _UNZIPPED[key] = extract(key)
    return _UNZIPPED[key]


def problems(path):
    """fmpy's ``validate_fmu`` of the FMU at ``path``: its problems, checked once per content in this process.

    The validator parses every variable name (40 ms each here: 25 s for the Camera's 2204), and the
    same bytes (one build, or two byte-identical builds) get the same verdict.
    """
    return list(_problems(hashlib.sha256(Path(path).read_bytes()).hexdigest(), str(path)))


@functools.cache
def _problems(digest, path):
    from fmpy.validation import validate_fmu

    return tuple(validate_fmu(path))


class Instance:
    """An FMU instance in initialisation mode after construction; :meth:`init` leaves it.

    ``set(name=value)`` takes a scalar name or a vector/matrix base name with a sequence
    (``set(x=[1, 2, 3])``, ``set(**{"R_BS": [...9 values...]})``); ``get("x", 3)`` reads
    a vector, ``get("cmd_thrust")`` a scalar.
    """

    def __init__(self, fmu, start_time=0.0, **parameters):
        self.md = read_model_description(str(fmu))
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.logs = []
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.slave = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=unzipped(fmu),
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=f"{self.md.coSimulation.modelIdentifier}_{next(_COUNTER)}",
        )
        self.slave.instantiate(callbacks=self._callbacks, loggingOn=True)
        self.slave.setupExperiment(startTime=start_time)
        self.slave.enterInitializationMode()
        self.start_time, self.k = start_time, 0
        self.set(**parameters)

    def _log(self, env, instance, status, category, message):
        self.logs.append((status, message.decode()))

    def vrs(self, names):
        """The value references of ``names``."""
        return [self.variables[n].valueReference for n in names]

    def names(self, base):
        """Element names of a vector or matrix ``base`` (or [base] for a scalar)."""
        if base in self.variables:
            return [base]
        return [n for n in self.variables if n.startswith(base + "[")]

    def set(self, **values):
        for base, value in values.items():
            names = self.names(base)
            if not names:
                raise KeyError(base)
            value = [value] if base in self.variables else list(value)
            names = names[: len(value)]
            kind = self.variables[names[0]].type
            setter = {"Real": self.slave.setReal, "Integer": self.slave.setInteger, "Boolean": self.slave.setBoolean}[
                kind
            ]
            setter([self.variables[n].valueReference for n in names], [_CAST[kind](v) for v in value])
        return self

    def get(self, base, n=None):
        names = self.names(base) if n is None else [f"{base}[{i}]" for i in range(1, n + 1)]
        kind = self.variables[names[0]].type
        getter = {"Real": self.slave.getReal, "Integer": self.slave.getInteger, "Boolean": self.slave.getBoolean}[kind]
        values = getter([self.variables[name].valueReference for name in names])
        return values[0] if base in self.variables and n is None else list(values)

    def init(self):
        self.slave.exitInitializationMode()
        return self

    @property
    def time(self):
        """The communication point t0 + k h after k steps of :meth:`step` (h of the last call)."""
        return self.start_time + self.k * self._h if self.k else self.start_time

    def step(self, h=0.01, n=1):
        """n doSteps of size h from t0 + k h (communication points never accumulated)."""
        self._h = h
        for _ in range(n):
            self.slave.doStep(currentCommunicationPoint=self.start_time + self.k * h, communicationStepSize=h)
            self.k += 1
        return self

    def errors(self):
        """The messages logged with status error (3) or worse."""
        return [m for s, m in self.logs if s >= 3]

    def free(self):
        try:
            self.slave.terminate()
        except FMICallException:
            pass
        self.slave.freeInstance()


class Pairs:
    """Instances of two FMUs (a native one and its twin) made alike; :meth:`close` frees them all."""

    def __init__(self):
        self.made = []

    def __call__(self, native, twin, **parameters):
        """A new ``(Instance(native), Instance(twin))`` pair, both set to ``parameters``."""
        self.made.append((Instance(native, **parameters), Instance(twin, **parameters)))
        return self.made[-1]

    def close(self):
        """Free every pair made."""
        for a, b in self.made:
            a.free()
            b.free()
