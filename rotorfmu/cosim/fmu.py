"""One FMU instance driven through the raw FMI 2.0 C functions.

fmpy loads the library and instantiates (so its logger proxy formats the FMU's
variadic messages); everything after that goes through ctypes function pointers of
our own, with value references and values in numpy arrays passed by address, so a
batched ``fmi2SetReal`` costs one foreign call.
"""

import collections
import ctypes
import itertools
import struct
from ctypes import byref, c_double, c_int, c_size_t, c_void_p
from pathlib import Path

import numpy as np
from fmpy import read_model_description
from fmpy.fmi1 import calloc, free
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

from .._wrapper_state import release as release_wrapper_state
from ..errors import UserError
from .archive import extract_cached

STATUS = ("ok", "warning", "discard", "error", "fatal", "pending")
OK, WARNING, DISCARD, ERROR, FATAL = range(5)
DTYPE = {"Real": np.float64, "Integer": np.int32, "Boolean": np.int32}  # fmi2Boolean is an int

_SIGNATURES = {
    "fmi2SetReal": (c_int, [c_void_p, c_void_p, c_size_t, c_void_p]),
    "fmi2GetReal": (c_int, [c_void_p, c_void_p, c_size_t, c_void_p]),
    "fmi2SetInteger": (c_int, [c_void_p, c_void_p, c_size_t, c_void_p]),
    "fmi2GetInteger": (c_int, [c_void_p, c_void_p, c_size_t, c_void_p]),
    "fmi2SetBoolean": (c_int, [c_void_p, c_void_p, c_size_t, c_void_p]),
    "fmi2GetBoolean": (c_int, [c_void_p, c_void_p, c_size_t, c_void_p]),
    "fmi2SetString": (c_int, [c_void_p, c_void_p, c_size_t, c_void_p]),
    "fmi2DoStep": (c_int, [c_void_p, c_double, c_double, c_int]),
    "fmi2SetupExperiment": (c_int, [c_void_p, c_int, c_double, c_double, c_int, c_double]),
    "fmi2EnterInitializationMode": (c_int, [c_void_p]),
    "fmi2ExitInitializationMode": (c_int, [c_void_p]),
    "fmi2Terminate": (c_int, [c_void_p]),
    "fmi2FreeInstance": (None, [c_void_p]),
    "fmi2GetFMUstate": (c_int, [c_void_p, c_void_p]),
    "fmi2SetFMUstate": (c_int, [c_void_p, c_void_p]),
    "fmi2FreeFMUstate": (c_int, [c_void_p, c_void_p]),
}


# fmpy's logger proxy (it formats the variadic message) keeps a single Python logger for
# the whole process, so one module-level logger routes each message by the
# componentEnvironment pointer every instance registers with.
_MESSAGES = {}
_next_id = itertools.count(1)


def _route(env, instance, status, category, message):
    messages = _MESSAGES.get(env or 0)
    if messages is not None:
        messages.append(
            (status, (category or b"").decode("utf-8", "replace"), (message or b"").decode("utf-8", "replace"))
        )


_LOGGER = fmi2CallbackLoggerTYPE(_route)


class FmuCallError(Exception):
    """An FMI call returned discard, error or fatal, or an in-process component's hook raised.

    Attributes: ``component`` (instance name), ``function`` (the FMI function or the
    hook), ``status`` (int), ``time`` (simulation time or None), ``log`` (the FMU's last
    message, or the exception's text) and ``exception`` (what the hook raised, or None).
    """

    def __init__(self, component, function, status, time=None, log="", exception=None):
        self.component, self.function, self.status, self.time, self.log = component, function, status, time, log
        self.exception = exception
        at = "" if time is None else f" at t = {time:.10g} s"
        detail = f": {log}" if log else ""
        super().__init__(f"component {component!r}: {self.reason}{at}{detail}")

    @property
    def reason(self):
        """``"fmi2DoStep returned error"`` or, for a hook, ``"do_step raised ValueError"``."""
        if self.exception is not None:
            return f"{self.function} raised {type(self.exception).__name__}"
        return f"{self.function} returned {STATUS[self.status]}"


