"""The master's cost per component-step next to the raw FMI floor, measured in the same run.

The floor is a bare loop over fresh instances of the same FMUs, driven through their C
functions (ctypes, prebuilt arrays): per component and variable type, one set of the
inputs the master sets, one ``fmi2DoStep`` and one get of all the outputs the master
reads. So that the FMUs compute exactly what they compute under the master, the floor
replays, step by step, the input values the master handed over (logged in an untimed
run beforehand). The master adds what a master must do: move outputs to inputs, visit
the components in order, check statuses, record every output at every point. It is
timed with both of its sweeps: one call of its C sweep per step (``sweep="c"``, the
default where a C compiler is found) and its Python loop (``sweep="python"``).

Usage::

    python benchmarks/bench_master.py [SYSTEM] [--steps N] [--repeats R]

Prints medians over R repeats, in microseconds per component-step, and the ratio. The
clock is this process's CPU time by default (``--clock cpu``): on a machine shared with
other work it is far steadier than the wall clock (``--clock wall``), and the master and
the floor are both single-threaded.
"""

import argparse
import contextlib
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from rotorfmu.cosim import Master, load_system
from rotorfmu.cosim import fmu as fmu_module
from rotorfmu.cosim import master as master_module
from rotorfmu.cosim.fmu import FmuInstance
from rotorfmu.provision import build_on_demand

DEFAULT = Path(__file__).resolve().parents[1] / "ssp" / "quadrotor.ssd"
TYPES = ("Real", "Integer", "Boolean")


def input_log(system, algorithm, steps):
    """Per component and type, the inputs the master sets before each step, shape (steps, n)."""
    with Master(system, algorithm=algorithm) as master:
        master.initialize()
        logs = {(rt.name, b.type): [] for rt in master._runtimes for b in rt.inputs}
        for _ in range(steps):
            for rt in master._runtimes:
                for b in rt.inputs:
                    logs[(rt.name, b.type)].append(b.values.copy())
            master.step(1)
    return {key: np.array(rows) for key, rows in logs.items()}


SWEEPS = ("c", "python")  # the master's per-step sweep: one C call per step, or its Python loop
CLOCKS = {"cpu": time.process_time, "wall": time.perf_counter}
clock = CLOCKS["cpu"]


def floor_loop(system, master, steps, inputs):
    """Seconds for ``steps`` bare set/doStep/get rounds on fresh instances of the system's FMUs."""
    plan, instances, keep = [], [], []
    for rt in master._runtimes:
        info = rt.info
        inst = FmuInstance("floor_" + info.name, info.folder, info.model_description, logging_on=False)
        inst.instantiate()
        instances.append(inst)
        fake = type("RT", (), {"name": info.name, "c": inst.c, "instance": inst})()
        master._set_values(fake, inputs=False)  # the parameter values the master applies
        inst.setup_experiment(system.start_time)
        master._set_values(fake, inputs=True)
        inst.exit_initialization_mode()
        sets, gets = [], []
        for t in TYPES:
            group = [b for b in rt.inputs if b.type == t]
            if group:
                vr = np.concatenate([b.vr for b in group])
                rows = np.ascontiguousarray(inputs[(info.name, t)][:steps], dtype=group[0].values.dtype)
                keep += [vr, rows]
                sets.append((inst.f["fmi2Set" + t], vr.ctypes.data, len(vr), rows.ctypes.data, rows.strides[0]))
            group = [b for b in rt.reads_a + rt.reads_b if b.type == t]
            if group:
                vr = np.concatenate([b.vr for b in group])
                values = np.zeros(len(vr), dtype=group[0].values.dtype)
                keep += [vr, values]
                gets.append((inst.f["fmi2Get" + t], vr.ctypes.data, len(vr), values.ctypes.data))
        plan.append((inst.c, inst.f["fmi2DoStep"], sets, gets))
    t0, h = system.start_time, system.step_size
    start = clock()
    for k in range(steps):
        t = t0 + k * h
        for c, do_step, sets, gets in plan:
            for f, vr, n, rows, stride in sets:
                f(c, vr, n, rows + k * stride)
            do_step(c, t, h, 1)
            for f, vr, n, values in gets:
                f(c, vr, n, values)
    elapsed = clock() - start
    for inst in instances:
        inst.close()
    return elapsed


