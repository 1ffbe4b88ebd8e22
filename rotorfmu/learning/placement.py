"""Putting the vehicle at an episode's start in a restored system: every state RotorPy's reset sets.

RotorPy's ``QuadrotorEnv.reset`` writes the vehicle's whole state: position, velocity,
attitude, body rates, wind and rotor speeds. Here the system saved once after
initialisation is restored, then :func:`place` writes the start into it through the
FMI state functions: the vehicle's and the motors' FMU states are serialised
(``fmi2SerializeFMUstate``), their state variables (x, v, q, w; the rotor speeds; and
the start parameters x0 ..., rotor_speeds0) replaced, deserialised and set. Then every
connection is carried once more, component by component in the master's visiting order
(batched, :meth:`rotorfmu.cosim.Master.accessor`), so that each input at
t_0 (the control abstraction's state, the wind's position, the vehicle's wind and rotor
speeds) is that of the new start, as the master's own initialisation would have left it.
No FMU is instantiated or initialised again.

The serialised state must be rotorfmu's FMU runtime's (JSON, values by value reference,
:data:`rotorfmu.fmu_runtime.slave.STATE_FORMAT`); for any other (the native C FMUs) :func:`place`
returns None and the caller falls back to a saved system per start.
"""

import ctypes
import json

from fmpy import platform, sharedLibraryExtension

from ..fmu_runtime.slave import STATE_FORMAT

_c = ctypes.c_void_p


class _StateFunctions:
    """The FMU binary's fmi2SerializedFMUstateSize, fmi2SerializeFMUstate and fmi2DeSerializeFMUstate."""

    def __init__(self, info):
        identifier = info.model_description.coSimulation.modelIdentifier
        # the binary the master loaded: the same path gives the same library (and its instances)
        library = ctypes.CDLL(str(info.folder / "binaries" / platform / (identifier + sharedLibraryExtension)))
        self.size = library.fmi2SerializedFMUstateSize
        self.size.argtypes, self.size.restype = [_c, _c, ctypes.POINTER(ctypes.c_size_t)], ctypes.c_int
        self.serialize = library.fmi2SerializeFMUstate
        self.serialize.argtypes, self.serialize.restype = [_c, _c, _c, ctypes.c_size_t], ctypes.c_int
        self.deserialize = library.fmi2DeSerializeFMUstate
        self.deserialize.argtypes, self.deserialize.restype = (
            [_c, _c, ctypes.c_size_t, ctypes.POINTER(_c)],
            ctypes.c_int,
        )

    def to_bytes(self, c, state):
        size = ctypes.c_size_t()
        if self.size(c, state, ctypes.byref(size)) != 0:
            return None
        buffer = ctypes.create_string_buffer(size.value)
        return buffer.raw if self.serialize(c, state, buffer, size.value) == 0 else None

    def from_bytes(self, c, data):
        state = _c()
        status = self.deserialize(c, ctypes.c_char_p(data), len(data), ctypes.byref(state))
        return state.value if status == 0 else None


def _runtime_state(data):
    try:
        state = json.loads(data.decode("utf-8"))
    except (AttributeError, UnicodeDecodeError, ValueError):
        return None
    return state if isinstance(state, dict) and state.get("format") == STATE_FORMAT else None


class Placer:
    """Writes start states into a master's vehicle and motors (see the module text).

    Parameters
    ----------
    num_rotors : int
    """

    def __init__(self, num_rotors):
        self.n = int(num_rotors)
        self._functions = {}

    def _variables(self, state):
        """``{component: {variable name: value}}`` of the start ``state``."""
        vehicle = {}
        for key, size in (("x", 3), ("v", 3), ("q", 4), ("w", 3)):
            for i in range(size):
                vehicle[f"{key}[{i + 1}]"] = vehicle[f"{key}0[{i + 1}]"] = float(state[key][i])
        motors = {}
        for i in range(self.n):
            motors[f"rotor_speeds[{i + 1}]"] = motors[f"rotor_speeds0[{i + 1}]"] = float(state["rotor_speeds"][i])
        return {"vehicle": vehicle, "motors": motors}

    def _replace(self, master, name, values):
        runtime = master._by_name[name]  # the master's instance of the component: its FMI state calls
        instance, info = runtime.instance, runtime.info
        if hasattr(instance, "serialize_state"):  # the master's own serialisation
            to_bytes, from_bytes = instance.serialize_state, instance.deserialize_state
        else:
            functions = self._functions.get(info.fmu)
            if functions is None:
                functions = self._functions[info.fmu] = _StateFunctions(info)

            def to_bytes(state):
                return functions.to_bytes(instance.c, state)

            def from_bytes(data):
                return functions.from_bytes(instance.c, data)

        current = instance.get_state()
        try:
            data = to_bytes(current)
        finally:
            instance.free_state(current)
        state = _runtime_state(data)
        if state is None:
            return False
        for variable, value in values.items():
            state["values"][info.variables[variable].valueReference] = value
        edited = from_bytes(json.dumps(state).encode("utf-8"))
        if edited is None:
            return False
        try:
            instance.set_state(edited)
        finally:
            instance.free_state(edited)
        return True

    def place(self, master, state, recorded):
        """Write ``state`` (x, v, q, w, rotor_speeds) into ``master`` at t_0; the recorded row there, or None.

        ``master`` must be at its saved start (just restored). None means an FMU state is
        not rotorfmu's runtime's and nothing was changed.
        """
        variables = self._variables(state)
        for name, values in variables.items():
            if not self._replace(master, name, values):
                return None
        for sources, targets in self._stages(master):
            master.accessor(targets).set(master.accessor(sources).get())
        return list(master.accessor(recorded).get())

    @staticmethod
    def _stages(master):
        """``[(source names, input names)]``: the connections into each component, in visiting order."""
        into = {}
        for link in master.system.links:
            pairs = into.setdefault(link.target.name, ([], []))
            pairs[0].append(f"{link.source.name}.{link.output.name}")
            pairs[1].append(f"{link.target.name}.{link.input.name}")
        return [into[name] for name in master.system.order if name in into]


__all__ = ["Placer"]