def _elf_extent(path):
    """The bytes an ELF file's own headers say it holds (None if it is no ELF file)."""
    with open(path, "rb") as f:
        head = f.read(64)
        if head[:4] != b"\x7fELF" or len(head) < 52:
            return None
        order = "<" if head[5] == 1 else ">"
        if head[4] == 2:  # 64-bit
            phoff, shoff = struct.unpack_from(order + "QQ", head, 32)
            phentsize, phnum, shentsize, shnum = struct.unpack_from(order + "HHHH", head, 54)
            segment = (order + "I4xQ16xQ", 0)  # p_type, p_offset, p_filesz
        else:
            phoff, shoff = struct.unpack_from(order + "II", head, 28)
            phentsize, phnum, shentsize, shnum = struct.unpack_from(order + "HHHH", head, 42)
            segment = (order + "II8xI", 0)
        extent = max(shoff + shnum * shentsize, phoff + phnum * phentsize)
        f.seek(phoff)
        table = f.read(phnum * phentsize)
        for i in range(phnum):
            entry = table[i * phentsize : (i + 1) * phentsize]
            if len(entry) < struct.calcsize(segment[0]):
                break
            _, offset, size = struct.unpack_from(segment[0], entry)
            extent = max(extent, offset + size)
    return extent


def check_binaries(folder, platform, where):
    """Refuse a shared library of the FMU in ``folder`` shorter than its ELF headers say.

    Loading a truncated library does not fail cleanly: the process dies of SIGBUS.
    """
    for library in sorted((Path(folder) / "binaries" / platform).glob("*.so")):
        try:
            extent = _elf_extent(library)
            size = library.stat().st_size
        except (OSError, struct.error):
            continue
        if extent is not None and size < extent:
            raise UserError(
                f"{where}: binary {library.name} is truncated ({size} of {extent} bytes); "
                "rebuild or re-download the FMU"
            )


def load_model_description(fmu_path):
    """Extract ``fmu_path`` into the content-addressed cache; return (folder, model description)."""
    folder = extract_cached(fmu_path, "fmu")
    return folder, read_model_description(str(folder / "modelDescription.xml"))


