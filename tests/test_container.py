"""The packed systems in fmu-manipulation-toolbox's FMU container (``fmucontainer``, 2.0), a tool
nobody here wrote.

The container reads an ``.ssp``'s connections (not its parameter bindings) and reports every
input of an embedded FMU that nothing feeds as an ERROR. Truth: its own report, and the
container it builds, run in fmpy, against rotorfmu's Jacobi master.
"""

import re
import subprocess
import sys
from pathlib import Path

import fmu_manipulation_toolbox  # noqa: F401 - the test extra's; required, not skipped
import pytest

from rotorfmu.cosim import archive
from rotorfmu.cosim.ssd import read_ssd
from rotorfmu.provision import build_on_demand

ROOT = Path(__file__).resolve().parents[1]
UNCONNECTED = re.compile(r"ERROR\s*\|\s*Input 'Port (.*)' is not connected")


def pack(name, folder):
    structure = read_ssd(ROOT / "ssp" / name)
    fmus = {c.name: build_on_demand(structure.resolve(c.source)) for c in structure.components}
    return archive.pack(structure, folder / name.replace(".ssd", ".ssp"), fmus)


def container(ssp):
    """Run fmucontainer on ``ssp`` in its folder; return (its log, the container FMU)."""
    done = subprocess.run(
        [sys.executable, "-m", "fmu_manipulation_toolbox.cli.fmucontainer", "-container", ssp.name],
        cwd=ssp.parent,
        capture_output=True,
        text=True,
        timeout=300,
    )
    log = done.stdout + done.stderr
    assert done.returncode == 0, log[-3000:]
    return log, ssp.with_suffix(".fmu")


def unconnected(log):
    return [m.group(1) for m in UNCONNECTED.finditer(log)]


def test_the_default_system_leaves_no_input_unconnected(tmp_path):
    """The unused rotor slots 5-8 read the source's unused slots (0): the container finds every input fed."""
    log, fmu = container(pack("quadrotor.ssd", tmp_path))
    assert fmu.is_file()
    assert unconnected(log) == []


# What the other systems leave open on purpose: the LQR system has no wind component (the
# Multirotor's wind input keeps its start value 0) and the plant holds its motor commands
# through parameter bindings, which the container does not read.
OPEN_BY_DESIGN = {
    "quadrotor_lqr.ssd": {f"Multirotor.fmu/wind[{i}]" for i in (1, 2, 3)},
    "quadrotor_plant.ssd": {f"Multirotor.fmu/wind[{i}]" for i in (1, 2, 3)}
    | {f"Motors.fmu/cmd_motor_speeds[{i}]" for i in range(1, 9)},
}


@pytest.mark.parametrize("name", sorted(OPEN_BY_DESIGN))
def test_no_rotor_slot_is_left_unconnected(name, tmp_path):
    log, _ = container(pack(name, tmp_path))
    assert set(unconnected(log)) == OPEN_BY_DESIGN[name]


def test_the_container_starts_from_the_systems_values(tmp_path):
    """The container applies no parameter set; the packed FMUs start from the system's values themselves,
    so it flies the circle from (1.5, 0, 0) at 2.5 m/s (before: a hover at the origin). Its schedule is its
    own (it differs from Jacobi by 4e-5 m in z from the first step on), so only the first steps are held
    against rotorfmu's Jacobi master, to 1e-3 m where a hover would be 1.5 m off."""
    import fmpy
    import numpy as np

    from rotorfmu.cosim import Master

    ssp = pack("quadrotor.ssd", tmp_path)
    _, fmu = container(ssp)
    ours = [f"vehicle.x[{i}]" for i in (1, 2, 3)]
    theirs = [f"multirotor.x[{i}]" for i in (1, 2, 3)]
    run = fmpy.simulate_fmu(str(fmu), stop_time=0.05, output_interval=0.01, output=theirs)
    with Master(ssp, algorithm="jacobi", record=ours) as master:
        reference = master.run(0.05)
    got = np.column_stack([run[n] for n in theirs])
    expected = np.column_stack([reference[n] for n in ours])
    assert got[0] == pytest.approx([1.5, 0.0, 0.0])
    assert got[-1][1] > 0.12  # 2.5 m/s along y
    assert np.max(np.abs(got - expected[: len(got)])) < 1e-3


def test_an_environments_exported_system_leaves_no_input_unconnected(tmp_path):
    """Environment.system_structure (the system a user exports for other hosts) wires every rotor slot too."""
    from rotorfmu.controllers.quadrotor_control import SE3Control
    from rotorfmu.environments import Environment
    from rotorfmu.trajectories.circular_traj import ThreeDCircularTraj
    from rotorfmu.vehicles.crazyflie_params import quad_params
    from rotorfmu.vehicles.multirotor import Multirotor

    env = Environment(
        vehicle=Multirotor(quad_params), controller=SE3Control(quad_params), trajectory=ThreeDCircularTraj()
    )
    log, _ = container(archive.pack(env.system_structure(t_final=1), tmp_path / "environment.ssp"))
    assert unconnected(log) == []