class Fmu2SlaveInstance(FmuInstance):
    """The master's FMU instance as it loaded before it did so itself (the baseline of the set-up).

    fmpy's ``FMU2Slave`` per instance (``_loadFunctions`` builds an ``inspect.signature``
    for each of its FMI functions), then a ctypes table of our own over its library.
    """

    def __init__(self, name, folder, model_description, logging_on=True):
        from fmpy.fmi2 import FMU2Slave

        super().__init__(name, folder, model_description, logging_on)  # attributes and callbacks
        self._slave = FMU2Slave(
            guid=model_description.guid,
            unzipDirectory=str(folder),
            modelIdentifier=model_description.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.f = {}
        for name_, (restype, argtypes) in fmu_module._SIGNATURES.items():
            function = self._slave.dll[name_]
            function.restype, function.argtypes = restype, argtypes
            self.f[name_] = function


LOADERS = ("fmpy FMU2Slave", "own, library bound anew", "own, library kept")


@contextlib.contextmanager
def loader(kind, sweep="auto"):
    """Masters made inside load their FMUs the way ``kind`` (one of :data:`LOADERS`) says.

    ``sweep="python"`` also makes them step in their Python loop (as ``Master(sweep="python")``).
    """
    original, compile_phases = master_module.FmuInstance, master_module.compile_phases
    if kind == LOADERS[0]:
        master_module.FmuInstance = Fmu2SlaveInstance
    elif kind == LOADERS[1]:
        fmu_module._LIBRARIES.clear()  # the loader still has the library mapped: dlopen is a look-up
    if sweep == "python":
        master_module.compile_phases = lambda schedule, jacobi: None
    try:
        yield
    finally:
        master_module.FmuInstance, master_module.compile_phases = original, compile_phases


def setup_times(system, repeats):
    """Median seconds of ``Master(system)`` + ``initialize()`` + ``close()`` for each of :data:`LOADERS`."""
    times = {kind: [] for kind in LOADERS}
    for repeat in range(repeats + 1):
        for kind in LOADERS if repeat % 2 else LOADERS[::-1]:
            with loader(kind):
                start = time.perf_counter()
                with Master(system) as master:
                    master.initialize()
                elapsed = time.perf_counter() - start
            if repeat:  # the first round warms up
                times[kind].append(elapsed)
    return {kind: statistics.median(t) for kind, t in times.items()}


def load_times(path, repeats):
    """Median seconds of ``load_system(path)`` with the model descriptions parsed anew and kept."""
    times = {"parsed anew": [], "kept": []}
    load_system(path)
    for repeat in range(repeats):
        for kind in times if repeat % 2 else list(times)[::-1]:
            if kind == "parsed anew":
                fmu_module._DESCRIPTIONS.clear()
            start = time.perf_counter()
            load_system(path)
            times[kind].append(time.perf_counter() - start)
    return {kind: statistics.median(t) for kind, t in times.items()}


def master_loop(system, algorithm, steps, sweep="auto"):
    """Seconds for ``steps`` master steps (initialisation excluded), and the master."""
    master = Master(system, algorithm=algorithm, sweep=sweep)
    master.initialize()
    start = clock()
    master.step(steps)
    return clock() - start, master


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("system", nargs="?", default=str(DEFAULT))
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--clock", choices=sorted(CLOCKS), default="cpu")
    args = parser.parse_args(argv)
    global clock
    clock = CLOCKS[args.clock]
    system = load_system(args.system, resolve_fmu=build_on_demand)
    n = len(system.components)
    print(
        f"{Path(args.system).name}: {n} components, {args.steps} steps of {system.step_size:g} s, "
        f"median of {args.repeats} repeats (us of {args.clock} time per component-step)"
    )
    algorithms = ("gauss-seidel", "jacobi")
    logs = {a: input_log(system, a, args.steps) for a in algorithms}
    masters = {(a, s): [] for a in algorithms for s in SWEEPS}
    floors = {a: [] for a in algorithms}
    for repeat in range(args.repeats):
        for algorithm in algorithms[::-1] if repeat % 2 else algorithms:  # alternate to cancel drift
            for sweep in SWEEPS:
                elapsed, master = master_loop(system, algorithm, args.steps, sweep)
                if sweep == "c":
                    floors[algorithm].append(floor_loop(system, master, args.steps, logs[algorithm]))
                master.close()
                masters[(algorithm, sweep)].append(elapsed)
    for algorithm in algorithms:
        f = statistics.median(floors[algorithm]) / (args.steps * n) * 1e6
        cells = []
        for sweep in SWEEPS:
            m = statistics.median(masters[(algorithm, sweep)]) / (args.steps * n) * 1e6
            cells.append(f"master ({sweep} sweep) {m:8.2f} (ratio {m / f:5.3f})")
        print(f"  {algorithm:13s} {'   '.join(cells)}   floor {f:8.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
