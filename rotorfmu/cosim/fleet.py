"""A fleet: many systems of one structure stepped together, one foreign call per communication step.

Each member is one copy of a system (its own FMU instances and parameters). At each
communication point the fleet

1. sets each active member's *fleet inputs* (unconnected Real inputs, e.g. a reference
   or a wind computed outside) from its row of :attr:`Fleet.inputs`;
2. runs the member's step exactly as a :class:`~rotorfmu.cosim.master.Master` of the
   system runs it with its C sweep (:mod:`.sweep`): the same calls, transfers and order;
3. copies the member's *fleet outputs* (recorded Real outputs) into its row of
   :attr:`Fleet.outputs`.

:meth:`Fleet.replicate` makes the members from one initialised master (Gauss-Seidel):
each member gets new FMU instances of the same FMUs, its own row of copies of the
master's value buffers, and the master's compiled step and start-up calls with every
instance and buffer address moved to the member's (the FMU libraries and the
value-reference and index arrays are shared). So a member costs its FMUs' instantiation
and initialisation, not a master's set-up: ``fleet.c`` instantiates every member's FMUs
in one call and initialises them all in another (the start values as one array write per
component and type), and each step of all active members is one call (``fleet.c`` is
compiled with ``sweep.c``, :mod:`.host_code`). A member's
:class:`~rotorfmu.cosim.fmu.FmuInstance` objects are made only to report its failure.
Members that finished leave the active set.

``Fleet(masters, ...)`` runs members that are masters of their own, each step through
the master's own loop (``sweep="python"``, and wherever no C compiler is found): the
same calls in Python, with the same results. A member whose FMU fails is reported by its
index (:class:`FleetError`); the others keep their state.
"""

import ctypes
import functools
import operator
import weakref
from ctypes import c_char_p, c_double, c_int, c_size_t, c_void_p

import numpy as np

from ..errors import SimulationError, UserError
from .fmu import ERROR, WARNING, CallbackBlock, FmuCallError
from .host_code import HostLibrary
from .sweep import ARRAY_CALL, MOVE_INT, MOVE_REAL, CompiledPhase, Op, _address, arrival

_SIZES = [c_size_t, c_size_t, c_void_p]
LIBRARY = HostLibrary(
    "fleet",
    ["sweep.c", "fleet.c"],
    {
        "rf_fleet": (c_size_t, [c_void_p, c_void_p, c_void_p, c_size_t, c_void_p, c_void_p, c_void_p]),
        "rf_fleet_instantiate": (c_size_t, [*_SIZES, c_void_p, c_size_t, c_void_p]),
        "rf_fleet_initialize": (
            c_size_t,
            [*_SIZES, c_void_p, c_void_p, c_size_t, c_void_p, c_size_t, c_double, c_void_p, c_void_p, c_void_p],
        ),
        "rf_fleet_free": (None, [*_SIZES, c_void_p, c_void_p]),
    },
)
_TYPES = {"Real": np.float64, "Integer": np.int32, "Boolean": np.int32}
# What Fleet.replicate derives from a template alone (its records, relocations, parameter layout), made
# once per template, fleet inputs, outputs, carries and parameter names and shared by every such fleet.
_SHARES = weakref.WeakKeyDictionary()
_SHARED = (
    "_keep",
    "_input_ops",
    "_carry_buffers",
    "_records",
    "_meta",
    "_columns",
    "_start_phase",
    "_start_meta",
    "_buffer_templates",
    "_moves",
    "_plan",
    "_layout",
    "_kinds",
)
STAGES = ("fmi2Set", "fmi2SetupExperiment", "fmi2EnterInitializationMode", None, "fmi2ExitInitializationMode", None)


class FleetError(SimulationError):
    """A member's component failed; ``index`` is the member, ``error`` the FMU call's failure."""

    def __init__(self, message, index, error):
        super().__init__(message)
        self.index, self.error = index, error


def fleet_function():
    """``rf_fleet`` (a ctypes function), compiled and loaded on first use; None if it cannot be."""
    return LIBRARY.function("rf_fleet")


