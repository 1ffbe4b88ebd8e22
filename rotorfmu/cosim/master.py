"""rotorfmu's co-simulation master: fixed-step, Gauss-Seidel or Jacobi, on FMI 2.0 Co-Simulation FMUs.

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

The calls of a step are compiled once, when the components are instantiated
(:mod:`.schedule`), into one program per phase in the order they run
(:func:`.sweep.program`, the one place that orders either algorithm); one stepping loop
runs it, for both algorithms and both sweeps. A component can be an in-process Python
object in place of its FMU (``components=``, see :mod:`.inprocess`): the same program
drives it. Rows are handed to recorders in chunks as they are produced
(:mod:`.results`); a non-finite output stops the run, naming the component, the
variable and the time; SIGINT and SIGTERM stop it at the current point
(:mod:`.interrupts`).

The FMUs are loaded by :mod:`.fmu` itself (fmpy reads their descriptions): each
library is bound once per process and shared by every instance and run, so a
``Master`` costs about a millisecond to make. :meth:`Master.accessor` gets or sets many
variables with one call per component and type. The program of each step runs in C,
one foreign call per step (:mod:`.sweep`), where a C compiler is found and every
component is an FMU; else in Python (:func:`.sweep.run_python`), the same operations.
"""

import math
from typing import NamedTuple

import numpy as np

from ..errors import SimulationError, UserError
from .access import Accessor
from .fmu import DTYPE, WARNING, FmuCallError, FmuInstance
from .inprocess_instance import InProcessInstance
from .interrupts import Interrupted, SignalGuard
from .recording import recorded_outputs
from .results import MemoryRecorder, Results
from .schedule import Transfer, compile_schedule
from .state import SystemState
from .sweep import PythonPhase, arrival, compile_phases, departure, python_phases, run_python, sweep_function
from .system import SETTABLE, check_grid, check_settable, coerce, load_system

ALGORITHMS = ("gauss-seidel", "jacobi")
SWEEPS = ("auto", "c", "python")
CHUNK = 256  # rows handed to the recorders at a time
_GET = {t: "fmi2Get" + t for t in DTYPE}
_SET = {t: "fmi2Set" + t for t in DTYPE}


class SweepPlan(NamedTuple):
    """A master's step as :meth:`Master.sweep_plan` hands it to :mod:`.fleet`."""

    phases: object
    start: object
    current: object
    columns: object
    runtimes: list
    values: dict


class _Batch:
    """Value references of one type of one component, and a buffer for their values."""

    def __init__(self, type_, variables, setter=False):
        self.type = type_
        self.variables = list(variables)
        self.index = {v.name: i for i, v in enumerate(self.variables)}
        self.vr = np.array([v.valueReference for v in self.variables], dtype=np.uint32)
        self.values = np.zeros(len(self.variables), dtype=DTYPE[type_])
        self.n = len(self.variables)
        self.name = (_SET if setter else _GET)[type_]


class _Link:
    """A transfer and how often it happens (when both ends are due)."""

    def __init__(self, transfer, every):
        self.transfer, self.every = transfer, every


def _selector(indices):
    """A slice for a contiguous ascending run of indices, else an index array."""
    if indices and list(indices) == list(range(indices[0], indices[0] + len(indices))):
        return slice(indices[0], indices[0] + len(indices))
    return np.array(indices, dtype=np.intp)


