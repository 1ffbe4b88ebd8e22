"""A casadi Function as native C over many vehicles: one foreign call per batch.

casadi generates the Function's C; a small driver loops it over the vehicles, each
vehicle's inputs and outputs one row of a C-contiguous (B, k) float64 array (a row of
stride 0 is shared by all). The library is compiled once into the cache (keyed by the
code's hash) and loaded with ctypes. Without a C compiler the Function runs in casadi's
own virtual machine: the same equations, the same numbers to rounding, slower.
"""

import ctypes
import hashlib
import os
import tempfile
import threading

import numpy as np

from ..cosim.host_code import compile_shared
from ..paths import cache_root

_DRIVER = r"""
int {name}(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);

int rf_map(casadi_int n, const casadi_real** in, const casadi_int* in_stride, int n_in,
           casadi_real** out, const casadi_int* out_stride, int n_out,
           const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w) {{
    for (casadi_int b = 0; b < n; ++b) {{
        for (int i = 0; i < n_in; ++i) arg[i] = in[i] + b * in_stride[i];
        for (int i = 0; i < n_out; ++i) res[i] = out[i] + b * out_stride[i];
        if ({name}(arg, res, iw, w, 0)) return 1;
    }}
    return 0;
}}
"""
_LOCK = threading.Lock()
_LOADED = {}


def _source(function):
    import casadi

    with tempfile.TemporaryDirectory() as folder:
        generator = casadi.CodeGenerator("equations.c", {"with_header": False, "casadi_int": "long long int"})
        generator.add(function)
        generator.generate(folder + os.sep)
        with open(os.path.join(folder, "equations.c")) as handle:
            code = handle.read()
    return code + _DRIVER.format(name=function.name())


def _compile(code, target):
    with tempfile.TemporaryDirectory() as folder:
        source = os.path.join(folder, "equations.c")
        with open(source, "w") as handle:
            handle.write(code)
        return compile_shared([source], target, libraries=("-lm",))


class Compiled:
    """``function`` evaluated over vehicles: ``compiled(*arrays)`` -> the outputs, each (B, m).

    Parameters
    ----------
    function : casadi.Function
        Dense column-vector inputs and outputs.
    """

    def __init__(self, function):
        self.function = function
        self.in_sizes = [function.size1_in(i) for i in range(function.n_in())]
        self.out_sizes = [function.size1_out(i) for i in range(function.n_out())]
        self._map = _library(function)
        if self._map is not None:
            self._arg = (ctypes.c_void_p * max(1, function.sz_arg()))()
            self._res = (ctypes.c_void_p * max(1, function.sz_res()))()
            self._iw = np.zeros(max(1, function.sz_iw()), dtype=np.int64)
            self._w = np.zeros(max(1, function.sz_w()), dtype=np.float64)

    @property
    def native(self):
        """True when the Function runs as compiled C."""
        return self._map is not None

    def __call__(self, n, *inputs):
        """The outputs for ``n`` vehicles; input i is (n, k_i), or (k_i,) shared by all."""
        inputs = [np.ascontiguousarray(a, dtype=np.float64) for a in inputs]
        outputs = [np.empty((n, m)) for m in self.out_sizes]
        if n == 0:
            return outputs
        if self._map is None:
            columns = [a.T if a.ndim == 2 else a[:, None] for a in inputs]
            values = self.function(*columns)
            values = values if isinstance(values, (tuple, list)) else [values]
            for out, value in zip(outputs, values):
                out[:] = np.array(value).reshape(out.shape[1], -1).T
            return outputs
        pointers = (ctypes.c_void_p * len(inputs))(*[a.ctypes.data for a in inputs])
        strides = (ctypes.c_longlong * len(inputs))(*[a.shape[1] if a.ndim == 2 else 0 for a in inputs])
        out_pointers = (ctypes.c_void_p * len(outputs))(*[o.ctypes.data for o in outputs])
        out_strides = (ctypes.c_longlong * len(outputs))(*self.out_sizes)
        failed = self._map(
            n, pointers, strides, len(inputs), out_pointers, out_strides, len(outputs),
            self._arg, self._res, self._iw.ctypes.data, self._w.ctypes.data,
        )  # fmt: skip
        if failed:
            raise FloatingPointError(f"{self.function.name()}: the generated code failed")
        return outputs


def _library(function):
    code = _source(function)
    digest = hashlib.sha256(code.encode()).hexdigest()[:20]
    with _LOCK:
        if digest in _LOADED:
            return _LOADED[digest]
        target = cache_root() / "equations" / digest / f"{function.name()}.so"
        try:
            found = target.is_file() or _compile(code, target)
            entry = ctypes.CDLL(str(target)).rf_map if found else None
        except OSError:
            entry = None
        if entry is not None:
            entry.restype = ctypes.c_int
            entry.argtypes = [ctypes.c_longlong] + [ctypes.c_void_p] * 10
            entry.argtypes[3] = ctypes.c_int
            entry.argtypes[6] = ctypes.c_int
        _LOADED[digest] = entry
        return entry
