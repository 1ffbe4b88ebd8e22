"""The packed default system in Ecos (ecospy 0.7.2, C++), a host nobody here wrote.

Three ways: ecospy's API in a Python process (the FMUs use that Python), Ecos's own
command-line host (a C++ process: the status gate loads the FMUs' Python itself), and
Ecos's out-of-process mode (each FMU in a ``proxyfmu`` process, C++ too). The last two
run without LD_PRELOAD, with Debian's /usr/bin first on PATH. Ecos is a fixed-step
Jacobi master; it runs ``rotorfmu pack``'s archive at the step the archive declares.
Truth: RotorPy 3.0.0's flight of the circle and rotorfmu's default flight (within 0.01 m
of both, ``support.flights``).

Ecos 0.7.2's own faults, worked around here: its wheel's binaries lack the exec bit;
its CSV writer crashes (exit 139, native C FMUs too) in out-of-process mode, so that
mode is read through ecospy's API; its CSV header splits matrix names at their comma.
"""

import json
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

from rotorfmu.cosim import archive
from support import flights

ROOT = Path(__file__).resolve().parents[1]
NAMES = flights.NAMES
SHORT = 2.0  # s: the slower ways (a CSV of 6 decimals, a process per FMU) fly the first 2 s

ECOSPY = """
import json, sys
from ecospy import EcosSimulation
names, step, stop = json.loads(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
with EcosSimulation(ssp_path=sys.argv[1], step_size=step) as sim:
    sim.init(parameter_set=sys.argv[2] or None)
    rows = []
    for k in range(round(stop / step) + 1):
        if k:
            sim.step()
        rows.append([sim.get_time()] + [sim.get_real(n.replace(".", "::", 1)) for n in names])
print(json.dumps(rows))
"""


@pytest.fixture(scope="module")
def packed(tmp_path_factory):
    return flights.pack(ROOT / "ssp" / "quadrotor.ssd", tmp_path_factory.mktemp("ecos") / "quadrotor.ssp")


@pytest.fixture(scope="module")
def ecos_binaries(tmp_path_factory):
    """Ecos's CLI and proxyfmu, copied with the exec bit the wheel does not set."""
    import ecospy

    source = Path(ecospy.__file__).parent / "binaries"
    folder = tmp_path_factory.mktemp("ecos_bin")
    for name in ("ecos", "proxyfmu", "libecosc.so"):
        shutil.copy(source / name, folder / name)
        (folder / name).chmod(0o755)
    return folder


def flies_the_circle(times, positions, ssd="quadrotor.ssd", t_final=None, tolerance=flights.HOST_TOLERANCE):
    """Assert the host's vehicle stays within ``tolerance`` of rotorfmu's default flight and of RotorPy's."""
    from_default, from_rotorpy = flights.off_course(times, positions, ssd, t_final)
    assert from_default < tolerance and from_rotorpy < tolerance, (from_default, from_rotorpy)
    assert np.max(np.abs(positions - positions[0])) > 0.5  # it flew the circle, not a hover or zeros
    return from_default


def plain_env(tmp_path, binaries):
    """No LD_PRELOAD, no PYTHONHOME, Debian's /usr/bin first: nothing that tells the FMUs where Python is."""
    return {"PATH": f"/usr/bin:/bin:{binaries}", "HOME": str(tmp_path)}


def run_ecospy(ssp, cwd, env=None, parameter_set=None, stop=10.0):
    """Ecos (and its proxyfmu processes) write ``logs/`` into the working folder: ``cwd`` keeps it out of the
    checkout. ``parameter_set``: the set Ecos is told to apply (default none, as Ecos runs by default).
    Returns (times, positions) at the archive's declared step."""
    step = flights.declared_step(ssp)
    done = subprocess.run(
        [sys.executable, "-c", ECOSPY, str(ssp), parameter_set or "", json.dumps(NAMES), str(step), str(stop)],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
    )
    assert done.returncode == 0, (done.stdout + done.stderr)[-3000:]
    rows = np.array(json.loads(done.stdout.splitlines()[-1]))
    return rows[:, 0], rows[:, 1:]


def test_ecospy_in_process_flies_the_circle_for_10_s(packed, tmp_path):
    """No parameter set named: the packed FMUs start from the system's values themselves."""
    times, positions = run_ecospy(packed, tmp_path)
    flies_the_circle(times, positions)


