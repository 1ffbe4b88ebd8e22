"""rotorfmu's co-simulation master: fixed-step, Gauss-Seidel or Jacobi, over fmpy.

Communication points are t_k = t0 + k h (never accumulated). At each of them:

``gauss-seidel`` (default)
    the components are visited in the topological order of the connections that
    leave feedthrough outputs: each gets its inputs from the current outputs, then
    its outputs are read. (A state output, one without declared dependencies, that a
    component earlier in the order consumes is read right after its step instead; an
    algebraic loop would make that impossible and is refused when loading.) Then
    every component steps t_k -> t_k+1. A controller's command at t_k therefore sees
    the state at t_k.
``jacobi``
    all outputs are read after the step, then all inputs are set, then all
    components step: one step of delay per feedthrough connection. Initialisation
    follows libcosim's fixed-step algorithm exactly: in initialisation mode, N
    rounds (N = number of components) of set inputs / read outputs / transfer, then
    exitInitializationMode, read, transfer.

A component whose step size is m base steps (OSP ``StepSizeHint``) steps every m
communication points, and its connections transfer when both ends are due
(libcosim's decimation); one whose step is h/n does n doSteps per base step with its
inputs held.

Value references are batched: per component, per variable type, one set call for
its connected inputs and one get call, two only in Gauss-Seidel for a component
whose state outputs an earlier component needs and whose other outputs are read
at its visit.
"""

import math

import numpy as np

from ..errors import SimulationError, UserError
from .fmu import STATUS, FmuCallError, FmuInstance
from .results import Results
from .state import SystemState
from .system import SETTABLE, check_grid, check_settable, coerce, load_system

ALGORITHMS = ("gauss-seidel", "jacobi")
_DTYPE = {"Real": np.float64, "Integer": np.int32, "Boolean": np.int32}
_GET = {"Real": "fmi2GetReal", "Integer": "fmi2GetInteger", "Boolean": "fmi2GetBoolean"}
_SET = {"Real": "fmi2SetReal", "Integer": "fmi2SetInteger", "Boolean": "fmi2SetBoolean"}


class _Batch:
    """Value references of one type and a buffer for their values, for one FMI call."""

    def __init__(self, instance, type_, variables, setter=False):
        self.type = type_
        self.variables = list(variables)
        self.index = {v.name: i for i, v in enumerate(self.variables)}
        self.vr = np.array([v.valueReference for v in self.variables], dtype=np.uint32)
        self.values = np.zeros(len(self.variables), dtype=_DTYPE[type_])
        self.n = len(self.variables)
        self.vr_addr = self.vr.ctypes.data
        self.val_addr = self.values.ctypes.data
        self.function = instance.f[(_SET if setter else _GET)[type_]]
        self.name = (_SET if setter else _GET)[type_]


def _selector(indices):
    """A slice for a contiguous ascending run of indices, else an index array."""
    if indices and list(indices) == list(range(indices[0], indices[0] + len(indices))):
        return slice(indices[0], indices[0] + len(indices))
    return np.array(indices, dtype=np.intp)


class _Runtime:
    """The master's view of one component: instance, batches and transfers."""

    def __init__(self, info, instance):
        self.info = info
        self.name = info.name
        self.instance = instance
        self.c = None
        self.reads_a = []   # right after the step: all outputs in Jacobi, states needed early in Gauss-Seidel
        self.reads_b = []   # at the visit, after the inputs are set (Gauss-Seidel)
        self.inputs = []    # connected inputs
        self.transfers = []  # (dst values, dst selector, src values, src selector, factor, offset, every)
        self.decimation = info.decimation
        self.substeps = info.substeps
        self.do_step = instance.f["fmi2DoStep"]

    def batches(self):
        return self.reads_a + self.reads_b + self.inputs


def _by_type(variables):
    groups = {}
    for v in variables:
        groups.setdefault(v.type, []).append(v)
    return [(t, groups[t]) for t in ("Real", "Integer", "Boolean") if t in groups]


