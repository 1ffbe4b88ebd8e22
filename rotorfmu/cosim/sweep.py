"""The master's per-step sweep: the calls and transfers of one communication step, in order.

A phase of the schedule (:mod:`.schedule`) is a fixed list of FMI calls on the master's
buffers and of transfers between them. :func:`program` puts them in the order they run
(the one place that knows the order of either algorithm); the master then runs that
program once per step, either in C (one foreign call per step: ``sweep.c`` runs the
doSteps, ``fmi2Get*``/``fmi2Set*`` through the function pointers :mod:`.fmu` bound,
transfers along index arrays and unit conversions) or in Python (:func:`run_python`,
for in-process components or without a compiler), the same operations either way. Both
return the first status worse than fmi2Warning and which operation gave it; the master
then raises from the operation's ``meta``. Recording, ``until``, the signal flag and the
non-finite check stay in the master.

``sweep.c`` is compiled once per machine with ``cc`` (``CC``) into the cache
(``<cache>/sweep/<hash of the source>/``, :mod:`.host_code`). Without a compiler, or for a schedule with a
component that is not an FMU bound by ctypes (an in-process one), :func:`compile_phases`
returns None and the master runs :func:`python_phases`.
"""

import ctypes
from ctypes import c_double, c_int, c_size_t, c_void_p

import numpy as np

from .fmu import WARNING
from .host_code import HostLibrary
from .schedule import Call, Step, Transfer

DO_STEP, ARRAY_CALL, MOVE_REAL, MOVE_INT = range(4)
MOVE = MOVE_REAL  # a transfer in Python, either type


class Op(ctypes.Structure):
    """``rf_op`` of ``sweep.c``."""

    _fields_ = [
        ("kind", c_int),
        ("n", c_size_t),
        ("function", c_void_p),
        ("component", c_void_p),
        ("a", c_void_p),
        ("b", c_void_p),
        ("offset", c_double),
        ("h", c_double),
        ("a_index", c_void_p),
        ("b_index", c_void_p),
        ("factor", c_void_p),
        ("shift", c_void_p),
    ]


LIBRARY = HostLibrary("sweep", ["sweep.c"], {"rf_sweep": (c_int, [c_void_p, c_size_t, c_double, c_void_p])})


def sweep_function():
    """``rf_sweep`` (a ctypes function), compiled and loaded on first use; None if it cannot be."""
    return LIBRARY.function("rf_sweep")


def _address(function):
    if not isinstance(function, ctypes._CFuncPtr):
        return None
    return ctypes.cast(function, c_void_p).value


def _indices(selector, size):
    return np.arange(size, dtype=np.intp)[selector].astype(np.intp)


def departure(phase, jacobi):
    """The operations of ``phase`` at t_k, each ``(record, at_arrival)``: Jacobi's inputs set, the doSteps."""
    pushes = [(c, False) for c in phase.pushes] if jacobi else []
    return pushes + [(s, False) for s in phase.steps]


def arrival(phase, jacobi):
    """The operations of ``phase`` at t_k+1: the outputs read, then Jacobi's transfers or Gauss-Seidel's visits.

    A Gauss-Seidel visit moves the values into a component's inputs, sets them and reads
    its outputs, component after component in the visiting order.
    """
    operations = [(c, True) for c in phase.reads]
    if jacobi:
        return operations + [(t, True) for t in phase.transfers]
    for transfers, pushes, late in phase.visits:
        operations += [(t, True) for t in transfers] + [(c, True) for c in pushes + late]
    return operations


def program(phase, jacobi):
    """Every operation of ``phase`` in the order it runs, each ``(record, at_arrival)``.

    The one place that orders a step of either algorithm: :func:`departure` then
    :func:`arrival`. ``at_arrival`` says a failure is at t_k+1 (else at t_k plus the
    step's offset).
    """
    return departure(phase, jacobi) + arrival(phase, jacobi)


def _meta(record, at_arrival):
    if isinstance(record, Step):
        return (record.instance, "fmi2DoStep", False, record.offset)
    if isinstance(record, Call):
        return (record.instance, record.name, at_arrival, 0.0)
    return (None, "transfer", True, 0.0)


class PythonPhase:
    """A phase as a tuple of operations that :func:`run_python` runs, and their ``meta``.

    ``meta[i]`` is ``(instance, function name, at_arrival, offset)``: the failure time is
    the next point if ``at_arrival``, else the current one plus ``offset``.
    """

    def __init__(self, operations):
        ops = []
        for i, (record, _) in enumerate(operations):
            if isinstance(record, Call):
                ops.append((ARRAY_CALL, record.function, record.c, record.vr, record.n, record.values, None, i))
            elif isinstance(record, Step):
                ops.append((DO_STEP, record.do_step, record.c, record.offset, record.h, None, None, i))
            elif isinstance(record, Transfer):
                ops.append((MOVE, *record, i))
            else:  # pragma: no cover - program() makes only these
                raise TypeError(record)
        self.ops = tuple(ops)
        self.meta = [_meta(*op) for op in operations]
        self.failed = 0


