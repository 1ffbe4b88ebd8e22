"""``TableSlave``: the pythonfmu slave every rotorfmu FMU subclasses.

All variable values live in one list, ``self.values``, indexed by value reference;
``self.slots[base]`` is the int or slice of a variable or vector, so a model reads
``self.values[self.slots["x"]]`` and writes ``self.values[s] = (...)``.

A subclass sets ``VARIABLES`` (see :mod:`.table`) and overrides what it needs:

``check_parameters()``
    Raise ``ParameterError`` for a value out of bounds (called at exitInitializationMode).
``prepare()``
    Derive constants from the parameters (also called after a state is restored).
``start()``
    Put the initial state into the outputs.
``step(t, h)``
    Advance the state from t to t + h.
``update_outputs()``
    Recompute the outputs that depend on inputs (called lazily, see below).
``internal_state()`` / ``restore_internal_state(data)``
    JSON-safe hidden state beyond the variables (e.g. an RNG).

An FMU starts from its table's start values, overridden by ``resources/`` +
:data:`START_VALUES` (``{variable name: value}``; the build writes ``{}``, ``rotorfmu
pack`` a component's parameter values, its model description's ``start`` attributes
rewritten to match), so that a host that applies no parameter set runs the system.

Errors never escape into pythonfmu's wrapper, which would turn an exception into
fmi2Fatal and release the Python object. Instead they are logged with
``Fmi2Status.error`` and the call returns normally (``doStep`` returns False); the
status gate of :mod:`rotorfmu.build` then returns fmi2Error for that call.

Feedthrough outputs are recomputed when they are read after an input was set or a
step was taken, never more often: setters only mark the outputs dirty. In Initialization
Mode a read computes every output from the parameters and inputs set so far, as
exitInitializationMode will (FMI 2.0, section 4.2.4).
"""

import json
import math
import os
import sys

from pythonfmu import Fmi2Slave
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Causality, Fmi2Initial, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Boolean, Integer, Real

from .description import model_description
from .errors import ParameterError
from .table import BOOLEAN, INPUT, INTEGER, REAL, Table

_PYTHONFMU_TYPES = {REAL: Real, INTEGER: Integer, BOOLEAN: Boolean}
STATE_FORMAT = "rotorfmu-state-1"
# In resources/: the FMU's own start values, {variable name: value}
START_VALUES = "rotorfmu_start_values.json"
# A communication point within this (relative to max(1, |t|)) of the FMU's time is that time.
TIME_TOLERANCE = 1e-9