class Master:
    """Runs a :class:`~rotorfmu.cosim.system.System` (or the system file at a path).

    Parameters
    ----------
    system : System or path-like
        A loaded system, or an ``.ssd``/``.ssp`` path passed to :func:`load_system`.
    algorithm : {"gauss-seidel", "jacobi"}
    parameters : dict, optional
        ``{"component.variable": value}`` applied after the SSP bindings; values may be
        numbers or text (as from the command line).
    seed : int, optional
        Sets the Integer parameter ``seed`` of every component that has one.
    record : list of str, optional
        ``"component.variable"`` names to record; default every output.
    logging_on : bool
        Ask the FMUs to log (their messages name what failed).
    instance_prefix : str
        Prefix for the FMU instance names (the component names by default).
    **load_options
        Passed to :func:`load_system` when ``system`` is a path.

    Examples
    --------
    >>> with Master("ssp/quadrotor.ssd", algorithm="jacobi") as m:   # doctest: +SKIP
    ...     results = m.run(2.0)
    >>> results["vehicle.x[3]"][-1]                                     # doctest: +SKIP
    """

    def __init__(self, system, *, algorithm="gauss-seidel", parameters=None, seed=None, record=None,
                 logging_on=True, instance_prefix="", **load_options):
        if algorithm not in ALGORITHMS:
            raise UserError(f"unknown algorithm {algorithm!r}; choose one of {', '.join(ALGORITHMS)}")
        if not hasattr(system, "components"):
            system = load_system(system, **load_options)
        self.system = system
        self.algorithm = algorithm
        self.t0, self.h = system.start_time, system.step_size
        self.k = 0
        self.initialized = False
        self._states = []
        self._values = self._collect_values(parameters or {}, seed)
        self._record_names = self._record_list(record)
        self._runtimes = []
        for info in system.components:
            instance = FmuInstance(instance_prefix + info.name, info.folder, info.model_description, logging_on)
            self._runtimes.append(_Runtime(info, instance))
        self._by_name = {rt.name: rt for rt in self._runtimes}
        self._single_rate = all(rt.decimation == 1 and rt.substeps == 1 for rt in self._runtimes)
        self._plan_steps = None
        self._ordered = [self._by_name[name] for name in system.order]
        self._plan()
        self._rows = 0
        self._capacity = 0
        self._raw = np.empty((0, self._raw_width))
        self._times = np.empty(0)

    # ------------------------------------------------------------ set-up

    def _collect_values(self, parameters, seed):
        values = {info.name: list(info.values) for info in self.system.components}
        if seed is not None:
            if isinstance(seed, bool) or not float(seed).is_integer():
                raise UserError(f"--seed {seed!r}: not an integer")
            seed = int(seed)
            for info in self.system.components:
                v = info.variables.get("seed")
                if v is not None and v.type == "Integer" and v.causality == "parameter":
                    values[info.name].append((v, seed, "--seed"))
        for key, value in parameters.items():
            where = f"--set {key}"
            name, dot, variable_name = key.partition(".")
            if not dot or not variable_name:
                raise UserError(f"{where}: expected COMPONENT.VARIABLE=VALUE")
            info = self.system.component(name)
            variable = info.variable(variable_name, where)
            check_settable(info, variable, where)
            values[info.name].append((variable, coerce(variable, value, where), where))
        return values

    def _record_list(self, record):
        if record is None:
            return [(info.name, v) for info in self.system.components for v in info.model_description.modelVariables
                    if v.causality == "output" and v.type in _DTYPE]
        result = []
        for key in record:
            name, _, variable_name = key.partition(".")
            info = self.system.component(name)
            variable = info.variable(variable_name, f"record {key}")
            if variable.type not in _DTYPE:
                raise UserError(f"record {key}: {variable.type} variables cannot be recorded")
            result.append((info.name, variable))
        return result

    def _plan(self):
        jacobi = self.algorithm == "jacobi"
        sources = {}
        for link in self.system.links:
            sources.setdefault(link.source.name, {})[link.output.name] = link.output
        recorded = {}
        for name, v in self._record_names:
            recorded.setdefault(name, {})[v.name] = v
        # Gauss-Seidel reads an output at its component's visit, after the inputs are set,
        # unless a component visited no later needs it first: such (state) outputs are
        # read right after the step.
        position = {name: i for i, name in enumerate(self.system.order)}
        early = {(link.source.name, link.output.name) for link in self.system.links
                 if position[link.target.name] <= position[link.source.name]}
        for rt in self._runtimes:
            info = rt.info
            wanted = {**sources.get(rt.name, {}), **recorded.get(rt.name, {})}
            ordered = [v for v in info.model_description.modelVariables if v.name in wanted]
            state, late = [], []
            for v in ordered:
                (state if jacobi or (rt.name, v.name) in early else late).append(v)
            rt.reads_a = [_Batch(rt.instance, t, vs) for t, vs in _by_type(state)]
            rt.reads_b = [_Batch(rt.instance, t, vs) for t, vs in _by_type(late)]
            connected = [link.input for link in self.system.links if link.target is info]
            connected = [v for v in info.model_description.modelVariables if v in connected]
            rt.inputs = [_Batch(rt.instance, t, vs, setter=True) for t, vs in _by_type(connected)]
        # Real outputs are read straight into one vector, so recording a point is one copy.
        real = [b for rt in self._runtimes for b in rt.reads_a + rt.reads_b if b.type == "Real"]
        self._current = np.zeros(sum(b.n for b in real))
        offset = 0
        for b in real:
            b.values = self._current[offset:offset + b.n]
            b.val_addr = b.values.ctypes.data
            b.column = offset
            offset += b.n
        where_read = {}
        for rt in self._runtimes:
            for batch in rt.reads_a + rt.reads_b:
                for name, i in batch.index.items():
                    where_read[(rt.name, name)] = (batch, i)
        for rt in self._runtimes:
            pairs = {}
            for link in self.system.links:
                if link.target is not rt.info:
                    continue
                src_batch, si = where_read[(link.source.name, link.output.name)]
                dst_batch = next(b for b in rt.inputs if link.input.name in b.index)
                every = math.lcm(self._by_name[link.source.name].decimation, rt.decimation)
                key = (id(dst_batch), id(src_batch), every)
                entry = pairs.setdefault(key, [dst_batch, src_batch, every, [], [], [], []])
                entry[3].append(dst_batch.index[link.input.name])
                entry[4].append(si)
                entry[5].append(link.factor)
                entry[6].append(link.offset)
            for dst_batch, src_batch, every, di, si, factors, offsets in pairs.values():
                order = np.argsort(di, kind="stable")
                di, si = [di[i] for i in order], [si[i] for i in order]
                factors, offsets = [factors[i] for i in order], [offsets[i] for i in order]
                plain = all(f == 1.0 for f in factors) and all(o == 0.0 for o in offsets)
                rt.transfers.append((dst_batch.values, _selector(di), src_batch.values, _selector(si),
                                     None if plain else np.array(factors), None if plain else np.array(offsets), every))
        # raw record columns: every read batch of every component, in order
        self._raw_slices = []  # the non-Real batches, copied one by one after the Real vector
        columns = {}
        self._real_width = width = len(self._current)
        for rt in self._runtimes:
            for batch in rt.reads_a + rt.reads_b:
                if batch.type == "Real":
                    start = batch.column
                else:
                    start = width
                    self._raw_slices.append((batch, slice(width, width + batch.n)))
                    width += batch.n
                for name, i in batch.index.items():
                    columns[(rt.name, name)] = start + i
        self._raw_width = width
        self._columns = np.array([columns[(name, v.name)] for name, v in self._record_names], dtype=np.intp)
        self._names = [f"{name}.{v.name}" for name, v in self._record_names]
        self._types = [v.type for _, v in self._record_names]

    # ------------------------------------------------------------ failures

    def _fail(self, rt, function, status, time):
        rt.instance.check(status, function, time)

    def _simulation_error(self, error):
        at = f" at t = {error.time:.10g} s" if error.time is not None else ""
        log = f": {error.log}" if error.log else ""
        message = f"component {error.component!r} failed{at} ({error.function} returned {STATUS[error.status]}){log}"
        return SimulationError(message, self.results())

    # ------------------------------------------------------------ initialisation

    def _set_values(self, rt, inputs):
        by_type = {}
        for variable, value, _ in self._values[rt.name]:
            if (variable.causality == "input") == inputs:
                by_type.setdefault(variable.type, {})[variable.valueReference] = value
        inst = rt.instance
        for t, entries in by_type.items():
            vrs = np.array(list(entries), dtype=np.uint32)
            if t == "String":
                import ctypes

                texts = (ctypes.c_char_p * len(entries))(*[str(v).encode() for v in entries.values()])
                status = inst.f["fmi2SetString"](rt.c, vrs.ctypes.data, len(vrs), ctypes.addressof(texts))
                name = "fmi2SetString"
            else:
                values = np.array([float(v) if t == "Real" else int(v) for v in entries.values()], dtype=_DTYPE[t])
                status = inst.f[_SET[t]](rt.c, vrs.ctypes.data, len(vrs), values.ctypes.data)
                name = _SET[t]
            self._fail(rt, name, status, self.t0)

    def _read(self, rt, batches, time):
        c = rt.c
        for b in batches:
            status = b.function(c, b.vr_addr, b.n, b.val_addr)
            if status > 1:
                self._fail(rt, b.name, status, time)

    def _pull(self, rt, k):
        for dst, dsel, src, ssel, factor, offset, every in rt.transfers:
            if k % every == 0:
                if factor is None:
                    dst[dsel] = src[ssel]
                else:
                    dst[dsel] = src[ssel] * factor + offset

    def _push(self, rt, time):
        c = rt.c
        for b in rt.inputs:
            status = b.function(c, b.vr_addr, b.n, b.val_addr)
            if status > 1:
                self._fail(rt, b.name, status, time)

    def initialize(self):
        """Instantiate, apply the parameter values and initialise every component.

        Raises
        ------
        UserError
            If a component refuses its parameters (the FMU's message is included).
        """
        if self.initialized:
            return
        try:
            for rt in self._runtimes:
                rt.instance.instantiate()
                rt.c = rt.instance.c
                self._set_values(rt, inputs=False)
                rt.instance.setup_experiment(self.t0, None)
                self._set_values(rt, inputs=True)
            if self.algorithm == "jacobi":
                for _ in range(len(self._runtimes)):
                    for rt in self._runtimes:
                        self._read(rt, rt.reads_a, self.t0)
                    for rt in self._runtimes:
                        self._pull(rt, 0)
                        self._push(rt, self.t0)
                for rt in self._runtimes:
                    rt.instance.exit_initialization_mode(self.t0)
                for rt in self._runtimes:
                    self._read(rt, rt.reads_a, self.t0)
            else:
                for rt in self._runtimes:
                    self._read(rt, rt.reads_a, self.t0)
                for rt in self._ordered:
                    self._pull(rt, 0)
                    self._push(rt, self.t0)
                    self._read(rt, rt.reads_b, self.t0)
                for rt in self._runtimes:
                    rt.instance.exit_initialization_mode(self.t0)
                self._communicate_gs(0)
        except FmuCallError as error:
            self.close()
            raise UserError(f"component {error.component!r} failed to initialise "
                            f"({error.function} returned {STATUS[error.status]})"
                            + (f": {error.log}" if error.log else "")) from None
        self.k = 0
        self.initialized = True
        self._rows = 0
        self._record(0)
        if self.algorithm == "jacobi":
            for rt in self._runtimes:
                self._pull(rt, 0)

    # ------------------------------------------------------------ stepping

    def _communicate_gs(self, k):
        time = self.t0 + k * self.h
        for rt in self._runtimes:
            if k % rt.decimation == 0 and rt.reads_a:
                self._read(rt, rt.reads_a, time)
        for rt in self._ordered:
            if k % rt.decimation == 0:
                self._pull(rt, k)
                self._push(rt, time)
                if rt.reads_b:
                    self._read(rt, rt.reads_b, time)

    def _do_steps(self, k):
        time = self.t0 + k * self.h
        for rt in self._runtimes:
            m = rt.decimation
            if k % m:
                continue
            if self.algorithm == "jacobi":
                self._push(rt, time)
            n = rt.substeps
            if n == 1:
                status = rt.do_step(rt.c, time, self.h * m, 1)
                if status > 1:
                    self._fail(rt, "fmi2DoStep", status, time)
            else:
                h = self.h / n
                for j in range(n):
                    t = time + j * h
                    status = rt.do_step(rt.c, t, h, 1)
                    if status > 1:
                        self._fail(rt, "fmi2DoStep", status, t)

    def _record(self, k):
        if self._rows >= self._capacity:
            self._grow(self._rows + 1)
        row = self._raw[self._rows]
        row[:self._real_width] = self._current
        for batch, columns in self._raw_slices:
            row[columns] = batch.values
        self._times[self._rows] = self.t0 + k * self.h
        self._rows += 1

    def _grow(self, needed):
        remaining = max(0, round((self.system.stop_time - self.t0) / self.h) - self.k) + 1
        capacity = max(needed, self._rows + remaining, 2 * self._capacity, 16)
        raw = np.empty((capacity, self._raw_width))
        raw[:self._rows] = self._raw[:self._rows]
        times = np.empty(capacity)
        times[:self._rows] = self._times[:self._rows]
        self._raw, self._times, self._capacity = raw, times, capacity

    def step(self, n=1, until=None):
        """Advance ``n`` communication steps, recording each point.

        Parameters
        ----------
        n : int
            Number of steps.
        until : callable, optional
            ``until(k, values)`` is called after each new point t_k is recorded, with
            ``values`` the recorded values at t_k in :attr:`names` order; a true result
            ends the stepping there (t_k stays recorded).

        Returns
        -------
        bool
            True if ``until`` ended the stepping early.

        Raises
        ------
        SimulationError
            If an FMU fails; its ``results`` hold the points up to the last good one.
        """
        if not self.initialized:
            self.initialize()
        jacobi = self.algorithm == "jacobi"
        try:
            if self._single_rate:
                return (self._step_jacobi if jacobi else self._step_gauss_seidel)(n, until)
            for _ in range(n):
                k = self.k
                self._do_steps(k)
                k += 1
                if jacobi:
                    time = self.t0 + k * self.h
                    for rt in self._runtimes:
                        if k % rt.decimation == 0:
                            self._read(rt, rt.reads_a, time)
                else:
                    self._communicate_gs(k)
                self.k = k
                self._record(k)
                if jacobi:
                    for rt in self._runtimes:
                        self._pull(rt, k)
                if until is not None and until(k, self._raw[self._rows - 1, self._columns]):
                    return True
        except FmuCallError as error:
            raise self._simulation_error(error) from None
        return False

    # Single-rate fast paths: the same calls as above, without the per-component
    # method calls and decimation tests (they are most of the master's overhead).

    def _fast_plan(self):
        def calls(rt, batches):
            return [(b.function, b.vr_addr, b.n, b.val_addr, b.name) for b in batches]

        def pulls(rt):
            return [t[:6] for t in rt.transfers]

        self._plan_steps = [(rt.c, rt.do_step, calls(rt, rt.inputs), rt) for rt in self._runtimes]
        self._plan_reads = [(rt.c, calls(rt, rt.reads_a), rt) for rt in self._runtimes if rt.reads_a]
        self._plan_visits = [(rt.c, pulls(rt), calls(rt, rt.inputs), calls(rt, rt.reads_b), rt) for rt in self._ordered]
        self._plan_pulls = [p for rt in self._runtimes for p in pulls(rt)]

    def _step_jacobi(self, n, until):
        if self._plan_steps is None:
            self._fast_plan()
        t0, h, fail = self.t0, self.h, self._fail
        steps, reads, transfers = self._plan_steps, self._plan_reads, self._plan_pulls
        for _ in range(n):
            k = self.k
            t = t0 + k * h
            for c, do_step, pushes, rt in steps:
                for f, vr, m, values, name in pushes:
                    status = f(c, vr, m, values)
                    if status > 1:
                        fail(rt, name, status, t)
                status = do_step(c, t, h, 1)
                if status > 1:
                    fail(rt, "fmi2DoStep", status, t)
            k += 1
            t = t0 + k * h
            for c, batch_calls, rt in reads:
                for f, vr, m, values, name in batch_calls:
                    status = f(c, vr, m, values)
                    if status > 1:
                        fail(rt, name, status, t)
            self.k = k
            self._record(k)
            for dst, dsel, src, ssel, factor, offset in transfers:
                if factor is None:
                    dst[dsel] = src[ssel]
                else:
                    dst[dsel] = src[ssel] * factor + offset
            if until is not None and until(k, self._raw[self._rows - 1, self._columns]):
                return True
        return False

    def _step_gauss_seidel(self, n, until):
        if self._plan_steps is None:
            self._fast_plan()
        t0, h, fail = self.t0, self.h, self._fail
        steps, reads, visits = self._plan_steps, self._plan_reads, self._plan_visits
        for _ in range(n):
            k = self.k
            t = t0 + k * h
            for c, do_step, _, rt in steps:
                status = do_step(c, t, h, 1)
                if status > 1:
                    fail(rt, "fmi2DoStep", status, t)
            k += 1
            t = t0 + k * h
            for c, batch_calls, rt in reads:
                for f, vr, m, values, name in batch_calls:
                    status = f(c, vr, m, values)
                    if status > 1:
                        fail(rt, name, status, t)
            for c, transfers, pushes, late, rt in visits:
                for dst, dsel, src, ssel, factor, offset in transfers:
                    if factor is None:
                        dst[dsel] = src[ssel]
                    else:
                        dst[dsel] = src[ssel] * factor + offset
                for f, vr, m, values, name in pushes:
                    status = f(c, vr, m, values)
                    if status > 1:
                        fail(rt, name, status, t)
                for f, vr, m, values, name in late:
                    status = f(c, vr, m, values)
                    if status > 1:
                        fail(rt, name, status, t)
            self.k = k
            self._record(k)
            if until is not None and until(k, self._raw[self._rows - 1, self._columns]):
                return True
        return False

    def run(self, stop_time=None, until=None):
        """Run to ``stop_time`` (default: the system's) and return the :class:`Results`.

        ``until(k, values)``, if given, is asked first at the current point and then as
        in :meth:`step`; the run ends at the first point where it is true.
        """
        stop = self.system.stop_time if stop_time is None else float(stop_time)
        n = check_grid(self.t0, stop, self.h, "stop time")
        if not self.initialized:
            self.initialize()
        if until is not None and self._rows and until(self.k, self._raw[self._rows - 1, self._columns]):
            return self.results()
        if n > self.k:
            if self._capacity < n + 1:
                self._grow(n + 1)
            self.step(n - self.k, until)
        return self.results()

    @property
    def names(self):
        """The recorded ``component.variable`` names, in the order of the result columns."""
        return list(self._names)

    @property
    def time(self):
        """The current communication point t_k."""
        return self.t0 + self.k * self.h

    def results(self):
        """The points recorded so far as :class:`Results`."""
        raw = self._raw[:self._rows]
        return Results(self._times[:self._rows].copy(), self._names, raw[:, self._columns], self._types, self.algorithm)

    # ------------------------------------------------------------ direct access

    def _lookup(self, key):
        name, _, variable_name = key.partition(".")
        rt = self._by_name.get(name)
        if rt is None:
            raise UserError(f"no component {name!r}")
        return rt, rt.info.variable(variable_name, key)

    def get(self, key):
        """The current value of ``"component.variable"``, read from the FMU."""
        rt, v = self._lookup(key)
        batch = _Batch(rt.instance, v.type, [v])
        self._read(rt, [batch], self.time)
        value = batch.values[0]
        return float(value) if v.type == "Real" else bool(value) if v.type == "Boolean" else int(value)

    def set(self, key, value):
        """Set ``"component.variable"`` now (an input or tunable parameter; connected inputs are overwritten at the next visit)."""
        rt, v = self._lookup(key)
        if v.causality not in SETTABLE:
            raise UserError(f"{key} is a {v.causality}, not an input or parameter")
        batch = _Batch(rt.instance, v.type, [v], setter=True)
        batch.values[0] = coerce(v, value, key)
        for b in rt.inputs:
            if v.name in b.index:
                b.values[b.index[v.name]] = batch.values[0]
        status = batch.function(rt.c, batch.vr_addr, 1, batch.val_addr)
        self._fail(rt, batch.name, status, self.time)

    # ------------------------------------------------------------ system state

    def save_state(self):
        """A :class:`SystemState` of every component and of the master at t_k."""
        if not self.initialized:
            self.initialize()
        state = SystemState(self.k, rows=self._rows)
        for rt in self._runtimes:
            if not rt.info.model_description.coSimulation.canGetAndSetFMUstate:
                raise UserError(f"component {rt.name!r}: {rt.info.fmu.name} cannot get and set its FMU state")
            state.fmu_states[rt.name] = rt.instance.get_state()
            state.buffers.extend(b.values.copy() for b in rt.batches())
        self._states.append(state)
        return state

    def restore_state(self, state):
        """Return to ``state``: FMU states, buffers, the step index; later recorded points are dropped."""
        if state.freed:
            raise ValueError("this system state has been freed")
        buffers = iter(state.buffers)
        for rt in self._runtimes:
            rt.instance.set_state(state.fmu_states[rt.name])
            for b in rt.batches():
                b.values[:] = next(buffers)
        self.k = state.step
        self._rows = state.rows

    def free_state(self, state):
        """Release the FMU states held by ``state``."""
        if state.freed:
            return
        for rt in self._runtimes:
            if rt.instance.component is not None and not rt.instance.fatal:
                rt.instance.free_state(state.fmu_states[rt.name])
        state.freed = True
        if state in self._states:
            self._states.remove(state)

    # ------------------------------------------------------------ teardown

    def close(self):
        """Free every state and FMU instance (terminate first where the FMU is still healthy)."""
        for state in list(self._states):
            try:
                self.free_state(state)
            except FmuCallError:
                state.freed = True
        self._states.clear()
        for rt in self._runtimes:
            rt.instance.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def simulate(system, *, stop_time=None, step_size=None, algorithm="gauss-seidel", parameters=None, seed=None,
             record=None, fmus=None, resolve_fmu=None, logging_on=True):
    """Load ``system`` (path or :class:`System`), run it and return the :class:`Results`.

    Parameters are those of :func:`load_system` and :class:`Master`.

    Raises
    ------
    UserError
        Bad input, refused before the run.
    SimulationError
        An FMU failed mid-run; ``error.results`` holds the points up to the last good one.
    """
    if not hasattr(system, "components"):
        system = load_system(system, step_size=step_size, stop_time=stop_time, fmus=fmus, resolve_fmu=resolve_fmu)
    with Master(system, algorithm=algorithm, parameters=parameters, seed=seed, record=record,
                logging_on=logging_on) as master:
        return master.run(stop_time)