def run_python(phase, t):
    """Run a :class:`PythonPhase` at communication point ``t``, as ``rf_sweep`` runs a compiled one.

    Returns
    -------
    int
        0, or the first status worse than fmi2Warning (``phase.failed`` is then its operation).
    """
    for kind, a, b, c, d, e, f, i in phase.ops:
        if kind == ARRAY_CALL:
            status = a(b, c, d, e)
        elif kind == DO_STEP:
            status = a(b, t + c, d, 1)
        else:  # a transfer: dst[dst_index] = src[src_index] (* factor + offset)
            if e is None:
                a[b] = c[d]
            else:
                a[b] = c[d] * e + f
            continue
        if status > WARNING:
            phase.failed = i
            return status
    return 0


def python_phases(phases, jacobi):
    """The schedule's ``phases`` as :class:`PythonPhase`, in phase order."""
    return [PythonPhase(program(phase, jacobi)) for phase in phases]


class CompiledPhase:
    """A phase as an array of :class:`Op`, and what the master needs to name a failing one.

    ``meta[i]`` is ``(instance, function name, at_arrival, offset)``: the failure time is
    the next point if ``at_arrival``, else the current one plus ``offset``.
    """

    def __init__(self):
        self.ops, self.meta, self._keep = [], [], []
        self._failed = ctypes.c_size_t()
        self.where = ctypes.addressof(self._failed)

    @property
    def failed(self):
        """The operation that gave the last failing status."""
        return self._failed.value

    def add(self, record, at_arrival):
        """Append one operation of :func:`program`; False if it cannot run in C."""
        if isinstance(record, Call):
            return self.call(record, at_arrival)
        if isinstance(record, Step):
            return self.step(record)
        return self.transfer(record)

    def call(self, call, at_arrival):
        address = _address(call.function)
        if address is None or not isinstance(call.vr, int) or not isinstance(call.values, int):
            return False
        self.ops.append(Op(kind=ARRAY_CALL, n=call.n, function=address, component=call.c, a=call.vr, b=call.values))
        self.meta.append((call.instance, call.name, at_arrival, 0.0))
        return True

    def step(self, step):
        address = _address(step.do_step)
        if address is None:
            return False
        self.ops.append(Op(kind=DO_STEP, function=address, component=step.c, offset=step.offset, h=step.h))
        self.meta.append((step.instance, "fmi2DoStep", False, step.offset))
        return True

    def transfer(self, transfer):
        dst, src = transfer.dst, transfer.src
        if dst.dtype != src.dtype or dst.dtype not in (np.float64, np.int32):
            return False
        if transfer.factor is not None and dst.dtype != np.float64:
            return False
        a_index, b_index = _indices(transfer.dst_index, len(dst)), _indices(transfer.src_index, len(src))
        op = Op(
            kind=MOVE_REAL if dst.dtype == np.float64 else MOVE_INT,
            n=len(a_index),
            a=dst.ctypes.data,
            b=src.ctypes.data,
            a_index=a_index.ctypes.data,
            b_index=b_index.ctypes.data,
        )
        self._keep += [dst, src, a_index, b_index]
        if transfer.factor is not None:
            factor = np.ascontiguousarray(np.broadcast_to(transfer.factor, a_index.shape), dtype=np.float64)
            shift = np.ascontiguousarray(np.broadcast_to(transfer.offset, a_index.shape), dtype=np.float64)
            op.factor, op.shift = factor.ctypes.data, shift.ctypes.data
            self._keep += [factor, shift]
        self.ops.append(op)
        self.meta.append((None, "transfer", True, 0.0))
        return True

    def finish(self):
        self.count = len(self.ops)
        self.array = (Op * max(self.count, 1))(*self.ops)
        self.address = ctypes.addressof(self.array)
        return self


def compile_phases(phases, jacobi):
    """The schedule's ``phases`` as :class:`CompiledPhase` (in phase order), or None if one cannot be swept in C."""
    if sweep_function() is None:
        return None
    compiled = []
    for phase in phases:
        out = CompiledPhase()
        if not all(out.add(record, at_arrival) for record, at_arrival in program(phase, jacobi)):
            return None
        compiled.append(out.finish())
    return compiled