class _Runtime:
    """The master's view of one component: its instance, batches and transfers."""

    def __init__(self, info, instance):
        self.info = info
        self.name = info.name
        self.instance = instance
        self.reads_a = []  # right after the step: all outputs in Jacobi, states needed early in Gauss-Seidel
        self.reads_b = []  # at the visit, after the inputs are set (Gauss-Seidel)
        self.inputs = []  # connected inputs
        self.transfers = []  # _Link into this component's inputs
        self.decimation = info.decimation
        self.substeps = info.substeps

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
        numbers or text (as from the command line). A connected input is refused (its
        value comes from the connection).
    seed : int, optional
        Sets the Integer parameter ``seed`` of every component that has one.
    record : list of str, optional
        ``"component.variable"`` names to record; default every output.
    components : dict, optional
        ``{component name: object}``: in-process components
        (:class:`~rotorfmu.cosim.inprocess.InProcessComponent` or any object with its
        hooks) run in place of those components' FMUs, with the FMUs' ports and wiring.
        The master calls their ``close`` when it closes.
    max_points : int, optional
        Keep at most about this many rows in memory (evenly thinned, the last one
        always kept): memory stays bounded however long the run. Default: every row.
    writers : list, optional
        Recorders that also receive every row as it is produced, in chunks
        (``write(times, values)``, e.g. :class:`~rotorfmu.cosim.results.CsvWriter`).
    check_finite : bool
        Stop the run when a Real output the master reads is NaN or infinite.
    logging_on : bool
        Ask the FMUs to log (their messages name what failed).
    instance_prefix : str
        Prefix for the FMU instance names (the component names by default).
    sweep : {"auto", "c", "python"}
        Who runs the calls and transfers of each step: ``"c"`` one foreign call per step
        (:mod:`.sweep`, compiled once with ``cc``), ``"python"`` the master's own loop,
        ``"auto"`` C when it can (a C compiler, every component an FMU). Same results.
    **load_options
        Passed to :func:`load_system` when ``system`` is a path.

    Examples
    --------
    >>> with Master("ssp/quadrotor.ssd", algorithm="jacobi") as m:   # doctest: +SKIP
    ...     results = m.run(2.0)
    >>> results["vehicle.x[3]"][-1]                                     # doctest: +SKIP
    """

    def __init__(
        self,
        system,
        *,
        algorithm="gauss-seidel",
        parameters=None,
        seed=None,
        record=None,
        components=None,
        max_points=None,
        writers=(),
        check_finite=True,
        logging_on=True,
        instance_prefix="",
        sweep="auto",
        **load_options,
    ):
        if algorithm not in ALGORITHMS:
            raise UserError(f"unknown algorithm {algorithm!r}; choose one of {', '.join(ALGORITHMS)}")
        if sweep not in SWEEPS:
            raise UserError(f"sweep = {sweep!r}: choose one of {', '.join(SWEEPS)}")
        self.sweep = sweep
        self._swept = None
        if not hasattr(system, "components"):
            system = load_system(system, **load_options)
        if not system.components:
            raise UserError(f"{system.path}: the system has no components")
        self.system = system
        self.algorithm = algorithm
        self.t0, self.h = system.start_time, system.step_size
        self.k = 0
        self.initialized = False
        self.check_finite = check_finite
        self._states = []
        self._accessors = {}
        self._values = self._collect_values(parameters or {}, seed)
        self._record_names = self._record_list(record)
        components = dict(components or {})
        for name in components:
            system.component(name)  # a UserError for an unknown name
        self._runtimes = []
        try:
            for info in system.components:
                if info.name in components:
                    instance = InProcessInstance(info.name, components[info.name], info.model_description)
                else:
                    instance = FmuInstance(instance_prefix + info.name, info.folder, info.model_description, logging_on)
                self._runtimes.append(_Runtime(info, instance))
        except BaseException:
            self.close()
            raise
        self._by_name = {rt.name: rt for rt in self._runtimes}
        self._ordered = [self._by_name[name] for name in system.order]
        self._schedule = None
        self._guard = SignalGuard()
        self._plan()
        self._memory = MemoryRecorder(len(self._names), max_points)
        self._writers = list(writers)
        self._chunk = np.empty((CHUNK, self._raw_width))
        self._chunk_time = np.empty(CHUNK)
        self._fill = 0
        self._verified = 0  # rows of the chunk checked for non-finite values
        self._rows = 0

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
                    values[info.name].append((v, coerce(v, seed, "--seed"), "--seed"))
        fed = {(link.target.name, link.input.name): link for link in self.system.links}
        for key, value in parameters.items():
            where = f"--set {key}"
            name, dot, variable_name = key.partition(".")
            if not dot or not variable_name:
                raise UserError(f"{where}: expected COMPONENT.VARIABLE=VALUE")
            info = self.system.component(name)
            variable = info.variable(variable_name, where)
            check_settable(info, variable, where)
            link = fed.get((info.name, variable.name))
            if link is not None:
                raise UserError(
                    f"{where}: the input is connected ({link}), the connection would overwrite "
                    f"it; set the source {link.source.name}.{link.output.name}'s parameters instead"
                )
            values[info.name].append((variable, coerce(variable, value, where), where))
        return values

    def _record_list(self, record):
        if record is None:
            return [
                (info.name, v)
                for info in self.system.components
                for v in info.model_description.modelVariables
                if v.causality == "output" and v.type in DTYPE
            ]
        result = []
        for key in record:
            name, _, variable_name = key.partition(".")
            info = self.system.component(name)
            variable = info.variable(variable_name, f"record {key}")
            if variable.type not in DTYPE:
                raise UserError(f"record {key}: {variable.type} variables cannot be recorded")
            result.append((info.name, variable))
        return result

    def _plan(self):
        """Batches, buffers, transfers and record columns (the schedule is compiled at instantiation)."""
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
        early = {
            (link.source.name, link.output.name)
            for link in self.system.links
            if position[link.target.name] <= position[link.source.name]
        }
        for rt in self._runtimes:
            info = rt.info
            wanted = {**sources.get(rt.name, {}), **recorded.get(rt.name, {})}
            ordered = [v for v in info.model_description.modelVariables if v.name in wanted]
            state, late = [], []
            for v in ordered:
                (state if jacobi or (rt.name, v.name) in early else late).append(v)
            rt.reads_a = [_Batch(t, vs) for t, vs in _by_type(state)]
            rt.reads_b = [_Batch(t, vs) for t, vs in _by_type(late)]
            connected = [link.input for link in self.system.links if link.target is info]
            connected = [v for v in info.model_description.modelVariables if v in connected]
            rt.inputs = [_Batch(t, vs, setter=True) for t, vs in _by_type(connected)]
        # Real outputs are read straight into one vector, so recording a point is one copy.
        real = [(rt, b) for rt in self._runtimes for b in rt.reads_a + rt.reads_b if b.type == "Real"]
        self._current = np.zeros(sum(b.n for _, b in real))
        # per entry of _current: (when it is read in a step, component, variable): the first
        # non-finite value read is the likeliest source of the others
        self._owner = []
        offset = 0
        runtime_rank = {rt.name: i for i, rt in enumerate(self._runtimes)}
        visit_rank = {name: i for i, name in enumerate(self.system.order)}
        for rt, b in real:
            b.values = self._current[offset : offset + b.n]
            b.column = offset
            offset += b.n
            when = (0, runtime_rank[rt.name]) if any(b is a for a in rt.reads_a) else (1, visit_rank[rt.name])
            self._owner += [(when, rt.name, v.name) for v in b.variables]
        where_read = {}
        for rt in self._runtimes:
            for batch in rt.reads_a + rt.reads_b:
                for name, i in batch.index.items():
                    where_read[(rt.name, name)] = (batch, i)
        for rt in self._runtimes:
            groups = {}
            for link in self.system.links:
                if link.target is not rt.info:
                    continue
                src_batch, si = where_read[(link.source.name, link.output.name)]
                dst_batch = next(b for b in rt.inputs if link.input.name in b.index)
                every = math.lcm(self._by_name[link.source.name].decimation, rt.decimation)
                group = groups.setdefault((id(dst_batch), id(src_batch), every), (dst_batch, src_batch, every, []))
                group[3].append((dst_batch.index[link.input.name], si, link.factor, link.offset))
            for dst_batch, src_batch, every, entries in groups.values():
                entries.sort(key=lambda e: e[0])
                di, si, factors, offsets = (list(column) for column in zip(*entries))
                plain = all(f == 1.0 for f in factors) and all(o == 0.0 for o in offsets)
                transfer = Transfer(
                    dst_batch.values,
                    _selector(di),
                    src_batch.values,
                    _selector(si),
                    None if plain else np.array(factors),
                    None if plain else np.array(offsets),
                )
                rt.transfers.append(_Link(transfer, every))
        # raw record columns: the Real vector, then every non-Real read batch
        self._raw_slices = []
        columns = {}
        self._real_width = width = len(self._current)
        for rt in self._runtimes:
            for batch in rt.reads_a + rt.reads_b:
                if batch.type == "Real":
                    start = batch.column
                else:
                    start = width
                    self._raw_slices.append((batch.values, slice(width, width + batch.n)))
                    width += batch.n
                for name, i in batch.index.items():
                    columns[(rt.name, name)] = start + i
        self._raw_width = width
        self._columns = np.array([columns[(name, v.name)] for name, v in self._record_names], dtype=np.intp)
        self._names = [f"{name}.{v.name}" for name, v in self._record_names]
        self._types = [v.type for _, v in self._record_names]

    # ------------------------------------------------------------ failures

    def _simulation_error(self, error):
        at = f" at t = {error.time:.10g} s" if error.time is not None else ""
        log = f": {error.log}" if error.log else ""
        return SimulationError(f"component {error.component!r} failed{at} ({error.reason}){log}", self.results())

    def _verify(self, last=True):
        """Raise for the first row of the chunk not yet verified whose Real outputs are not all finite.

        The rows after it are dropped: the results end at the first non-finite point.
        Checked a chunk at a time (one vectorised test) rather than at every point;
        ``last=False`` leaves the latest row out (``until`` ended the run on it: its
        verdict on that row stands, as RotorPy's exit checks do on a NaN).
        """
        start, end = self._verified, self._fill - (0 if last else 1)
        if not self.check_finite or end <= start:
            self._verified = self._fill
            return
        finite = np.isfinite(self._chunk[start:end, : self._real_width])
        if finite.all():
            self._verified = self._fill
            return
        bad = start + int(np.flatnonzero(~finite.all(axis=1))[0])
        self._rows -= self._fill - (bad + 1)
        self._fill = self._verified = bad + 1
        row = self._chunk[bad, : self._real_width]
        first = min(np.flatnonzero(~np.isfinite(row)), key=self._owner.__getitem__)
        _, component, variable = self._owner[first]
        value, time = row[first], self._chunk_time[bad]
        raise SimulationError(
            f"component {component!r} output {variable} is {value} at t = {time:.10g} s (non-finite)",
            self.results(f"{component}.{variable} non-finite at t = {time:.10g} s"),
        )

    def _interrupted(self):
        return Interrupted(self._guard.received, self.time, self.results(f"interrupted at t = {self.time:.10g} s"))

    # ------------------------------------------------------------ initialisation

    def _set_values(self, rt, inputs):
        by_type = {}
        for variable, value, _ in self._values[rt.name]:
            if (variable.causality == "input") == inputs:
                by_type.setdefault(variable.type, {})[variable.valueReference] = value
        for t, entries in by_type.items():
            rt.instance.set(t, list(entries), list(entries.values()), self.t0)

    def _at_start(self, phase):
        """Run calls at t0 (:func:`.sweep.run_python`); raise :class:`FmuCallError` for a failing one."""
        status = run_python(phase, self.t0)
        if status > WARNING:
            instance, name, _, _ = phase.meta[phase.failed]
            instance.check(status, name, self.t0)

    def _failure(self, phase, status, k):
        """Raise :class:`FmuCallError` for the operation of ``phase`` that failed in the step from t_k."""
        instance, name, at_arrival, offset = phase.meta[phase.failed]
        instance.check(status, name, self.t0 + (k + 1) * self.h if at_arrival else self.t0 + k * self.h + offset)

    def initialize(self):
        """Instantiate, apply the parameter values and initialise every component.

        Raises
        ------
        UserError
            If a component refuses its parameters (the FMU's message is included).
        Interrupted
            On SIGINT or SIGTERM during the initialisation.
        """
        if self.initialized:
            return
        t0 = self.t0
        with self._guard:
            try:
                for rt in self._runtimes:
                    rt.instance.instantiate()
                    self._set_values(rt, inputs=False)
                    rt.instance.setup_experiment(t0, None)
                    self._set_values(rt, inputs=True)
                jacobi = self.algorithm == "jacobi"
                self._schedule = compile_schedule(self._runtimes, self._ordered, self.h, jacobi)
                if self.sweep != "python":
                    self._swept = compile_phases(self._schedule.phases, jacobi)
                    if self._swept is None and self.sweep == "c":
                        raise UserError(
                            "sweep='c': the steps cannot be swept in C here (no C compiler, or a component "
                            "that is not an FMU)"
                        )
                self._programs = self._swept or python_phases(self._schedule.phases, jacobi)
                start = self._schedule.start
                # the calls at t0: the outputs read (then transferred or visited), and Jacobi's inputs set
                arrive, push = PythonPhase(arrival(start, jacobi)), PythonPhase(departure(start, jacobi))
                for _ in range(len(self._runtimes) if jacobi else 1):  # libcosim's N rounds in Jacobi
                    self._at_start(arrive)
                    self._at_start(push)
                for rt in self._runtimes:
                    rt.instance.exit_initialization_mode(t0)
                self._at_start(arrive)
            except FmuCallError as error:
                self.close()
                raise UserError(
                    f"component {error.component!r} failed to initialise ({error.reason})"
                    + (f": {error.log}" if error.log else "")
                ) from None
            self.k = 0
            self.initialized = True
            self._record(0)
            if self._guard.received:
                raise self._interrupted()

    # ------------------------------------------------------------ recording

    def _record(self, k):
        fill = self._fill
        row = self._chunk[fill]
        row[: self._real_width] = self._current
        for values, columns in self._raw_slices:
            row[columns] = values
        self._chunk_time[fill] = self.t0 + k * self.h
        self._rows += 1
        self._fill = fill = fill + 1
        if fill == CHUNK:
            self._flush()

    def _flush(self):
        """Hand the rows of the chunk to the recorders (verified first)."""
        self._verify()
        fill = self._fill
        if not fill:
            return
        time, values = self._chunk_time[:fill], self._chunk[:fill][:, self._columns]
        self._fill = self._verified = 0
        self._memory.write(time, values)
        for writer in self._writers:
            writer.write(time, values)

    def _last_values(self):
        """The recorded values at the latest point, in :attr:`names` order."""
        if self._fill:
            return self._chunk[self._fill - 1, self._columns]
        return self._memory.arrays()[1][-1]

    def add_writer(self, writer):
        """Also hand every row recorded from now on to ``writer`` (``write(times, values)``)."""
        self._writers.append(writer)

    # ------------------------------------------------------------ stepping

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
            If an FMU fails, an in-process component raises or an output is not
            finite; its ``results`` hold the points up to then.
        Interrupted
            On SIGINT or SIGTERM: the run stops at the current point, its ``results``
            hold every point so far.
        """
        if not self.initialized:
            self.initialize()
        with self._guard:
            try:
                ended = self._run(n, until)
            except FmuCallError as error:
                self._verify()  # a non-finite output before the failure is its likely cause
                raise self._simulation_error(error) from None
            self._verify(last=not ended)
            if self._guard.received:
                raise self._interrupted()
        return ended

    def _run(self, n, until):
        """The stepping loop, of either algorithm: each step one run of its phase's program (:mod:`.sweep`)."""
        t0, h, warning = self.t0, self.h, WARNING
        guard, record = self._guard, self._record
        phases, swept = self._programs, self._swept is not None
        sweep = sweep_function() if swept else None
        period = len(phases)
        for _ in range(n):
            k = self.k
            phase = phases[k % period]
            if swept:
                status = sweep(phase.address, phase.count, t0 + k * h, phase.where)
            else:
                status = run_python(phase, t0 + k * h)
            if status > warning:
                self._failure(phase, status, k)
            k += 1
            self.k = k
            record(k)
            if until is not None and until(k, self._last_values()):
                return True
            if guard.received:
                return False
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
        if until is not None and self._rows and until(self.k, self._last_values()):
            self._verify(last=False)
            return self.results()
        if n > self.k:
            self.step(n - self.k, until)
        return self.results()

    @property
    def names(self):
        """The recorded ``component.variable`` names, in the order of the result columns."""
        return list(self._names)

    @property
    def types(self):
        """The FMI type of each recorded column."""
        return list(self._types)

    @property
    def rows(self):
        """How many points have been recorded (kept in memory or not)."""
        return self._rows

    @property
    def time(self):
        """The current communication point t_k."""
        return self.t0 + self.k * self.h

    def results(self, partial=None):
        """The points recorded so far (kept in memory) as :class:`Results`; ``partial`` says why they end early."""
        self._flush()
        time, values = self._memory.arrays()
        return Results(time, self._names, values, self._types, self.algorithm, partial)

    def sweep_plan(self):
        """What :mod:`.fleet` runs of this master's step (initialised first if need be).

        Returns
        -------
        SweepPlan
            ``phases``: the C sweep's phases (:class:`~rotorfmu.cosim.sweep.CompiledPhase`,
            ``phases[k % len(phases)]`` at step k), None when the steps run in Python;
            ``start``: the schedule's calls at t0 (a :class:`~rotorfmu.cosim.schedule.Phase`);
            ``current``: the buffer the Real outputs are read into; ``columns``: each
            recorded name's column (an index into ``current`` for a Real); ``runtimes``:
            per component its instance, info and value batches, in system order;
            ``values``: per component the ``(variable, value, where)`` it is initialised with.
        """
        if not self.initialized:
            self.initialize()
        return SweepPlan(self._swept, self._schedule.start, self._current, self._columns, self._runtimes, self._values)

    # ------------------------------------------------------------ direct access

    def _lookup(self, key):
        if not self.initialized:
            self.initialize()
        name, _, variable_name = key.partition(".")
        rt = self._by_name.get(name)
        if rt is None:
            raise UserError(f"no component {name!r}")
        return rt, rt.info.variable(variable_name, key)

    def get(self, key):
        """The current value of ``"component.variable"``, read from the component (initialised first if need be)."""
        rt, v = self._lookup(key)
        value = rt.instance.get(v.type, [v.valueReference], self.time)[0]
        return float(value) if v.type == "Real" else bool(value) if v.type == "Boolean" else int(value)

    def set(self, key, value):
        """Set ``"component.variable"`` now (an input or tunable parameter; connected inputs are overwritten at
        the next visit)."""
        rt, v = self._lookup(key)
        if v.causality not in SETTABLE:
            raise UserError(f"{key} is a {v.causality}, not an input or parameter")
        value = coerce(v, value, key)
        for b in rt.inputs:
            if v.name in b.index:
                b.values[b.index[v.name]] = value
        rt.instance.set(v.type, [v.valueReference], [value], self.time)

    def resolve(self):
        """Carry what was set at the current point through the connections, as the point's visits do.

        An input set between steps (:meth:`set`, an accessor) reaches its component at
        once, but the connected inputs its feedthrough outputs feed are moved only at the
        next point's visits, a step later. After such sets, ``resolve()`` reads the current
        point's outputs and runs its Gauss-Seidel visits again, so every connected input
        holds what follows from the new values for the step from here (an open input of a
        feedthrough chain then acts at the point it is set for). The row recorded at this
        point keeps the values before. Gauss-Seidel only: a Jacobi master carries
        connected values at the points, one step late by definition.
        """
        if not self.initialized:
            self.initialize()
        if self.algorithm == "jacobi":
            raise UserError("Master.resolve: a Jacobi master carries connected values at its points only")
        schedule = self._schedule
        phase = schedule.start if self.k == 0 else schedule.phases[(self.k - 1) % schedule.period]
        operations = PythonPhase(arrival(phase, False))
        with self._guard:
            try:
                status = run_python(operations, self.time)
                if status > WARNING:
                    instance, name, _, _ = operations.meta[operations.failed]
                    instance.check(status, name, self.time)
            except FmuCallError as error:
                raise self._simulation_error(error) from None

    def accessor(self, keys):
        """An :class:`~rotorfmu.cosim.access.Accessor` of the ``"component.variable"`` names ``keys``.

        Its ``get()`` reads them all and its ``set(values)`` writes them all with one FMI
        call per component and variable type (value-reference arrays), where :meth:`get`
        and :meth:`set` make one call per variable. Made once per tuple of names and
        kept; the master is initialised first if it is not yet.

        Examples
        --------
        >>> command = master.accessor(["motors.cmd_motor_speeds[0]", "motors.cmd_motor_speeds[1]"])  # doctest: +SKIP
        >>> command.set([1800.0, 1810.0])                                                           # doctest: +SKIP
        >>> command.get()                                                                           # doctest: +SKIP
        array([1800., 1810.])
        """
        keys = tuple(keys)
        accessor = self._accessors.get(keys)
        if accessor is None:
            if not self.initialized:
                self.initialize()
            accessor = self._accessors[keys] = Accessor(self, keys)
        return accessor

    # ------------------------------------------------------------ system state

    def save_state(self):
        """A :class:`SystemState` of every component and of the master at t_k."""
        if not self.initialized:
            self.initialize()
        state = SystemState(self.k, rows=self._rows)
        for rt in self._runtimes:
            if not rt.instance.can_save_state:
                raise UserError(f"component {rt.name!r}: {rt.info.fmu.name} cannot get and set its FMU state")
            state.fmu_states[rt.name] = rt.instance.get_state()
            state.buffers.extend(b.values.copy() for b in rt.batches())
        self._states.append(state)
        return state

    def restore_state(self, state):
        """Return to ``state``: component states, buffers, the step index; later recorded points are dropped.

        Points already handed to a writer cannot be taken back: restoring before them
        is refused.
        """
        if state.freed:
            raise ValueError("this system state has been freed")
        written = self._rows - self._fill
        if state.rows < written and self._writers:
            raise UserError(
                f"restore_state: points up to row {written} are already written; the state is at row {state.rows}"
            )
        buffers = iter(state.buffers)
        for rt in self._runtimes:
            rt.instance.set_state(state.fmu_states[rt.name])
            for b in rt.batches():
                b.values[:] = next(buffers)
        self.k = state.step
        if state.rows >= written:
            self._fill = state.rows - written
        else:
            self._fill = 0
            self._memory.truncate(state.rows)
        self._rows = state.rows
        self._verified = min(self._verified, self._fill)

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
        """Free every state and instance (terminate first where the FMU is still healthy)."""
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


def simulate(
    system,
    *,
    stop_time=None,
    step_size=None,
    algorithm="gauss-seidel",
    parameters=None,
    seed=None,
    record=None,
    fmus=None,
    resolve_fmu=None,
    components=None,
    logging_on=True,
):
    """Load ``system`` (path or :class:`System`), run it and return the :class:`Results`.

    Parameters are those of :func:`load_system` and :class:`Master`; without ``record``, every
    output is recorded but the rotor slots a component does not use
    (:func:`rotorfmu.cosim.recording.recorded_outputs`), as ``rotorfmu simulate`` records.

    Raises
    ------
    UserError
        Bad input, refused before the run.
    SimulationError
        A component failed mid-run, or an output was not finite; ``error.results``
        holds the points up to then.
    Interrupted
        SIGINT or SIGTERM; ``error.results`` holds the points up to then.
    """
    if not hasattr(system, "components"):
        system = load_system(system, step_size=step_size, stop_time=stop_time, fmus=fmus, resolve_fmu=resolve_fmu)
    if record is None:
        record = recorded_outputs(system, parameters)
    with Master(
        system,
        algorithm=algorithm,
        parameters=parameters,
        seed=seed,
        record=record,
        components=components,
        logging_on=logging_on,
    ) as master:
        return master.run(stop_time)
