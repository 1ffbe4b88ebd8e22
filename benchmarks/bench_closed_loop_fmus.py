"""Cost per step of each FMU of the default system, on the inputs it sees in the benchmark flight.

The default system ``ssp/quadrotor.ssd`` is run once by the master, recording every
output; then each component's FMU is driven alone through fmpy's ``FMU2Slave``: per
step, one ``setReal`` of its connected inputs (the values the flight gave them), one
``doStep`` and one ``getReal`` of all its outputs. Reported: the best of R repeats
over the whole flight, in microseconds per step, for that cycle and for ``doStep``
alone (whose share is the step's arithmetic: nothing for a feedthrough FMU, whose
outputs are recomputed at the get).

Usage::

    python benchmarks/bench_closed_loop_fmus.py [--repeats R]
"""

import argparse
import time
from pathlib import Path

import numpy as np
from fmpy import extract
from fmpy.fmi2 import FMU2Slave

from rotorfmu.cosim import load_system, simulate
from rotorfmu.provision import build_on_demand

SYSTEM = Path(__file__).resolve().parents[1] / "ssp" / "quadrotor.ssd"


def drive(info, inputs, values, steps, h, time_step_only=False):
    """Seconds for ``steps`` cycles of (set inputs, doStep, get outputs) of one fresh instance."""
    md = info.model_description
    slave = FMU2Slave(
        guid=md.guid,
        unzipDirectory=extract(str(info.fmu)),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName=info.name,
    )
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    for variable, value, _ in info.values:
        {"Real": slave.setReal, "Integer": slave.setInteger, "Boolean": slave.setBoolean}[variable.type](
            [variable.valueReference], [value]
        )
    slave.exitInitializationMode()
    outputs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    rows = [list(map(float, row)) for row in values]
    start = time.perf_counter()
    if time_step_only:
        for k in range(steps):
            slave.doStep(k * h, h)
    else:
        for k in range(steps):
            if inputs:
                slave.setReal(inputs, rows[k])
            slave.doStep(k * h, h)
            slave.getReal(outputs)
    elapsed = time.perf_counter() - start
    slave.terminate()
    slave.freeInstance()
    return elapsed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    system = load_system(SYSTEM, resolve_fmu=build_on_demand)
    results = simulate(system)
    steps, h = len(results) - 1, system.step_size
    print(f"{SYSTEM.name}: {steps} steps of {h:g} s, best of {args.repeats} (us per step)")
    print(f"  {'component':<12}{'FMU':<20}{'in':>4}{'out':>5}{'set+doStep+get':>17}{'doStep':>9}")
    for info in system.components:
        links = [link for link in system.links if link.target is info]
        inputs = [link.input.valueReference for link in links]
        values = (
            np.column_stack([results[f"{link.source.name}.{link.output.name}"] for link in links])
            if links
            else np.zeros((steps, 0))
        )
        n_out = sum(1 for v in info.model_description.modelVariables if v.causality == "output")
        cycle = min(drive(info, inputs, values, steps, h) for _ in range(args.repeats)) / steps * 1e6
        alone = min(drive(info, inputs, values, steps, h, True) for _ in range(args.repeats)) / steps * 1e6
        print(f"  {info.name:<12}{info.fmu.name:<20}{len(inputs):>4}{n_out:>5}{cycle:>17.1f}{alone:>9.1f}")


if __name__ == "__main__":
    main()