class TableSlave(Fmi2Slave):
    """Base class of rotorfmu's FMUs: declarative variables, checks, state, lazy outputs."""

    VARIABLES = ()
    description = None
    # the default system's experiment (ssp/quadrotor.ssd): 10 s at 100 Hz
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=10.0, step_size=0.01)

    @classmethod
    def table(cls):
        """The class's :class:`Table`, built once."""
        cached = cls.__dict__.get("_table")
        if cached is None:
            cached = Table(cls.VARIABLES)
            cls._table = cached
        return cached

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        _forget_older_copies_of(self.resources)
        self.start_time = 0.0
        self.time = 0.0
        table = self.table()
        self.values = table.starts()
        self._start_values_error = self._own_start_values(table)
        self.slots = table.slots
        self._feedthrough = table.feedthrough
        self._readable = table.readable
        self._real_readable = table.readable[REAL]
        self._writable = dict(table.writable)
        self._inputs = {
            t: frozenset(vr for vr in vrs if table.variables[vr].causality == INPUT)
            for t, vrs in table.writable.items()
        }
        self._bounded = [(vr, v) for vr, v in enumerate(table.variables) if v.min is not None or v.max is not None]
        self._initialized = False
        self._failed = False
        self._dirty = True
        self._register(table)

    def _own_start_values(self, table):
        """Apply resources/START_VALUES; return why it cannot be read (reported at exitInitializationMode)."""
        if not self.resources:
            return None
        path = os.path.join(self.resources, START_VALUES)
        try:
            with open(path, encoding="utf-8") as f:
                values = json.load(f)
            for name, value in values.items():
                vr = table.index.get(name)
                if vr is not None:
                    kind = table.variables[vr].type
                    self.values[vr] = float(value) if kind == REAL else bool(value) if kind == BOOLEAN else int(value)
        except FileNotFoundError:  # a bare build: the table's start values
            return None
        except (OSError, ValueError, TypeError, AttributeError) as error:
            return f"resources/{START_VALUES}: {type(error).__name__}: {error}"
        return None

    def _register(self, table):
        values = self.values
        for vr, v in enumerate(table.variables):
            kind = _PYTHONFMU_TYPES[v.type]
            initial = Fmi2Initial[v.initial] if v.initial else None
            self.register_variable(
                kind(
                    v.name,
                    causality=Fmi2Causality[v.causality],
                    description=v.description,
                    variability=Fmi2Variability[v.variability],
                    initial=initial,
                    getter=lambda vr=vr: values[vr],
                    setter=lambda x, vr=vr: values.__setitem__(vr, x),
                ),
                nested=False,
            )

    # --- hooks for the model -------------------------------------------------------

    def check_parameters(self):
        """Raise ParameterError if a parameter is out of bounds."""

    def prepare(self):
        """Derive constants from the parameters."""

    def start(self):
        """Write the initial state into the outputs."""

    def step(self, t, h):
        """Advance from t to t + h."""
        raise NotImplementedError

    def update_outputs(self):
        """Recompute the outputs that depend on inputs."""

    def internal_state(self):
        """JSON-safe hidden state (default: none)."""
        return None

    def restore_internal_state(self, data):
        """Restore what :meth:`internal_state` returned."""

    # --- reading parameters --------------------------------------------------------

    def value(self, name):
        """The value of a scalar or the list of values of a vector, by base name."""
        return self.values[self.slots[name]]

    def check_each(self, check, *names):
        """Apply ``check(name, value)`` (e.g. ``checks.finite``) to each scalar or element ``name[i]``."""
        for name in names:
            value = self.value(name)
            if isinstance(value, list):
                for i, c in enumerate(value, start=1):
                    check(f"{name}[{i}]", c)
            else:
                check(name, value)

    # --- FMI calls -----------------------------------------------------------------

    def to_xml(self, model_options=None):
        return model_description(self, self.table(), model_options)

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        """Record the start time t0 (``self.start_time``); the FMU's time starts there."""
        self.start_time = float(start_time)
        self.time = self.start_time

    def check_declared_bounds(self):
        """Raise ParameterError for the first parameter outside the bounds its variable declares."""
        values = self.values
        for vr, v in self._bounded:
            value = values[vr]
            if v.type == REAL and not math.isfinite(value):
                raise ParameterError(v.name, value, f"{v.name} is a finite number")
            if not v.admits(value):
                raise ParameterError(v.name, value, v.bound_text())

    def exit_initialization_mode(self):
        if self._start_values_error:
            self._fail(self._start_values_error)
            return
        try:
            self.check_declared_bounds()
            self.check_parameters()
            self.prepare()
            self.start()
        except ParameterError as error:
            self._fail(str(error))
            return
        except Exception as error:  # noqa: BLE001 - reported to the importer, never raised into pythonfmu
            self._fail(f"exitInitializationMode: {type(error).__name__}: {error}")
            return
        self._initialized = True
        self._dirty = True
        self._writable = self._inputs

    def do_step(self, current_time, step_size):
        if not step_size > 0.0 or math.isinf(step_size):
            self.log(f"doStep refused: step size {step_size!r} is not a finite number > 0", Fmi2Status.error)
            return False
        if not abs(current_time - self.time) <= TIME_TOLERANCE * max(1.0, abs(self.time)):
            self.log(
                f"doStep refused: communication point {current_time!r} is not the FMU's time {self.time!r} "
                "(steps must follow each other; restore an FMU state to go back)",
                Fmi2Status.error,
            )
            return False
        if not self._initialized:
            self.log("doStep called before a successful exitInitializationMode", Fmi2Status.error)
            return False
        if self._failed:
            self.log("doStep called after an error", Fmi2Status.error)
            return False
        try:
            self.step(current_time, step_size)
        except Exception as error:  # noqa: BLE001
            self._fail(f"doStep at t = {current_time!r}: {type(error).__name__}: {error}")
            return False
        self.time = current_time + step_size
        self._dirty = True
        return True

    def _fail(self, message):
        self._failed = True
        self.log(message, Fmi2Status.error)

    def _refresh(self):
        if self._failed:
            return
        if not self._initialized:
            self._dirty = False
            self._initial_outputs()
            return
        self._dirty = False
        try:
            self.update_outputs()
        except Exception as error:  # noqa: BLE001
            self._fail(f"computing the outputs: {type(error).__name__}: {error}")

    def _initial_outputs(self):
        """Initialization Mode (FMI 2.0, section 4.2.4): the outputs follow the parameters and inputs set so far,
        computed as at exitInitializationMode; parameters that fail the checks leave them at their start values
        with nothing logged (exitInitializationMode reports them)."""
        if self._start_values_error:
            return
        try:
            self.check_declared_bounds()
            self.check_parameters()
            self.prepare()
            self.start()
            self.update_outputs()
        except Exception:  # noqa: BLE001 - reported by exitInitializationMode, never raised into pythonfmu
            return

    def _get(self, vrs, kind):
        if not self._readable[kind].issuperset(vrs):
            self._bad_references(vrs, kind, self._readable[kind], "get")
            return [_zero(kind)] * len(vrs)
        if self._dirty and (not self._initialized or not self._feedthrough.isdisjoint(vrs)):
            self._refresh()
        values = self.values
        return [values[vr] for vr in vrs]

    def _set(self, vrs, new_values, kind):
        if not self._writable[kind].issuperset(vrs):
            self._bad_references(vrs, kind, self._writable[kind], "set")
            return
        values = self.values
        for vr, x in zip(vrs, new_values):
            values[vr] = x
        self._dirty = True

    def _bad_references(self, vrs, kind, allowed, verb):
        variables = self.table().variables
        bad = [vr for vr in vrs if vr not in allowed]
        names = [variables[vr].name if 0 <= vr < len(variables) else f"#{vr}" for vr in bad]
        self.log(
            f"cannot {verb} {kind} value references {bad} ({', '.join(names)})"
            + (" after initialisation" if verb == "set" and self._initialized else ""),
            Fmi2Status.error,
        )

    def get_real(self, vrs):
        # the hot path of every co-simulation step, inlined
        if not self._real_readable.issuperset(vrs):
            return self._get(vrs, REAL)
        if self._dirty and (not self._initialized or not self._feedthrough.isdisjoint(vrs)):
            self._refresh()
        values = self.values
        return [values[vr] for vr in vrs]

    def get_integer(self, vrs):
        return self._get(vrs, INTEGER)

    def get_boolean(self, vrs):
        return self._get(vrs, BOOLEAN)

    def set_real(self, vrs, values):
        if not self._writable[REAL].issuperset(vrs):
            self._set(vrs, values, REAL)
            return
        own = self.values
        for vr, x in zip(vrs, values):
            own[vr] = x
        self._dirty = True

    def set_integer(self, vrs, values):
        self._set(vrs, values, INTEGER)

    def set_boolean(self, vrs, values):
        self._set(vrs, [bool(x) for x in values], BOOLEAN)

    def get_string(self, vrs):
        if vrs:
            self._bad_references(vrs, "String", frozenset(), "get")
        return [""] * len(vrs)

    def set_string(self, vrs, values):
        if vrs:
            self._bad_references(vrs, "String", frozenset(), "set")

    # --- FMU state -----------------------------------------------------------------

    def _get_fmu_state(self):
        return {
            "format": STATE_FORMAT,
            "values": list(self.values),
            "initialized": self._initialized,
            "failed": self._failed,
            "internal": self.internal_state() if self._initialized else None,
            "time": self.time,
            "start_time": self.start_time,
        }

    @staticmethod
    def _fmu_state_from_bytes(data):
        # pythonfmu turns an exception here into fmi2Fatal; None tells the status gate
        # that the bytes are not a state of this FMU (fmi2Error)
        try:
            state = json.loads(bytes(data).decode("utf-8"))
        except (ValueError, TypeError):
            return None
        return state if isinstance(state, dict) and state.get("format") == STATE_FORMAT else None

    def _set_fmu_state(self, state):
        try:
            if state.get("format") != STATE_FORMAT or len(state["values"]) != len(self.values):
                raise ValueError("not a state of this FMU")
            self.values[:] = state["values"]
            self.time = float(state.get("time", self.time))
            self.start_time = float(state.get("start_time", self.start_time))
            self._initialized = bool(state["initialized"])
            self._failed = bool(state["failed"])
            self._writable = self._inputs if self._initialized else dict(self.table().writable)
            if self._initialized and not self._failed:
                self.prepare()
                self.restore_internal_state(state["internal"])
            self._dirty = True
        except Exception as error:  # noqa: BLE001
            self._fail(f"setFMUstate: {type(error).__name__}: {error}")


def _forget_older_copies_of(resources):
    # pythonfmu puts the resources folder at the front of sys.path at every
    # fmi2Instantiate; keep that one entry only, so the path does not grow per instance
    if resources is None or sys.path[:1] != [resources]:
        return
    sys.path[1:] = [entry for entry in sys.path[1:] if entry != resources]


def _zero(kind):
    return {REAL: 0.0, INTEGER: 0, BOOLEAN: False}[kind]
