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
each member gets new FMU instances of the same FMUs, its own copies of the master's
value buffers, and the master's compiled step and start-up calls with every instance and
buffer address moved to the member's (the FMU libraries and the value-reference and
index arrays are shared). So a member costs its FMUs' instantiation and initialisation,
not a master's set-up; all of it for all active members is one call of ``fleet.c``
(compiled with ``sweep.c``). Members that finished leave the active set.

``Fleet(masters, ...)`` runs members that are masters of their own, each step through
the master's own loop (``sweep="python"``, and wherever no C compiler is found): the
same calls in Python, with the same results. A member whose FMU fails is reported by its
index (:class:`FleetError`); the others keep their state.
"""

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
import threading
from ctypes import c_size_t, c_void_p

import numpy as np

from ..errors import SimulationError, UserError
from .fmu import WARNING, FmuCallError
from .sweep import ARRAY_CALL, MOVE_INT, MOVE_REAL, CompiledPhase, Op, _address, arrival, sweep_function
from .sweep import SOURCE as SWEEP_SOURCE

SOURCE = SWEEP_SOURCE.with_name("fleet.c")
_FUNCTION = None  # rf_fleet once loaded, False if it cannot be
_LOCK = threading.Lock()
_TYPES = {"Real": np.float64, "Integer": np.int32, "Boolean": np.int32}


class FleetError(SimulationError):
    """A member's component failed; ``index`` is the member, ``error`` the FMU call's failure."""

    def __init__(self, message, index, error):
        super().__init__(message)
        self.index, self.error = index, error


def _compile(target):
    compiler = os.environ.get("CC", "cc")
    if shutil.which(compiler) is None:
        return False
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, partial = tempfile.mkstemp(prefix=".rf_fleet.", suffix=".so", dir=target.parent)
    os.close(handle)
    command = [compiler, "-shared", "-fPIC", "-O2", "-ffp-contract=off", "-std=c99", "-o", partial]
    try:
        done = subprocess.run(command + [str(SWEEP_SOURCE), str(SOURCE)], capture_output=True, text=True)
        if done.returncode != 0:
            return False
        os.replace(partial, target)
    finally:
        if os.path.exists(partial):
            os.unlink(partial)
    return True


def fleet_function():
    """``rf_fleet`` (a ctypes function), compiled and loaded on first use; None if it cannot be."""
    global _FUNCTION
    if _FUNCTION is None:
        with _LOCK:
            if _FUNCTION is None:
                _FUNCTION = _load() or False
    return _FUNCTION or None


def _load():
    from .archive import cache_root

    digest = hashlib.sha256(SWEEP_SOURCE.read_bytes() + SOURCE.read_bytes()).hexdigest()[:20]
    target = cache_root() / "fleet" / digest / "rf_fleet.so"
    try:
        if not target.is_file() and not _compile(target):
            return None
        function = ctypes.CDLL(str(target)).rf_fleet
    except (OSError, AttributeError):
        return None
    function.restype = c_size_t
    function.argtypes = [c_void_p, c_void_p, c_void_p, c_size_t, c_void_p, c_void_p, c_void_p]
    return function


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


class _Relocation:
    """Template addresses -> a member's: instance pointers and addresses inside the template's buffers."""

    def __init__(self):
        self.pointers = {}
        self.spans = []  # (start, end, member base)

    def add_buffer(self, template, copy):
        start = template.ctypes.data
        self.spans.append((start, start + template.nbytes, copy.ctypes.data))


class _Moves:
    """Where a template's records hold addresses to move: the same entries for every member.

    Per field, the record positions, which template pointer or buffer each holds and its
    offset into that buffer; a member's copy is then three indexed assignments.
    """

    def __init__(self, records, relocation):
        self.records = records
        self.pointers = list(relocation.pointers)
        component = records["component"]
        self.component = [(np.flatnonzero(component == p), i) for i, p in enumerate(self.pointers)]
        self.starts = np.array([start for start, _, _ in relocation.spans], dtype=np.uintp)
        kind = records["kind"]
        transfer = (kind == MOVE_REAL) | (kind == MOVE_INT)
        self.fields = []
        for field, which in (("a", transfer), ("b", transfer | (kind == ARRAY_CALL))):
            values = records[field]
            where, span = [], []
            for i, (start, end, _) in enumerate(relocation.spans):
                inside = np.flatnonzero(which & (values >= start) & (values < end))
                where.append(inside)
                span.append(np.full(len(inside), i, dtype=np.intp))
            where, span = np.concatenate(where), np.concatenate(span)
            self.fields.append((field, where, span, values[where] - self.starts[span]))

    def apply(self, relocation):
        """A copy of the records with ``relocation``'s member addresses (functions, value references and
        index arrays stay the template's)."""
        out = self.records.copy()
        component = out["component"]
        pointers = [relocation.pointers[p] for p in self.pointers]
        for where, i in self.component:
            component[where] = pointers[i]
        bases = np.array([base for _, _, base in relocation.spans], dtype=np.uintp)
        for field, where, span, offset in self.fields:
            out[field][where] = bases[span] + offset
        return out