class _Kind(ctypes.Structure):
    """``rf_kind`` of ``fleet.c``: one component's FMU functions and instantiation arguments."""

    _fields_ = [
        *[
            (name, c_void_p)
            for name in (
                "instantiate",
                "setup_experiment",
                "enter_initialization",
                "exit_initialization",
                "terminate",
                "free_instance",
            )
        ],
        ("name", c_char_p),
        ("guid", c_char_p),
        ("resources", c_char_p),
        ("logging_on", c_int),
    ]


class _Values(ctypes.Structure):
    """``rf_values`` of ``fleet.c``: one matrix of start values, a row per member."""

    _fields_ = [
        ("component", c_size_t),
        ("inputs", c_int),
        ("function", c_void_p),
        ("vr", c_void_p),
        ("n", c_size_t),
        ("values", c_void_p),
        ("stride", c_size_t),
    ]


def _row_addresses(array, rows=None):
    """The addresses of ``array``'s rows ``rows`` (default all), a uintp array."""
    rows = np.arange(len(array)) if rows is None else np.asarray(rows)
    return np.uintp(array.ctypes.data) + rows.astype(np.uintp) * np.uintp(array.strides[0])


def _kinds(runtimes):
    """The ``rf_kind`` array of the template's components, in system order."""
    kinds = (_Kind * len(runtimes))()
    functions = (
        "fmi2Instantiate",
        "fmi2SetupExperiment",
        "fmi2EnterInitializationMode",
        "fmi2ExitInitializationMode",
        "fmi2Terminate",
        "fmi2FreeInstance",
    )
    for kind, rt in zip(kinds, runtimes):
        instance = rt.instance
        for (field, _), name in zip(_Kind._fields_, functions):
            setattr(kind, field, _address(instance.f[name]))
        kind.name = instance.name.encode("utf-8")
        kind.guid = instance.model_description.guid.encode("utf-8")
        kind.resources = instance._resources_uri()
        kind.logging_on = int(bool(instance.logging_on))
    return kinds


def _grouped(runtimes, names, what):
    """``[(runtime, [variables], first column)]``: ``names`` (``component.variable``) by component, in order."""
    by_name = {rt.name: rt for rt in runtimes}
    groups, seen = [], set()
    for column, key in enumerate(names):
        component, _, variable_name = key.partition(".")
        runtime = by_name.get(component)
        if runtime is None:
            raise UserError(f"fleet {what} {key}: no component {component!r}")
        variable = runtime.info.variable(variable_name, f"fleet {what} {key}")
        if variable.type != "Real":
            raise UserError(f"fleet {what} {key}: a {variable.type}; the fleet moves Real values")
        if groups and groups[-1][0] is runtime:
            groups[-1][1].append(variable)
        elif runtime.name in seen:
            raise UserError(f"fleet {what}: the variables of component {component!r} must be listed together")
        else:
            groups.append((runtime, [variable], column))
            seen.add(runtime.name)
    return groups


def _columns(master, plan, outputs):
    index = {name: i for i, name in enumerate(master.names)}
    missing = [key for key in outputs if key not in index]
    if missing:
        raise UserError(f"fleet output {missing[0]}: not recorded by the system's master")
    columns = np.array([plan.columns[index[key]] for key in outputs], dtype=np.intp)
    if np.any(columns >= len(plan.current)):
        raise UserError("fleet outputs: only Real outputs can be copied")
    return columns


def _start_phase(start):
    """The Gauss-Seidel calls at t0 (:func:`.sweep.arrival`) as a :class:`CompiledPhase`, or None."""
    out = CompiledPhase()
    ok = all(out.add(record, at_arrival) for record, at_arrival in arrival(start, False))
    return out.finish() if ok else None


def _op_dtype():
    """``rf_op`` as a numpy structured dtype (the same bytes as :class:`Op`)."""
    formats = {"kind": np.int32, "offset": np.float64, "h": np.float64}
    names = [name for name, _ in Op._fields_]
    return np.dtype(
        {
            "names": names,
            "formats": [formats.get(name, np.uintp) for name in names],
            "offsets": [getattr(Op, name).offset for name in names],
            "itemsize": ctypes.sizeof(Op),
        }
    )


