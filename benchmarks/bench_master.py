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
    """Seconds for ``steps`` bare set/doStep/get rounds on fresh instances of the system's FMUs.

    Per component and variable type: one set of the inputs the master sets, one doStep,
    one get of the outputs the master reads (all of them in one call).
    """
    plan, instances, keep = [], [], []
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
        calls_before, calls_after = [], []
        for setter, batches, calls in ((True, rt.inputs, calls_before), (False, rt.reads_a + rt.reads_b, calls_after)):
            for t in ("Real", "Integer", "Boolean"):
                group = [b for b in batches if b.type == t]
                if not group:
                    continue
                vr = np.concatenate([b.vr for b in group])
                values = np.concatenate([b.values for b in group])  # start from what the master holds
                keep += [vr, values]
                name = ("fmi2Set" if setter else "fmi2Get") + t
                calls.append((inst.f[name], vr.ctypes.data, len(vr), values.ctypes.data))
        plan.append((inst.c, inst.f["fmi2DoStep"], calls_before, calls_after))
    t0, h = system.start_time, system.step_size
    start = time.perf_counter()
    for k in range(steps):
        t = t0 + k * h
        for c, do_step, before, after in plan:
            for f, vr, n, values in before:
                f(c, vr, n, values)
            do_step(c, t, h, 1)
            for f, vr, n, values in after:
                f(c, vr, n, values)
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
