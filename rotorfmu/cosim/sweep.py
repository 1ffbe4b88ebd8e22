"""The master's per-step sweep in C: one foreign call per communication step.

A phase of the schedule (:mod:`.schedule`) is a fixed list of FMI calls on the master's
buffers and of transfers between them. Here it becomes one array of operations that
``sweep.c`` runs in order (doSteps, ``fmi2Get*``/``fmi2Set*`` through the function
pointers :mod:`.fmu` bound, transfers along index arrays, unit conversions), returning
the first status worse than fmi2Warning and which operation gave it; the master then
raises exactly as its Python loop does. Recording, ``until``, the signal flag and the
non-finite check stay in Python.

``sweep.c`` is compiled once per machine with ``cc`` (``CC``) into the cache
(``<cache>/sweep/<hash of the source>/``). Without a compiler, or for a schedule with a
component that is not an FMU bound by ctypes (an in-process one), the master runs the
same phases in Python: :func:`compile_phases` returns None.
"""

import ctypes
import hashlib
import os
import subprocess
import tempfile
import threading
from ctypes import c_double, c_int, c_size_t, c_void_p
from pathlib import Path

import numpy as np

SOURCE = Path(__file__).with_name("sweep.c")
DO_STEP, ARRAY_CALL, MOVE_REAL, MOVE_INT = range(4)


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


_FUNCTION = None  # rf_sweep once loaded, False if it cannot be
_LOCK = threading.Lock()


def _compile(target):
    from ..parsing import c_compiler

    compiler = c_compiler()
    if compiler is None:
        return False
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, partial = tempfile.mkstemp(prefix=".rf_sweep.", suffix=".so", dir=target.parent)
    os.close(handle)
    command = [*compiler, "-shared", "-fPIC", "-O2", "-ffp-contract=off", "-std=c99", "-o", partial, str(SOURCE)]
    try:
        done = subprocess.run(command, capture_output=True, text=True)
        if done.returncode != 0:
            return False
        os.replace(partial, target)
    finally:
        if os.path.exists(partial):
            os.unlink(partial)
    return True


def sweep_function():
    """``rf_sweep`` (a ctypes function), compiled and loaded on first use; None if it cannot be."""
    global _FUNCTION
    if _FUNCTION is None:
        with _LOCK:
            if _FUNCTION is None:
                _FUNCTION = _load() or False
    return _FUNCTION or None


def _load():
    from .archive import cache_root

    digest = hashlib.sha256(SOURCE.read_bytes()).hexdigest()[:20]
    target = cache_root() / "sweep" / digest / "rf_sweep.so"
    try:
        if not target.is_file() and not _compile(target):
            return None
        function = ctypes.CDLL(str(target)).rf_sweep
    except (OSError, AttributeError):
        return None
    function.restype = c_int
    function.argtypes = [c_void_p, c_size_t, c_double, c_void_p]
    return function


def _address(function):
    if not isinstance(function, ctypes._CFuncPtr):
        return None
    return ctypes.cast(function, c_void_p).value


def _indices(selector, size):
    return np.arange(size, dtype=np.intp)[selector].astype(np.intp)


class CompiledPhase:
    """A phase as an array of :class:`Op`, and what the master needs to name a failing one.

    ``meta[i]`` is ``(instance, function name, at_arrival, offset)``: the failure time is
    the next point if ``at_arrival``, else the current one plus ``offset``.
    """

    def __init__(self):
        self.ops, self.meta, self._keep = [], [], []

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


def compile_phases(schedule, jacobi):
    """The schedule's phases as :class:`CompiledPhase` (in phase order), or None if one cannot be swept in C."""
    if sweep_function() is None:
        return None
    compiled = []
    for phase in schedule.phases:
        out = CompiledPhase()
        if jacobi:
            ok = all(out.call(c, False) for c in phase.pushes) and all(out.step(s) for s in phase.steps)
            ok = ok and all(out.call(c, True) for c in phase.reads) and all(out.transfer(t) for t in phase.transfers)
        else:
            ok = all(out.step(s) for s in phase.steps) and all(out.call(c, True) for c in phase.reads)
            for transfers, pushes, late in phase.visits:
                ok = ok and all(out.transfer(t) for t in transfers)
                ok = ok and all(out.call(c, True) for c in pushes) and all(out.call(c, True) for c in late)
        if not ok:
            return None
        compiled.append(out.finish())
    return compiled
