"""Interop: the packed quadrotor runs unchanged in libcosim (an engine we did not write) at the
step the archive declares and flies the circle: within 0.01 m of rotorfmu's default flight
and of RotorPy 3.0.0's over 10 s. rotorfmu's Jacobi master reproduces libcosim's scheme
(the open-loop plant, a feedthrough loop).
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rotorfmu.cosim import Master, archive
from rotorfmu.cosim.ssd import read_ssd
from rotorfmu.provision import build_on_demand
from support import flights, systems

HERE = Path(__file__).resolve().parent
QUADROTOR = HERE.parent / "ssp" / "quadrotor.ssd"
NAMES = flights.NAMES


def run_libcosim(ssp, observed, steps):
    """Run ``ssp`` in libcosim (its own process) for ``steps`` base steps.

    Returns ``{"component.name": (step numbers, times, values)}`` as arrays.
    """
    keys = [f"{component}.{name}" for component, names in observed.items() for name in names]
    done = subprocess.run(
        [sys.executable, "-m", "support.libcosim_run", str(ssp), str(steps), *keys],
        cwd=HERE,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    series = json.loads(done.stdout)
    return {key: tuple(np.array(part) for part in series[key]) for key in keys}


def positions(series):
    steps, times, _ = series[NAMES[0]]
    assert list(steps) == list(range(len(steps)))
    return times, np.column_stack([series[n][2] for n in NAMES])


@pytest.mark.parametrize("ssd", ["quadrotor.ssd", "quadrotor_native.ssd"])
def test_libcosim_flies_the_packed_circle_for_10_s(ssd, tmp_path):
    """``rotorfmu pack``'s archive, unchanged: libcosim (fixed-step Jacobi) at the step it declares."""
    ssp = flights.pack(QUADROTOR.with_name(ssd), tmp_path / "quadrotor.ssp")
    step = flights.declared_step(ssp)
    assert step < 0.01  # finer than the system's 10 ms: there the Jacobi loop falls out of the sky
    times, flown = positions(run_libcosim(ssp, {"vehicle": [n.split(".")[1] for n in NAMES]}, round(10.0 / step)))
    from_default, from_rotorpy = flights.off_course(times, flown, ssd)
    assert from_default < flights.HOST_TOLERANCE and from_rotorpy < flights.HOST_TOLERANCE, (from_default, from_rotorpy)
    assert np.max(np.linalg.norm(flown[:, :2], axis=1)) > 1.4  # it flew the circle


def test_open_loop_plant_in_libcosim_matches_jacobi(tmp_path):
    """The open-loop plant, packed, runs unchanged in libcosim; our Jacobi master's vehicle within 1e-6 m."""
    ssd = QUADROTOR.with_name("quadrotor_plant.ssd")
    structure = read_ssd(ssd)
    fmus = {c.name: build_on_demand(structure.resolve(c.source)) for c in structure.components}
    ssp = archive.pack(structure, tmp_path / f"{ssd.stem}.ssp", fmus)
    theirs = run_libcosim(ssp, {"vehicle": [n.split(".")[1] for n in NAMES]}, steps=200)
    with Master(ssp, algorithm="jacobi", record=NAMES, instance_prefix="rotorfmu_") as master:
        ours = master.run(2.0)
    for n in NAMES:
        steps, times, _ = theirs[n]
        assert list(steps) == list(range(201))
        np.testing.assert_allclose(times, ours.time, atol=1e-12)
    difference = max(np.max(np.abs(theirs[n][2] - ours[n])) for n in NAMES)
    assert difference < 1e-6
    moved = np.max(np.abs(np.column_stack([ours[n] - ours[n][0] for n in NAMES])))
    assert moved > 0.1  # the vehicle really moved


@pytest.mark.parametrize("int_step", [None, 0.2], ids=["single-rate", "int-every-2-steps"])
def test_feedthrough_loop_matches_libcosim_exactly(tmp_path, int_step):
    """A loop through a feedthrough output: the delay and the initialisation must match libcosim's."""
    structure = systems.loop_structure()
    structure.component("int").step_size = int_step
    structure.base_dir = tmp_path
    ssp = archive.pack(structure, tmp_path / "loop.ssp")
    theirs = run_libcosim(ssp, {"lag": ["y", "ydot"], "int": ["p"]}, steps=10)
    with Master(ssp, algorithm="jacobi", instance_prefix="rotorfmu_") as master:
        ours = master.run()
    for name in ("lag.y", "lag.ydot", "int.p"):
        steps, _, values = theirs[name]
        every = 2 if int_step and name.startswith("int") else 1
        assert list(steps) == list(range(0, 11, every))  # a slow component is observed when it steps
        np.testing.assert_allclose(ours[name][steps], values, rtol=0, atol=1e-12, err_msg=name)