def read_ecos_csv(path):
    # Ecos separates with ", "; matrix names such as rotor_pos[1,1] hold a bare ","
    rows = [line.rstrip("\n").split(", ") for line in Path(path).read_text().splitlines() if line.strip()]
    header = [h.strip() for h in rows[0]]
    columns = [header.index(f"{n.replace('.', '::', 1)}[REAL]") for n in NAMES]
    data = np.array([[float(r[1])] + [float(r[c]) for c in columns] for r in rows[1:]])
    return data[:, 0], data[:, 1:]


def run_cli(binaries, ssp, folder, parameter_set=archive.PARAMETER_SET, stop=SHORT):
    """``ecos simulate`` on ``ssp`` in ``folder`` at its declared step; ``parameter_set`` None: no
    --parameterSet at all."""
    folder.mkdir()
    options = ["--parameterSet", parameter_set] if parameter_set else []
    step = flights.declared_step(ssp)
    done = subprocess.run(
        [str(binaries / "ecos"), "simulate", "--path", str(ssp), "--stepSize", str(step), "--stopTime", str(stop)]
        + options,
        cwd=folder,
        env=plain_env(folder, binaries),
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, (done.stdout + done.stderr)[-3000:]
    return read_ecos_csv(next(folder.glob("*.csv")))


def test_ecos_command_line_host_without_ld_preload_or_options(packed, ecos_binaries, tmp_path):
    """``ecos simulate --path quadrotor.ssp`` with no --parameterSet: Ecos applies no set, and the system's
    values come from the packed FMUs' own start values. It stops one step short of the stop time."""
    times, positions = run_cli(ecos_binaries, packed, tmp_path / "cli", parameter_set=None)
    flies_the_circle(times, positions, t_final=SHORT - 0.01)


def proxied(ssp, out):
    """A copy of the archive whose components run out of process (Ecos's proxyfmu:// sources)."""
    with zipfile.ZipFile(ssp) as source, zipfile.ZipFile(out, "w") as target:
        for item in source.infolist():
            data = source.read(item.filename)
            if item.filename == archive.SSD_NAME:
                root = etree.fromstring(data)
                for component in root.iter("{*}Component"):
                    component.set("source", f"proxyfmu://localhost?file={component.get('source')}")
                data = etree.tostring(root, xml_declaration=True, encoding="UTF-8")
            target.writestr(item, data)
    return out


def test_ecos_out_of_process_without_ld_preload(packed, ecos_binaries, tmp_path):
    ssp = proxied(packed, tmp_path / "proxied.ssp")
    # proxyfmu is found on PATH; the named set (the values the FMUs start from anyway) applies as well
    times, positions = run_ecospy(
        ssp, tmp_path, env=plain_env(tmp_path, ecos_binaries), parameter_set=archive.PARAMETER_SET, stop=SHORT
    )
    flies_the_circle(times, positions, t_final=SHORT)


def test_pack_names_the_parameter_set_ecos_needs():
    from rotorfmu.cli import pack

    assert pack.PARAMETER_SET == archive.PARAMETER_SET


def test_ecos_command_line_runs_an_exported_user_component(ecos_binaries, tmp_path):
    """An FMU exported from a user's object (export_component) carries the gate: Ecos's C++ host, no
    LD_PRELOAD, gets the object's wind, not zeros."""
    from support.user_wind import export_gust_ramp, wind

    fmu = export_gust_ramp(tmp_path)
    folder = tmp_path / "cli"
    folder.mkdir()
    done = subprocess.run(
        [str(ecos_binaries / "ecos"), "simulate", "--path", str(fmu), "--stepSize", "0.01", "--stopTime", "0.5"],
        cwd=folder,
        env=plain_env(folder, ecos_binaries),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, (done.stdout + done.stderr)[-3000:]
    rows = [line.split(", ") for line in (folder / "GustRamp.csv").read_text().splitlines()]
    header = [h.strip() for h in rows[0]]
    data = np.array([[float(v) for v in r] for r in rows[1:]])
    times = data[:, header.index("time")]
    columns = [header.index(f"instance::wind[{i}][REAL]") for i in (1, 2, 3)]
    assert len(times) >= 49 and times[-1] > 0.45
    expected = np.array([wind(t) for t in times])
    np.testing.assert_allclose(data[:, columns], expected, atol=1e-6)  # the CSV holds 6 decimals