class _Member:
    """One replicated system: its instances, buffers and relocated calls."""

    def __init__(self, name, plan, relocation, instances, buffers, current):
        self.name, self.plan = name, plan
        self.relocation, self.instances, self.buffers, self.current = relocation, instances, buffers, current

    def close(self):
        for instance in self.instances.values():
            instance.close()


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
        self.members = []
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
        start = _start_phase(plan.start)
        if start is None:
            return None
        self = cls([], [], [], label)
        n = len(parameters)
        self.inputs = np.zeros((n, len(inputs)))
        self.outputs = np.zeros((n, len(outputs)))
        self.k, self.t0, self.h = 0, template.t0, template.h
        carried = [(_grouped(plan.runtimes, a, "carry"), _grouped(plan.runtimes, b, "carry")) for a, b in carries]
        groups, columns = _grouped(plan.runtimes, inputs, "input"), _columns(template, plan, outputs)
        self._template(plan, groups, columns, start, carried)
        self._plan, self._layout = plan, _ParameterLayout(plan, parameters[0] if parameters else {})
        self._layout.prepare(parameters, label)
        self._step_arrays = []
        try:
            for i in range(n):
                member, step = self._member(i)
                self.members.append(member)
                self._step_arrays.append(step)
                self._out.append((member.current, self._columns))
                self._copy_out(i)
        except BaseException:
            self.close()
            raise
        self._ops = (c_void_p * max(n, 1))(*[a.ctypes.data for a in self._step_arrays])
        self._since = np.zeros(n, dtype=np.int64)  # the fleet step each member started at
        self._renewed = False
        self._times, self._status, self._failed = np.zeros(n), np.zeros(n, dtype=np.int32), np.zeros(n, dtype=np.uintp)
        self._counts = np.full(n, len(self._records), dtype=np.uintp)
        self.compiled = True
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
        self._start = op_records(start.ops)
        self._start_phase = start  # owns the index arrays the start's records point at (Fleet.renew runs them)
        self._moves = None  # made with the first member (its relocation has the template's keys)
        self._start_meta = [(None if i is None else _name_of(plan, i), name) for i, name, _, _ in start.meta]

    def _member(self, index, values=None):
        """Member ``index`` with the prepared row ``index`` of the parameters, or with ``values``."""
        plan, layout = self._plan, self._layout
        relocation = _Relocation()
        instances = {}
        buffers = [plan.current.copy()]
        relocation.add_buffer(plan.current, buffers[0])
        for buffer in self._carry_buffers:
            copy = buffer.copy()
            buffers.append(copy)
            relocation.add_buffer(buffer, copy)
        inside = plan.current.ctypes.data, plan.current.ctypes.data + plan.current.nbytes
        for rt in plan.runtimes:
            for batch in rt.batches():
                address = batch.values.ctypes.data
                if inside[0] <= address < inside[1]:
                    continue  # a view into current
                copy = batch.values.copy()
                buffers.append(copy)
                relocation.add_buffer(batch.values, copy)
        try:
            for rt in plan.runtimes:
                instance = rt.instance.sibling()
                instances[rt.name] = instance
                instance.instantiate()
                relocation.pointers[rt.instance.c] = instance.c
            t0 = self.t0
            for rt in plan.runtimes:
                instance = instances[rt.name]
                for inputs in (False, True):
                    if values is None:
                        layout.apply_row(instance, rt.name, index, inputs, t0)
                    else:
                        layout.apply(instance, rt.name, values, inputs, t0)
                    if not inputs:
                        instance.setup_experiment(t0, None)
            member = _Member(index, plan, relocation, instances, buffers, buffers[0])
            if self._moves is None:
                self._moves = _Moves(self._records, relocation), _Moves(self._start, relocation)
            start = self._moves[1].apply(relocation)
            self._run_start(member, start, t0)
            for rt in plan.runtimes:
                instances[rt.name].exit_initialization_mode(t0)
            self._run_start(member, start, t0)
        except FmuCallError as error:
            for instance in instances.values():
                instance.close()
            at = f" ({error.reason})" + (f": {error.log}" if error.log else "")
            raise UserError(f"{self.label} {index}: component {error.component!r} failed to initialise{at}") from None
        except BaseException:
            for instance in instances.values():
                instance.close()
            raise
        step = self._moves[0].apply(relocation)
        step["b"][: self._input_ops] += np.uintp(self.inputs.ctypes.data + index * self.inputs.strides[0])
        step["a"][-1] = self.outputs.ctypes.data + index * self.outputs.strides[0]
        return member, step

    def renew(self, index, values):
        """Replace member ``index`` by a new one with parameters ``values`` (new FMU instances, from t0).

        The fleet's other members are untouched; the new member steps from the next call
        of :meth:`step` on, from its own start (its FMUs' time restarts at t0). Only for
        a fleet made by :meth:`replicate`.
        """
        if not self.compiled:
            raise UserError("Fleet.renew: only a replicated fleet renews its members")
        member, step = self._member(index, values)
        self.members[index].close()
        self.members[index], self._step_arrays[index] = member, step
        self._ops[index] = step.ctypes.data
        self._since[index] = self.k
        self._renewed = True
        self._out[index] = (member.current, self._columns)
        self._copy_out(index)

    def _run_start(self, member, records, t0):
        if not len(records):
            return
        failed = ctypes.c_size_t()
        status = sweep_function()(records.ctypes.data, len(records), t0, ctypes.addressof(failed))
        if status > WARNING:
            component, name = self._start_meta[failed.value]
            member.instances[component].check(status, name, t0)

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
            if self._renewed:  # a renewed member's clock restarted
                times = self.t0 + (self.k - self._since[active]) * self.h
            else:
                times = self._times[:n]
                times.fill(t)
            status, failed = self._status[:n], self._failed[:n]
            count = fleet_function()(
                ctypes.addressof(self._ops),
                self._counts.ctypes.data,
                active.ctypes.data,
                len(active),
                times.ctypes.data,
                status.ctypes.data,
                failed.ctypes.data,
            )
            self.k += 1
            if count:
                errors = []
                for position in np.flatnonzero(status > WARNING):
                    index, t = int(active[position]), float(times[position])
                    component, name, at_arrival, offset = self._meta[int(failed[position])]
                    instance = self.members[index].instances[component]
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
        for member in self.members:
            member.close()
        self._step_arrays = []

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

    def prepare(self, parameters, label):
        """Every member's values at once: per component, causality and type an (N, k) array, checked."""
        self.matrices = {}
        for component in self.runtimes:
            for inputs in (False, True):
                for type_, vrs, rows in self._plan(component, inputs):
                    try:
                        matrix = np.array(
                            [[value if name is None else v[name] for _, _, name, value in rows] for v in parameters],
                            dtype=_TYPES[type_],
                        ).reshape(len(parameters), len(rows))
                    except KeyError as missing:
                        raise UserError(f"fleet parameter {missing.args[0]}: missing for a {label}") from None
                    if type_ == "Real":
                        bad = np.argwhere(~np.isfinite(matrix))
                        if bad.size:
                            i, j = bad[0]
                            raise UserError(
                                f"{label} {i}: {component}.{rows[j][1].name} = {matrix[i, j]} is not a finite number"
                            )
                    self.matrices[(component, inputs, type_)] = (
                        matrix,
                        matrix.ctypes.data,
                        matrix.strides[0],
                        vrs.ctypes.data,
                        len(vrs),
                    )

    def apply_row(self, instance, component, index, inputs, time):
        """Set member ``index``'s row of the values :meth:`prepare` made of ``component`` on ``instance``."""
        for type_, _, _ in self._plan(component, inputs):
            _, base, stride, vrs, n = self.matrices[(component, inputs, type_)]
            status = instance.f["fmi2Set" + type_](instance.c, vrs, n, base + index * stride)
            instance.check(status, "fmi2Set" + type_, time)

    def apply(self, instance, component, values, inputs, time):
        """Set the bindings, then ``values``, of ``component``'s parameters (or inputs) on ``instance``."""
        for type_, vrs, rows in self._plan(component, inputs):
            try:
                vals = [value if name is None else values[name] for _, _, name, value in rows]
            except KeyError as missing:
                raise UserError(f"fleet parameter {missing.args[0]}: missing for {instance.name}") from None
            array = np.array(vals, dtype=_TYPES[type_])
            if type_ == "Real":
                bad = np.flatnonzero(~np.isfinite(array))
                if bad.size:
                    raise UserError(f"{instance.name}.{rows[bad[0]][1].name} = {array[bad[0]]} is not a finite number")
            status = instance.f["fmi2Set" + type_](instance.c, vrs.ctypes.data, len(vrs), array.ctypes.data)
            instance.check(status, "fmi2Set" + type_, time)