OP_DTYPE = _op_dtype()


def op_records(ops):
    """A list of :class:`Op` as a structured array of :data:`OP_DTYPE`."""
    array = (Op * len(ops))(*ops)
    return np.frombuffer(bytes(array), dtype=OP_DTYPE).copy() if ops else np.zeros(0, dtype=OP_DTYPE)


class _Moves:
    """Where a template's records hold addresses to move: the same entries for every member.

    Per field, the record positions, which template instance or buffer each holds and its
    offset into that buffer; the members' copies are then a few indexed assignments for
    all of them at once (:meth:`apply`).

    Parameters
    ----------
    records : numpy.ndarray
        The template's records (:data:`OP_DTYPE`).
    pointers : list of int
        The template's component pointers, in component order.
    buffers : list of numpy.ndarray
        The template's value buffers the records address.
    """

    def __init__(self, records, pointers, buffers):
        self.records = records
        component = records["component"]
        self.component = [(np.flatnonzero(component == p), i) for i, p in enumerate(pointers)]
        spans = [(b.ctypes.data, b.ctypes.data + b.nbytes) for b in buffers]
        starts = np.array([start for start, _ in spans], dtype=np.uintp)
        kind = records["kind"]
        transfer = (kind == MOVE_REAL) | (kind == MOVE_INT)
        self.fields = []
        for field, which in (("a", transfer), ("b", transfer | (kind == ARRAY_CALL))):
            values = records[field]
            where, span = [], []
            for i, (start, end) in enumerate(spans):
                inside = np.flatnonzero(which & (values >= start) & (values < end))
                where.append(inside)
                span.append(np.full(len(inside), i, dtype=np.intp))
            where, span = np.concatenate(where), np.concatenate(span)
            self.fields.append((field, where, span, values[where] - starts[span]))

    def apply(self, components, bases):
        """The records of k members, (k, len(records)): ``components`` (k, m) their component
        pointers, ``bases`` (k, buffers) their buffers' addresses (functions, value references
        and index arrays stay the template's)."""
        out = np.repeat(self.records[None, :], len(components), axis=0)
        component = out["component"]
        for where, i in self.component:
            component[:, where] = components[:, i : i + 1]
        for field, where, span, offset in self.fields:
            out[field][:, where] = bases[:, span] + offset
        return out