class FmuInstance:
    """A Co-Simulation instance called ``name`` of the FMU extracted in ``folder``.

    Parameters
    ----------
    name : str
        Instance name (the SSP component name).
    folder : path-like
        The extracted FMU.
    model_description : fmpy.model_description.ModelDescription
    logging_on : bool
        Pass loggingOn=fmi2True so the FMU reports its messages; they are kept in
        :attr:`messages` as ``(status, category, text)`` (the latest 200).
    """

    def __init__(self, name, folder, model_description, logging_on=True):
        self.name = name
        self.folder = Path(folder)
        self.model_description = model_description
        self.logging_on = logging_on
        self.messages = collections.deque(maxlen=200)  # the latest are the ones a failure needs
        self.component = None
        self.fatal = False
        self.errored = False
        try:
            self._slave = FMU2Slave(
                guid=model_description.guid,
                unzipDirectory=str(folder),
                modelIdentifier=model_description.coSimulation.modelIdentifier,
                instanceName=name,
            )
        except OSError as error:  # a missing, truncated or foreign binary
            raise UserError(f"component {name!r}: cannot load the FMU's binary: {error}") from None
        self._id = next(_next_id)
        _MESSAGES[self._id] = self.messages
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = _LOGGER
        self._callbacks.componentEnvironment = self._id
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(byref(self._callbacks))
        except Exception:  # pragma: no cover - without the proxy the message text is unformatted
            pass
        self.f = {}
        for fname, (restype, argtypes) in _SIGNATURES.items():
            function = self._slave.dll[fname]  # item access gives a fresh pointer, fmpy's stays untouched
            function.restype, function.argtypes = restype, argtypes
            self.f[fname] = function

    @staticmethod
    def vr_argument(vrs):
        """How a value-reference array is passed to the functions of :attr:`f`: by address."""
        return vrs.ctypes.data

    @staticmethod
    def values_argument(values):
        """How a value array is passed to the functions of :attr:`f`: by address."""
        return values.ctypes.data

    @property
    def can_save_state(self):
        """Whether the FMU can get and set its state."""
        return bool(self.model_description.coSimulation.canGetAndSetFMUstate)

    def set(self, type_, vrs, values, time=None):
        """Set the variables ``vrs`` (value references) of FMI type ``type_`` to ``values``."""
        vrs = np.asarray(vrs, dtype=np.uint32)
        if type_ == "String":
            texts = (ctypes.c_char_p * len(vrs))(*[str(v).encode() for v in values])
            status = self.f["fmi2SetString"](self.c, vrs.ctypes.data, len(vrs), ctypes.addressof(texts))
        else:
            array = np.array([float(v) if type_ == "Real" else int(v) for v in values], dtype=DTYPE[type_])
            status = self.f["fmi2Set" + type_](self.c, vrs.ctypes.data, len(vrs), array.ctypes.data)
        self.check(status, "fmi2Set" + type_, time)

    def get(self, type_, vrs, time=None):
        """The values of the variables ``vrs`` of FMI type ``type_`` (Real, Integer or Boolean), an array."""
        vrs = np.asarray(vrs, dtype=np.uint32)
        values = np.zeros(len(vrs), dtype=DTYPE[type_])
        self.check(
            self.f["fmi2Get" + type_](self.c, vrs.ctypes.data, len(vrs), values.ctypes.data), "fmi2Get" + type_, time
        )
        return values

    def last_message(self, min_status=WARNING):
        """The FMU's most recent message at ``min_status`` or worse, else its last message, else ''."""
        for status, _, text in reversed(self.messages):
            if status >= min_status:
                return text
        return self.messages[-1][2] if self.messages else ""

    def check(self, status, function, time=None):
        """Raise :class:`FmuCallError` if ``status`` is discard, error or fatal."""
        if status > WARNING:
            if status >= FATAL:
                self.fatal = True
            elif status == ERROR:
                self.errored = True
            raise FmuCallError(self.name, function, status, time, self.last_message())

    def instantiate(self):
        """fmi2Instantiate (Co-Simulation, not visible)."""
        try:
            self._slave.instantiate(callbacks=self._callbacks, loggingOn=self.logging_on)
        except Exception:
            raise FmuCallError(self.name, "fmi2Instantiate", ERROR, None, self.last_message(OK)) from None
        self.component = self._slave.component
        self.c = ctypes.cast(self.component, c_void_p).value
        release_wrapper_state(self._slave.dll)  # a bare pythonfmu wrapper: see rotorfmu._wrapper_state

    def setup_experiment(self, start_time, stop_time=None):
        """fmi2SetupExperiment, then fmi2EnterInitializationMode."""
        self.check(
            self.f["fmi2SetupExperiment"](self.c, 0, 0.0, start_time, int(stop_time is not None), stop_time or 0.0),
            "fmi2SetupExperiment",
            start_time,
        )
        self.check(self.f["fmi2EnterInitializationMode"](self.c), "fmi2EnterInitializationMode", start_time)

    def exit_initialization_mode(self, time=None):
        """fmi2ExitInitializationMode."""
        self.check(self.f["fmi2ExitInitializationMode"](self.c), "fmi2ExitInitializationMode", time)

    def get_state(self):
        """fmi2GetFMUstate; returns the opaque state pointer (an int)."""
        state = c_void_p()
        self.check(self.f["fmi2GetFMUstate"](self.c, ctypes.addressof(state)), "fmi2GetFMUstate")
        return state.value

    def set_state(self, state):
        """fmi2SetFMUstate with a pointer from :meth:`get_state`."""
        self.check(self.f["fmi2SetFMUstate"](self.c, state), "fmi2SetFMUstate")

    def free_state(self, state):
        """fmi2FreeFMUstate."""
        holder = c_void_p(state)
        self.check(self.f["fmi2FreeFMUstate"](self.c, ctypes.addressof(holder)), "fmi2FreeFMUstate")

    def close(self, terminate=True):
        """fmi2Terminate (unless asked not to, or after fatal) and fmi2FreeInstance; never raises."""
        if self.component is None:
            return
        if not self.fatal:  # after fmi2Fatal the instance must not be touched; after fmi2Error only freed
            if terminate and not self.errored:
                self.f["fmi2Terminate"](self.c)
            self.f["fmi2FreeInstance"](self.c)
        self.component = None
        _MESSAGES.pop(self._id, None)
