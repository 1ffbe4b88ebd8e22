"""The master's cost per component-step next to the raw FMI floor, measured in the same run.

The floor is a bare loop over the same FMU instances' C functions (ctypes, prebuilt
arrays): per component, one ``fmi2SetReal`` of the inputs the master sets, one
``fmi2DoStep`` and one ``fmi2GetReal`` of the outputs the master reads. The master
adds what a master must do: move outputs to inputs, order the components, check
statuses, record every output at every point.

Usage::

    python benchmarks/bench_master.py [SYSTEM] [--steps N] [--repeats R]

Prints medians over R repeats, in microseconds per component-step, and the ratio.
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from rotorfmu.cosim import Master, load_system
from rotorfmu.cosim.fmu import FmuInstance
from rotorfmu.cosim.provision import build_on_demand

DEFAULT = Path(__file__).resolve().parents[1] / "ssp" / "quadrotor.ssd"


def floor_loop(system, master, steps):
    """Seconds for ``steps`` bare set/doStep/get rounds on fresh instances of the system's FMUs."""
    plan = []
    instances = []
    for rt in master._runtimes:
        info = rt.info
        inst = FmuInstance("floor_" + info.name, info.folder, info.model_description, logging_on=False)
        inst.instantiate()
        instances.append(inst)
        # the same parameter values the master applies, so the FMUs compute the same things
        fake = type("RT", (), {"name": info.name, "c": inst.c, "instance": inst})()
        master._set_values(fake, inputs=False)
        inst.setup_experiment(system.start_time)
        master._set_values(fake, inputs=True)
        inst.exit_initialization_mode()
        in_vr = np.concatenate([b.vr for b in rt.inputs if b.type == "Real"] or [np.zeros(0, np.uint32)])
        out_vr = np.concatenate([b.vr for b in rt.reads_a + rt.reads_b if b.type == "Real"])
        in_val, out_val = np.zeros(len(in_vr)), np.zeros(len(out_vr))
        inst.f["fmi2GetReal"](inst.c, out_vr.ctypes.data, len(out_vr), out_val.ctypes.data)
        for b in rt.inputs:  # start from the values the master would hand over
            if b.type == "Real":
                in_val[:] = [master.get(f"{info.name}.{v.name}") for v in b.variables]
        plan.append((inst.c, inst.f["fmi2SetReal"], inst.f["fmi2DoStep"], inst.f["fmi2GetReal"],
                     in_vr.ctypes.data, len(in_vr), in_val.ctypes.data, out_vr.ctypes.data, len(out_vr),
                     out_val.ctypes.data, in_vr, out_vr, in_val, out_val))
    t0, h = system.start_time, system.step_size
    start = time.perf_counter()
    for k in range(steps):
        t = t0 + k * h
        for c, set_real, do_step, get_real, ivr, ni, ival, ovr, no, oval, *_ in plan:
            if ni:
                set_real(c, ivr, ni, ival)
            do_step(c, t, h, 1)
            get_real(c, ovr, no, oval)
    elapsed = time.perf_counter() - start
    for inst in instances:
        inst.close()
    return elapsed


def master_loop(system, algorithm, steps):
    """Seconds for ``steps`` master steps (initialisation excluded), and the master for the floor's plan."""
    master = Master(system, algorithm=algorithm)
    master.initialize()
    master._grow(steps + 1)
    start = time.perf_counter()
    master.step(steps)
    elapsed = time.perf_counter() - start
    return elapsed, master


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("system", nargs="?", default=str(DEFAULT))
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args(argv)
    system = load_system(args.system, stop_time=None, resolve_fmu=build_on_demand)
    n = len(system.components)
    print(f"{Path(args.system).name}: {n} components, {args.steps} steps of {system.step_size:g} s, "
          f"median of {args.repeats} repeats (us per component-step)")
    algorithms = ("gauss-seidel", "jacobi")
    masters = {a: [] for a in algorithms}
    floors = {a: [] for a in algorithms}
    for repeat in range(args.repeats):
        for algorithm in algorithms[::-1] if repeat % 2 else algorithms:  # alternate to cancel drift
            elapsed, master = master_loop(system, algorithm, args.steps)
            floors[algorithm].append(floor_loop(system, master, args.steps))
            master.close()
            masters[algorithm].append(elapsed)
    for algorithm in algorithms:
        m = statistics.median(masters[algorithm]) / (args.steps * n) * 1e6
        f = statistics.median(floors[algorithm]) / (args.steps * n) * 1e6
        print(f"  {algorithm:13s} master {m:8.2f}   floor {f:8.2f}   ratio {m / f:5.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