class Fleet:
    """Step many copies of one system together; rows of :attr:`inputs` in, rows of :attr:`outputs` out.

    Parameters
    ----------
    masters : list of Master
        The members, in index order: initialised Gauss-Seidel or Jacobi masters of the same
        system (their own parameters), each at the same communication point; each step
        runs through the master's own loop. Use :meth:`replicate` for the C sweep.
    inputs : list of str
        ``component.variable`` Real inputs, not connected in the system, that the fleet sets
        before each step from :attr:`inputs` (one row per member, columns in this order;
        one component's variables listed together).
    outputs : list of str
        ``component.variable`` Real variables the masters record, copied after each step
        (and once now, at the current point) into :attr:`outputs`.
    label : str
        What a member is called in messages (``"vehicle 3: ..."``).
    carries : list of (list of str, list of str)
        As for :meth:`replicate`.
    """

    def __init__(self, masters, inputs, outputs, label="system", carries=()):
        self.masters = list(masters)
        self.label = label
        n = len(self.masters)
        self.inputs = np.zeros((n, len(inputs)))
        self.outputs = np.zeros((n, len(outputs)))
        self.k = self.masters[0].k if self.masters else 0
        self.t0, self.h = (self.masters[0].t0, self.masters[0].h) if self.masters else (0.0, 1.0)
        self.compiled = False
        self._in, self._out, self._carried = [], [], []
        for m in self.masters:
            plan = m.sweep_plan()
            self._in.append(_grouped(plan.runtimes, inputs, "input"))
            self._out.append((plan.current, _columns(m, plan, outputs)))
            self._carried.append(
                [(_grouped(plan.runtimes, a, "carry"), _grouped(plan.runtimes, b, "carry")) for a, b in carries]
            )
        for i in range(n):
            self._copy_out(i)

    # ------------------------------------------------------------ replicated members, the C path

    @classmethod
    def replicate(cls, template, parameters, inputs, outputs, label="system", carries=()):
        """A fleet of ``len(parameters)`` copies of ``template``'s system, stepped by the C sweep.

        Parameters
        ----------
        template : Master
            An initialised Gauss-Seidel master of the system whose steps sweep in C; its
            parameters are not used (it stays a master of its own; close it after).
        parameters : list of dict
            Per member ``{component.variable: value}`` applied after the system's bindings
            (as :class:`Master`'s ``parameters``); every member the same keys.
        inputs, outputs, label
            As for :class:`Fleet`.
        carries : list of (list of str, list of str)
            ``(outputs, inputs)`` pairs of Real ``component.variable`` names: after the fleet
            inputs are set and before the step, each member's outputs are read and set
            into its inputs (unconnected ones), e.g. a command computed from the inputs
            just set that must act over this step rather than the next.

        Returns
        -------
        Fleet or None
            None if the fleet cannot sweep in C here (no C compiler, a component that is
            not an FMU, a multi-rate or Jacobi system).

        Raises
        ------
        UserError
            A member's parameter refused by its FMU, naming the member.
        """
        plan = template.sweep_plan()
        if template.algorithm != "gauss-seidel" or plan.phases is None or len(plan.phases) != 1:
            return None
        if fleet_function() is None:
            return None
        self = cls([], [], [], label)
        n = len(parameters)
        self.inputs = np.zeros((n, len(inputs)))
        self.outputs = np.zeros((n, len(outputs)))
        self.k, self.t0, self.h = 0, template.t0, template.h
        shares = _SHARES.setdefault(template, {})
        key = (tuple(inputs), tuple(outputs), tuple((tuple(a), tuple(b)) for a, b in carries))
        key += (tuple(parameters[0]) if parameters else (),)
        if key not in shares:
            start = _start_phase(plan.start)
            if start is None:
                shares[key] = None
            else:
                carried = [
                    (_grouped(plan.runtimes, a, "carry"), _grouped(plan.runtimes, b, "carry")) for a, b in carries
                ]
                groups, columns = _grouped(plan.runtimes, inputs, "input"), _columns(template, plan, outputs)
                self._template(plan, groups, columns, start, carried)
                self._plan, self._layout = plan, _ParameterLayout(plan, parameters[0] if parameters else {})
                self._kinds = _kinds(plan.runtimes)
                shares[key] = {name: vars(self)[name] for name in _SHARED}
        if shares[key] is None:
            return None
        vars(self).update(shares[key])
        m = len(plan.runtimes)
        self._components = np.zeros((n, m), dtype=np.uintp)  # member i's component c, 0 once freed
        self._callbacks = [None] * n  # member i's (CallbackBlock, first slot); a block lives while a member uses it
        self._adopted = {}  # (member, component) -> the FmuInstance that reports its failures
        self._buffers = [np.repeat(buffer[None], n, axis=0) for buffer in self._buffer_templates]
        self._renewed_buffers = {}  # a renewed member's own buffers
        self._steps = np.zeros((n, len(self._records)), dtype=OP_DTYPE)
        self._ops = _row_addresses(self._steps)
        self._since = np.zeros(n, dtype=np.int64)  # the fleet step each member started at
        self._renewed = False
        self._times, self._status, self._failed = np.zeros(n), np.zeros(n, dtype=np.int32), np.zeros(n, dtype=np.uintp)
        self._counts = np.full(n, len(self._records), dtype=np.uintp)
        self._active = np.zeros(n, dtype=np.int64)
        self._step_call = functools.partial(
            fleet_function(), self._ops.ctypes.data, self._counts.ctypes.data, self._active.ctypes.data
        )
        self._addresses = self._times.ctypes.data, self._status.ctypes.data, self._failed.ctypes.data
        self.compiled = True
        try:
            self._start_members(np.arange(n), self._layout.prepare(parameters, label), self._buffers)
        except BaseException:
            self.close()
            raise
        return self

    def _template(self, plan, groups, columns, start, carried=()):
        """The template's operations of a step as records: input sets, its phase, the output copy.

        An input set's values address is its column's offset in a row of :attr:`inputs`
        (each member adds its row's address), the copy's destination 0 (its row of
        :attr:`outputs`); the rest is relocated member by member (:class:`_Relocation`).
        """
        ops, meta = [], []
        self._keep = []
        for runtime, variables, column in groups:
            vr = np.array([v.valueReference for v in variables], dtype=np.uint32)
            self._keep.append(vr)
            instance = runtime.instance
            function = _address(instance.f["fmi2SetReal"])
            offset = column * self.inputs.itemsize
            ops.append(
                Op(kind=ARRAY_CALL, n=len(vr), function=function, component=instance.c, a=vr.ctypes.data, b=offset)
            )
            meta.append((runtime.name, "fmi2SetReal", False, 0.0))
        self._input_ops = len(ops)
        self._carry_buffers = []
        for sources, targets in carried:
            width = sum(len(variables) for _, variables, _ in sources)
            if width != sum(len(variables) for _, variables, _ in targets):
                raise UserError("fleet carry: as many outputs as inputs")
            buffer = np.zeros(width)
            self._carry_buffers.append(buffer)
            for groups_, name in ((sources, "fmi2GetReal"), (targets, "fmi2SetReal")):
                for runtime, variables, column in groups_:
                    vr = np.array([v.valueReference for v in variables], dtype=np.uint32)
                    self._keep.append(vr)
                    function = _address(runtime.instance.f[name])
                    values = buffer.ctypes.data + column * buffer.itemsize
                    op = Op(kind=ARRAY_CALL, n=len(vr), function=function, component=runtime.instance.c, b=values)
                    op.a = vr.ctypes.data
                    ops.append(op)
                    meta.append((runtime.name, name, False, 0.0))
        phase = plan.phases[0]
        ops += phase.ops
        meta += [(None if i is None else _name_of(plan, i), name, at, offset) for i, name, at, offset in phase.meta]
        destination = np.arange(len(columns), dtype=np.intp)
        self._keep += [destination, columns]
        ops.append(
            Op(
                kind=MOVE_REAL,
                n=len(columns),
                a=0,
                b=plan.current.ctypes.data,
                a_index=destination.ctypes.data,
                b_index=columns.ctypes.data,
            )
        )
        meta.append((None, "copy", True, 0.0))
        self._records, self._meta = op_records(ops), meta
        self._columns = columns
        self._start_phase = start  # owns the index arrays the start's records point at (Fleet.renew runs them)
        self._start_meta = [(None if i is None else _name_of(plan, i), name) for i, name, _, _ in start.meta]
        buffers = [plan.current, *self._carry_buffers]
        inside = plan.current.ctypes.data, plan.current.ctypes.data + plan.current.nbytes
        for rt in plan.runtimes:
            for batch in rt.batches():
                if not inside[0] <= batch.values.ctypes.data < inside[1]:  # not a view into current
                    buffers.append(batch.values)
        self._buffer_templates = buffers
        pointers = [rt.instance.c for rt in plan.runtimes]
        self._moves = _Moves(self._records, pointers, buffers), _Moves(op_records(start.ops), pointers, buffers)

    def _start_members(self, indices, matrices, buffers):
        """New members ``indices``: their FMUs instantiated and initialised from t0, in two foreign calls.

        ``matrices`` are their start values (:meth:`_ParameterLayout.prepare`, a row per
        member in ``indices`` order), ``buffers`` their value buffers (the template's, a row
        per member likewise). On success they replace whatever members ``indices`` were;
        on failure every FMU made here is freed and the :class:`UserError` names the member.
        """
        library, plan = LIBRARY, self._plan
        k, m = len(indices), len(plan.runtimes)
        callbacks = CallbackBlock(k * m)
        components = np.zeros((k, m), dtype=np.uintp)
        try:
            failed = library.function("rf_fleet_instantiate")(
                k, m, ctypes.addressof(self._kinds), callbacks.address, callbacks.size, components.ctypes.data
            )
            for library_ in {id(rt.instance.library): rt.instance.library for rt in plan.runtimes}.values():
                library_.release_wrapper_state()  # a bare pythonfmu wrapper: see rotorfmu._wrapper_state
            if failed:
                slot = failed - 1
                rt = plan.runtimes[slot % m]
                log = callbacks.logs[slot][-1][2] if callbacks.logs[slot] else ""
                error = FmuCallError(rt.name, "fmi2Instantiate", ERROR, None, log)
                raise self._init_error(int(indices[slot // m]), error)
            bases = np.stack([_row_addresses(b) for b in buffers], 1)
            steps = self._moves[0].apply(components, bases)
            steps["b"][:, : self._input_ops] += _row_addresses(self.inputs, indices)[:, None]
            steps["a"][:, -1] = _row_addresses(self.outputs, indices)
            start = self._moves[1].apply(components, bases)
            values = self._layout.values(matrices)
            starts = _row_addresses(start)
            status, stage, where = np.zeros(1, dtype=np.int32), np.zeros(1, dtype=np.int32), np.zeros(1, np.uintp)
            failed = library.function("rf_fleet_initialize")(
                k,
                m,
                ctypes.addressof(self._kinds),
                components.ctypes.data,
                ctypes.addressof(values),
                values.count,
                starts.ctypes.data,
                start.shape[1],
                self.t0,
                status.ctypes.data,
                stage.ctypes.data,
                where.ctypes.data,
            )
            if failed:
                position, c, name = failed - 1, int(where[0]), STAGES[stage[0]]
                if name is None:  # a start operation
                    component, name = self._start_meta[c]
                    c = [rt.name for rt in plan.runtimes].index(component)
                elif name == "fmi2Set":
                    c, name = values.names[c]
                instance = plan.runtimes[c].instance.adopt(int(components[position, c]), callbacks, position * m + c)
                try:
                    instance.check(int(status[0]), name, self.t0)
                except FmuCallError as error:
                    instance.close()
                    components[position, c] = 0
                    raise self._init_error(int(indices[position]), error) from None
        except BaseException:
            library.function("rf_fleet_free")(
                k, m, ctypes.addressof(self._kinds), components.ctypes.data, np.ones(k * m, np.int8).ctypes.data
            )
            callbacks.release()
            raise
        for index in indices[self._components[indices].any(axis=1)]:
            self._close_member(index)  # a member renewed
        for position, index in enumerate(indices):
            self._callbacks[index] = (callbacks, position * m)
        self._components[indices] = components
        self._steps[indices] = steps
        self.outputs[indices] = buffers[0][:, self._columns]

    def _init_error(self, index, error):
        at = f" ({error.reason})" + (f": {error.log}" if error.log else "")
        return UserError(f"{self.label} {index}: component {error.component!r} failed to initialise{at}")

    def _instance(self, index, component):
        """Member ``index``'s instance of ``component`` (a name), adopted to report its failure."""
        names = [rt.name for rt in self._plan.runtimes]
        c = names.index(component)
        instance = self._adopted.get((index, c))
        if instance is None:
            callbacks, first = self._callbacks[index]
            template = self._plan.runtimes[c].instance
            instance = template.adopt(int(self._components[index, c]), callbacks, first + c)
            self._adopted[(index, c)] = instance
        return instance

    def _close_member(self, index):
        """Free member ``index``'s FMU instances, if it has any."""
        for c in range(self._components.shape[1]):
            instance = self._adopted.pop((index, c), None)
            if instance is not None:
                instance.close()
                self._components[index, c] = 0
        row = np.ascontiguousarray(self._components[index])
        LIBRARY.function("rf_fleet_free")(
            1, len(row), ctypes.addressof(self._kinds), row.ctypes.data, np.ones(len(row), np.int8).ctypes.data
        )
        self._components[index] = 0
        callbacks, first = self._callbacks[index]
        callbacks.release(range(first, first + len(row)))

    def renew(self, index, values):
        """Replace member ``index`` by a new one with parameters ``values`` (new FMU instances, from t0).

        The fleet's other members are untouched; the new member steps from the next call
        of :meth:`step` on, from its own start (its FMUs' time restarts at t0). Only for
        a fleet made by :meth:`replicate`.
        """
        if not self.compiled:
            raise UserError("Fleet.renew: only a replicated fleet renews its members")
        buffers = [buffer[None].copy() for buffer in self._buffer_templates]
        self._start_members(np.array([index]), self._layout.prepare([values], self.label, [index]), buffers)
        self._renewed_buffers[index] = buffers
        self._since[index] = self.k
        self._renewed = True

    # ------------------------------------------------------------ stepping

    def _copy_out(self, i):
        current, columns = self._out[i]
        self.outputs[i] = current[columns]

    def step(self, active, failures=None):
        """Advance the members ``active`` (indices, ascending) by one communication step.

        Parameters
        ----------
        active : array-like of int
        failures : list, optional
            If given, every member whose component failed is appended to it as a
            :class:`FleetError` (the step does not raise; the C sweep only).

        Raises
        ------
        FleetError
            For the first member (in ``active`` order) whose component failed; the
            other active members have stepped.
        """
        active = np.ascontiguousarray(active, dtype=np.int64)
        t = self.t0 + self.k * self.h
        if self.compiled:
            n = len(active)
            self._active[:n] = active
            times = self._times[:n]
            if self._renewed:  # a renewed member's clock restarted
                times[:] = self.t0 + (self.k - self._since[active]) * self.h
            else:
                times.fill(t)
            count = self._step_call(n, *self._addresses)
            self.k += 1
            if count:
                status, failed = self._status[:n], self._failed[:n]
                errors = []
                for position in np.flatnonzero(status > WARNING):
                    index, t = int(active[position]), float(times[position])
                    component, name, at_arrival, offset = self._meta[int(failed[position])]
                    instance = self._instance(index, component)
                    try:
                        instance.check(int(status[position]), name, t + self.h if at_arrival else t + offset)
                    except FmuCallError as error:
                        errors.append(self._error(index, error))
                if failures is None:
                    raise errors[0]
                failures.extend(errors)
            return
        for index in active:
            index = int(index)
            m = self.masters[index]
            try:
                for runtime, variables, column in self._in[index]:
                    values = self.inputs[index, column : column + len(variables)]
                    runtime.instance.set("Real", [v.valueReference for v in variables], values, t)
                for sources, targets in self._carried[index]:
                    values = np.concatenate(
                        [rt.instance.get("Real", [v.valueReference for v in vs], t) for rt, vs, _ in sources]
                    )
                    for runtime, variables, column in targets:
                        part = values[column : column + len(variables)]
                        runtime.instance.set("Real", [v.valueReference for v in variables], part, t)
                m.step(1)
            except FmuCallError as error:
                raise self._error(index, error) from None
            except SimulationError as error:
                raise FleetError(f"{self.label} {index}: {error}", index, error) from None
            self._copy_out(index)
        self.k += 1

    def _error(self, index, error):
        at = f" at t = {error.time:.10g} s" if error.time is not None else ""
        log = f": {error.log}" if error.log else ""
        message = f"{self.label} {index}: component {error.component!r} failed{at} ({error.reason}){log}"
        return FleetError(message, index, error)

    def close(self):
        """Free every member's FMU instances (and close the members that are masters)."""
        for m in self.masters:
            m.close()
        if self.compiled:
            for index, c in list(self._adopted):
                self._adopted.pop((index, c)).close()
                self._components[index, c] = 0
            n, m = self._components.shape
            terminate = np.ones(n * m, dtype=np.int8)
            LIBRARY.function("rf_fleet_free")(
                n, m, ctypes.addressof(self._kinds), self._components.ctypes.data, terminate.ctypes.data
            )
            blocks = {id(entry[0]): entry[0] for entry in self._callbacks if entry is not None}
            for block in blocks.values():
                block.release()
            self._callbacks = [None] * n

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def _name_of(plan, instance):
    for rt in plan.runtimes:
        if rt.instance is instance:
            return rt.name
    raise KeyError(instance)


class _ParameterLayout:
    """The value references and types of a member's parameter keys, resolved once from the template."""

    def __init__(self, plan, sample):
        self.runtimes = {rt.name: rt for rt in plan.runtimes}
        self.bindings = {}  # component -> {vr: (variable, value)} of the system's own bindings
        for rt in plan.runtimes:
            own = {}
            for variable, value, _ in rt.info.values:
                own[variable.valueReference] = (variable, value)
            self.bindings[rt.name] = own
        self._plans = {}
        self.keys = {}  # component -> [(key, variable)]
        for key in sample:
            component, _, variable_name = key.partition(".")
            rt = self.runtimes.get(component)
            if rt is None:
                raise UserError(f"fleet parameter {key}: no component {component!r}")
            variable = rt.info.variable(variable_name, f"fleet parameter {key}")
            if variable.causality not in ("parameter", "input") or variable.variability == "constant":
                raise UserError(f"fleet parameter {key}: a {variable.causality}, not a parameter or input")
            self.keys.setdefault(component, []).append((key, variable))

    def _plan(self, component, inputs):
        """``[(type, vrs, [(key or None, binding value)])]`` of ``component``'s parameters (or inputs)."""
        key = (component, inputs)
        plan = self._plans.get(key)
        if plan is None:
            entries = {}
            for vr, (variable, value) in self.bindings[component].items():
                if (variable.causality == "input") == inputs:
                    entries[vr] = (variable, None, value)
            for name, variable in self.keys.get(component, ()):
                if (variable.causality == "input") == inputs:
                    entries[variable.valueReference] = (variable, name, None)
            by_type = {}
            for vr, (variable, name, value) in entries.items():
                by_type.setdefault(variable.type, []).append((vr, variable, name, value))
            plan = self._plans[key] = [
                (t, np.array([e[0] for e in rows], dtype=np.uint32), rows) for t, rows in by_type.items()
            ]
        return plan

    def prepare(self, parameters, label, indices=None):
        """Every member's values at once, checked: ``{(component, inputs, type): (N, k) array}``.

        A bad value names its member ``indices[i]`` (default ``i``).
        """
        matrices = {}
        for component in self.runtimes:
            for inputs in (False, True):
                for type_, _, rows in self._plan(component, inputs):
                    matrix = np.zeros((len(parameters), len(rows)), dtype=_TYPES[type_])
                    keys = [(j, name) for j, (_, _, name, _) in enumerate(rows) if name is not None]
                    for j, (_, _, name, value) in enumerate(rows):
                        if name is None:
                            matrix[:, j] = value  # the system's own binding
                    if keys and len(parameters):
                        getter = operator.itemgetter(*[name for _, name in keys])
                        try:
                            matrix[:, [j for j, _ in keys]] = np.array(
                                [getter(v) for v in parameters], dtype=_TYPES[type_]
                            ).reshape(len(parameters), len(keys))
                        except KeyError as missing:
                            raise UserError(f"fleet parameter {missing.args[0]}: missing for a {label}") from None
                    if type_ == "Real":
                        bad = np.argwhere(~np.isfinite(matrix))
                        if bad.size:
                            i, j = bad[0]
                            who = i if indices is None else indices[i]
                            raise UserError(
                                f"{label} {who}: {component}.{rows[j][1].name} = {matrix[i, j]} is not a finite number"
                            )
                    matrices[(component, inputs, type_)] = matrix
        return matrices

    def values(self, matrices):
        """The ``rf_values`` array of :meth:`prepare`'s ``matrices``, and each entry's (component, FMI function)."""
        order = list(self.runtimes)
        entries, names = [], []
        for (component, inputs, type_), matrix in matrices.items():
            if not matrix.shape[1]:
                continue
            vrs = next(vrs for t, vrs, _ in self._plan(component, inputs) if t == type_)
            rt = self.runtimes[component]
            function = _address(rt.instance.f["fmi2Set" + type_])
            entries.append((order.index(component), int(inputs), function, vrs.ctypes.data, len(vrs)))
            entries[-1] += (matrix.ctypes.data, matrix.strides[0])
            names.append((order.index(component), "fmi2Set" + type_))
        array = (_Values * max(len(entries), 1))(*[_Values(*e) for e in entries])
        array.count, array.names, array.matrices = len(entries), names, matrices  # the matrices stay alive with it
        return array
