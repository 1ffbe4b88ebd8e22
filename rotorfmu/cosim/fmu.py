"""One FMU instance driven through the raw FMI 2.0 C functions, loaded by rotorfmu itself.

fmpy reads the model description and lends its native logger proxy (it formats the
FMU's variadic messages, which ctypes cannot); the rest is ours. The FMU's shared
library is loaded once per process and its FMI 2.0 functions bound once with ctypes
prototypes (:func:`load_library`); each :class:`FmuInstance` instantiates through that
table, with value references and values in numpy arrays passed by address, so a
batched ``fmi2SetReal`` costs one foreign call. Only FMI 2.0 Co-Simulation is hosted
(what the master runs); FMI 3.0 and Model Exchange FMUs are run by fmpy.
"""

import collections
import ctypes
import itertools
import os
import struct
import threading
from ctypes import byref, c_char_p, c_double, c_int, c_size_t, c_void_p
from pathlib import Path

import numpy as np
from fmpy import platform as PLATFORM
from fmpy import read_model_description, sharedLibraryExtension
from fmpy.fmi1 import calloc, free
from fmpy.fmi2 import (
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

from .._wrapper_state import release as release_wrapper_state
from ..errors import UserError
from .archive import COMPLETE, extract_cached

STATUS = ("ok", "warning", "discard", "error", "fatal", "pending")
OK, WARNING, DISCARD, ERROR, FATAL = range(5)
DTYPE = {"Real": np.float64, "Integer": np.int32, "Boolean": np.int32}  # fmi2Boolean is an int
CO_SIMULATION = 1  # fmi2Type fmi2CoSimulation

_ARRAY = [c_void_p, c_void_p, c_size_t, c_void_p]  # component, value references, n, values
_SIGNATURES = {
    "fmi2Instantiate": (c_void_p, [c_char_p, c_int, c_char_p, c_char_p, c_void_p, c_int, c_int]),
    "fmi2SetReal": (c_int, _ARRAY),
    "fmi2GetReal": (c_int, _ARRAY),
    "fmi2SetInteger": (c_int, _ARRAY),
    "fmi2GetInteger": (c_int, _ARRAY),
    "fmi2SetBoolean": (c_int, _ARRAY),
    "fmi2GetBoolean": (c_int, _ARRAY),
    "fmi2SetString": (c_int, _ARRAY),
    "fmi2DoStep": (c_int, [c_void_p, c_double, c_double, c_int]),
    "fmi2SetupExperiment": (c_int, [c_void_p, c_int, c_double, c_double, c_int, c_double]),
    "fmi2EnterInitializationMode": (c_int, [c_void_p]),
    "fmi2ExitInitializationMode": (c_int, [c_void_p]),
    "fmi2Terminate": (c_int, [c_void_p]),
    "fmi2FreeInstance": (None, [c_void_p]),
    "fmi2GetFMUstate": (c_int, [c_void_p, c_void_p]),
    "fmi2SetFMUstate": (c_int, [c_void_p, c_void_p]),
    "fmi2FreeFMUstate": (c_int, [c_void_p, c_void_p]),
    "fmi2SerializedFMUstateSize": (c_int, [c_void_p, c_void_p, c_void_p]),
    "fmi2SerializeFMUstate": (c_int, [c_void_p, c_void_p, c_void_p, c_size_t]),
    "fmi2DeSerializeFMUstate": (c_int, [c_void_p, c_void_p, c_size_t, c_void_p]),
}
# What an FMU that cannot get and set its state may leave out (its description says so).
_STATE_FUNCTIONS = frozenset(name for name in _SIGNATURES if "FMUstate" in name)


class Library:
    """An FMU's shared library loaded in this process, its FMI 2.0 functions bound.

    Parameters
    ----------
    path : str
        Absolute path of the library.

    Attributes
    ----------
    dll : ctypes.CDLL
    functions : dict
        ``{FMI function name: ctypes function pointer}`` with their prototypes set; a
        function of the state group the library lacks is absent.

    Raises
    ------
    OSError
        The library cannot be loaded (missing, truncated, foreign) or lacks an FMI
        function other than the state functions.
    """

    def __init__(self, path):
        self.path = path
        self.dll = ctypes.CDLL(path)
        self.functions = {}
        for name, (restype, argtypes) in _SIGNATURES.items():
            try:
                function = self.dll[name]  # item access: a pointer of our own, whoever else loaded the library
            except AttributeError:
                if name in _STATE_FUNCTIONS:
                    continue
                raise OSError(f"{os.path.basename(path)} exports no {name}") from None
            function.restype, function.argtypes = restype, argtypes
            self.functions[name] = function
        self._wrapper_state = None  # whether it is a bare pythonfmu wrapper, looked up once

    def release_wrapper_state(self):
        """Let go of a bare pythonfmu wrapper's global state (see :mod:`rotorfmu._wrapper_state`); else nothing."""
        if self._wrapper_state is False:
            return
        self._wrapper_state = release_wrapper_state(self.dll)


_LIBRARIES = {}
_LIBRARIES_LOCK = threading.Lock()


def load_library(path):
    """The :class:`Library` at ``path``, loaded and bound on first use, then kept for the process.

    The dynamic loader maps a library once per process whatever the number of
    ``dlopen`` calls, and no FMU library is ever unloaded (a pythonfmu wrapper must not
    be: its interpreter state is global), so keeping the bound table loses nothing;
    every instance of the FMU, in every run, shares it, each with its own component
    pointer.
    """
    key = os.path.abspath(path)
    library = _LIBRARIES.get(key)
    if library is None:
        with _LIBRARIES_LOCK:
            library = _LIBRARIES.get(key)
            if library is None:
                library = _LIBRARIES[key] = Library(key)
    return library


def library_path(folder, model_description):
    """Where the FMU extracted in ``folder`` keeps its Co-Simulation library for this platform."""
    identifier = model_description.coSimulation.modelIdentifier
    return Path(folder) / "binaries" / PLATFORM / (identifier + sharedLibraryExtension)


# The logger proxy (fmpy's native helper, which formats the variadic message) keeps a
# single logger for the whole process, so one module-level logger routes each message
# by the componentEnvironment pointer every instance registers with.
_MESSAGES = {}
_next_id = itertools.count(1)


def _route(env, instance, status, category, message):
    messages = _MESSAGES.get(env or 0)
    if messages is not None:
        messages.append(
            (status, (category or b"").decode("utf-8", "replace"), (message or b"").decode("utf-8", "replace"))
        )


_LOGGER = fmi2CallbackLoggerTYPE(_route)
_ALLOCATE = fmi2CallbackAllocateMemoryTYPE(calloc)
_FREE = fmi2CallbackFreeMemoryTYPE(free)


def _logger_proxy():
    try:
        from fmpy.logging import addLoggerProxy
    except Exception:  # pragma: no cover - without the proxy the message text is unformatted
        return None
    return addLoggerProxy


_PROXY = _logger_proxy()


def _callbacks(environment):
    """An instance's ``fmi2CallbackFunctions``: the module's logger (behind fmpy's proxy), calloc and free."""
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = _LOGGER
    callbacks.componentEnvironment = environment
    callbacks.allocateMemory = _ALLOCATE
    callbacks.freeMemory = _FREE
    if _PROXY is not None:
        _PROXY(byref(callbacks))
    return callbacks


class CallbackBlock:
    """The callbacks of ``count`` instances instantiated together (a fleet's C start), in one array.

    Entry ``k`` is what :class:`FmuInstance` gives an instance of its own: the same
    functions, with its own componentEnvironment, so the FMU's messages go to ``logs[k]``
    (the latest 200). :meth:`release` stops the routing (:meth:`FmuInstance.close` of an
    adopted instance stops its own).

    Attributes
    ----------
    address : int
        Where the array starts; entry ``k`` is at ``address + k * size``.
    size : int
        The bytes of one entry.
    ids, logs : list
        Each entry's componentEnvironment and log.
    """

    def __init__(self, count):
        self.size = ctypes.sizeof(fmi2CallbackFunctions)
        self.array = (fmi2CallbackFunctions * max(count, 1))()
        self.address = ctypes.addressof(self.array)
        raw = np.frombuffer(self.array, dtype=np.uint8).reshape(-1, self.size)
        raw[:] = np.frombuffer(bytes(_callbacks(0)), dtype=np.uint8)
        self.ids = [next(_next_id) for _ in range(count)]
        offset = fmi2CallbackFunctions.componentEnvironment.offset
        environment = np.ndarray(len(raw), dtype=np.uintp, buffer=self.array, offset=offset, strides=(self.size,))
        environment[:count] = self.ids
        self.logs = [collections.deque(maxlen=200) for _ in self.ids]
        _MESSAGES.update(zip(self.ids, self.logs))

    def release(self, slots=None):
        """Stop routing the messages of the entries ``slots`` (default all)."""
        for slot in range(len(self.ids)) if slots is None else slots:
            _MESSAGES.pop(self.ids[slot], None)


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


_DESCRIPTIONS = {}


def load_model_description(fmu_path):
    """Extract ``fmu_path`` into the content-addressed cache; return (folder, model description).

    Kept per process: the same file (path, size, modification time, inode) is neither
    hashed nor parsed again while its extracted folder is intact. The description is
    shared, read-only, by every system that uses the FMU.
    """
    path = os.path.abspath(fmu_path)
    try:
        info = os.stat(path)
        key = (path, info.st_size, info.st_mtime_ns, info.st_ino, info.st_dev)
    except OSError:
        key = None
    cached = _DESCRIPTIONS.get(key) if key is not None else None
    if cached is not None and (cached[0] / COMPLETE).is_file():
        return cached
    folder = extract_cached(fmu_path, "fmu")
    result = folder, read_model_description(str(folder / "modelDescription.xml"))
    if key is not None:
        _DESCRIPTIONS[key] = result
    return result


class FmuInstance:
    """A Co-Simulation instance called ``name`` of the FMU extracted in ``folder``.

    Parameters
    ----------
    name : str
        Instance name (the SSP component name).
    folder : path-like
        The extracted FMU.
    model_description : fmpy.model_description.ModelDescription
        Its description (FMI 2.0 with Co-Simulation).
    logging_on : bool
        Pass loggingOn=fmi2True so the FMU reports its messages; they are kept in
        :attr:`messages` as ``(status, category, text)`` (the latest 200).

    Raises
    ------
    UserError
        The FMU is not FMI 2.0 Co-Simulation, or its library cannot be loaded.

    Notes
    -----
    :attr:`f` maps each FMI function name to its ctypes function pointer (the
    library's, shared by every instance of the FMU in the process; the dict is the
    instance's own). They take the component :attr:`c`, arrays by address
    (:meth:`vr_argument`, :meth:`values_argument`) and return the FMI status.
    """

    def __init__(self, name, folder, model_description, logging_on=True):
        self.name = name
        self.folder = Path(folder).absolute()
        self.model_description = model_description
        self.logging_on = logging_on
        self.messages = collections.deque(maxlen=200)  # the latest are the ones a failure needs
        self.component = None  # and c, the same pointer as an int, from instantiate() on
        self.fatal = False
        self.errored = False
        if model_description.fmiVersion != "2.0" or model_description.coSimulation is None:
            raise UserError(
                f"component {name!r}: the master hosts FMI 2.0 Co-Simulation FMUs; this one is FMI "
                f"{model_description.fmiVersion}{'' if model_description.coSimulation else ' without Co-Simulation'}"
            )
        try:
            self.library = load_library(library_path(self.folder, model_description))
        except OSError as error:  # a missing, truncated or foreign binary
            raise UserError(f"component {name!r}: cannot load the FMU's binary: {error}") from None
        self._bind()

    def adopt(self, component, callbacks, slot):
        """Another instance of this FMU around ``component``, instantiated elsewhere (a fleet's C start).

        ``component`` was made by fmi2Instantiate with the callbacks ``slot`` of the
        :class:`CallbackBlock` ``callbacks``; the twin's log is that slot's, and it checks,
        reports and closes as an instance of its own.
        """
        twin = object.__new__(type(self))
        twin.name, twin.folder, twin.model_description = self.name, self.folder, self.model_description
        twin.logging_on, twin.library = self.logging_on, self.library
        twin.fatal, twin.errored = False, False
        twin._resources = getattr(self, "_resources", None)
        twin.f = dict(self.library.functions)
        twin._id, twin._callbacks, twin.messages = callbacks.ids[slot], callbacks, callbacks.logs[slot]
        twin.component = twin.c = component
        return twin

    def _bind(self):
        self.f = dict(self.library.functions)
        self._id = next(_next_id)
        self._callbacks = _callbacks(self._id)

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
        return bool(self.model_description.coSimulation.canGetAndSetFMUstate) and "fmi2GetFMUstate" in self.f

    @property
    def can_serialize_state(self):
        """Whether the FMU can serialise its state."""
        return bool(self.model_description.coSimulation.canSerializeFMUstate) and "fmi2SerializeFMUstate" in self.f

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
        if self.component is not None:
            return
        _MESSAGES[self._id] = self.messages
        md = self.model_description
        component = self.f["fmi2Instantiate"](
            self.name.encode("utf-8"),
            CO_SIMULATION,
            md.guid.encode("utf-8"),
            self._resources_uri(),
            ctypes.addressof(self._callbacks),
            0,
            int(bool(self.logging_on)),
        )
        if not component:
            _MESSAGES.pop(self._id, None)
            raise FmuCallError(self.name, "fmi2Instantiate", ERROR, None, self.last_message(OK))
        self.component = self.c = component
        self.library.release_wrapper_state()

    def _resources_uri(self):
        if getattr(self, "_resources", None) is None:
            self._resources = (self.folder / "resources").as_uri().encode("utf-8")
        return self._resources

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

    def _state_function(self, name):
        function = self.f.get(name)
        if function is None:
            raise UserError(f"component {self.name!r}: the FMU's binary exports no {name}")
        return function

    def get_state(self):
        """fmi2GetFMUstate; returns the opaque state pointer (an int)."""
        state = c_void_p()
        self.check(self._state_function("fmi2GetFMUstate")(self.c, ctypes.addressof(state)), "fmi2GetFMUstate")
        return state.value

    def set_state(self, state):
        """fmi2SetFMUstate with a pointer from :meth:`get_state`."""
        self.check(self._state_function("fmi2SetFMUstate")(self.c, state), "fmi2SetFMUstate")

    def free_state(self, state):
        """fmi2FreeFMUstate."""
        holder = c_void_p(state)
        self.check(self._state_function("fmi2FreeFMUstate")(self.c, ctypes.addressof(holder)), "fmi2FreeFMUstate")

    def serialize_state(self, state):
        """The bytes of the state ``state`` (fmi2SerializedFMUstateSize, fmi2SerializeFMUstate)."""
        size = c_size_t()
        self.check(
            self._state_function("fmi2SerializedFMUstateSize")(self.c, state, ctypes.addressof(size)),
            "fmi2SerializedFMUstateSize",
        )
        buffer = ctypes.create_string_buffer(size.value)
        self.check(
            self._state_function("fmi2SerializeFMUstate")(self.c, state, buffer, size.value), "fmi2SerializeFMUstate"
        )
        return buffer.raw

    def deserialize_state(self, data):
        """A new state pointer from the bytes of :meth:`serialize_state` (fmi2DeSerializeFMUstate); free it."""
        state = c_void_p()
        self.check(
            self._state_function("fmi2DeSerializeFMUstate")(self.c, bytes(data), len(data), ctypes.addressof(state)),
            "fmi2DeSerializeFMUstate",
        )
        return state.value

    def close(self, terminate=True):
        """fmi2Terminate (unless asked not to, or after fatal) and fmi2FreeInstance; never raises.

        The library stays loaded (see :func:`load_library`).
        """
        if self.component is None:
            return
        if not self.fatal:  # after fmi2Fatal the instance must not be touched; after fmi2Error only freed
            if terminate and not self.errored:
                self.f["fmi2Terminate"](self.c)
            self.f["fmi2FreeInstance"](self.c)
        self.component = None
        _MESSAGES.pop(self._id, None)
