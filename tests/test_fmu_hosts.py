"""Every FMU in hosts nobody here wrote the FMU for: a plain C host without LD_PRELOAD,
logging off and Debian's /usr/bin first on PATH; fmpy with logging off; paths with
non-ASCII and URI-special characters.

Truth: the hover the FMUs start in (quaternion w = 1), the parameter checks' own
messages, FMI's rules on step sizes and FMU states, the resident set size of the host.
"""

import math
import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    calloc,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    free,
)

from rotorfmu import build

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
ODD = "hömé #1%"
FMI2_ERROR = 3


@pytest.fixture(scope="module")
def all_fmus(tmp_path_factory):
    return build.build_all(out_dir=tmp_path_factory.mktemp("fmus"))


@pytest.fixture(scope="module")
def odd_unzipped(all_fmus, tmp_path_factory):
    """Each FMU unzipped under a folder named like 'hömé #1%'."""
    root = tmp_path_factory.mktemp("hosts") / ODD
    return {name: extract(str(path), unzipdir=str(root / name)) for name, path in all_fmus.items()}


def real_vr(fmu, name):
    md = read_model_description(str(fmu))
    return next(v.valueReference for v in md.modelVariables if v.name == name)


def first_real_output(fmu):
    md = read_model_description(str(fmu))
    return next(v for v in md.modelVariables if v.causality == "output" and v.type == "Real")


# --- the plain C host (tests/c/importer.c, see test_fmus.c_importer) -------------------


def run_c(c_importer, directory, name, *args, env=None):
    exe, base = c_importer
    return subprocess.run(
        [str(exe), directory, name, *args], env={**base, **(env or {})}, capture_output=True, text=True, timeout=120
    )


def test_c_host_runs_every_fmu_from_a_path_with_odd_characters(c_importer, all_fmus, odd_unzipped):
    assert len(all_fmus) >= 10
    for name, fmu in all_fmus.items():
        output = first_real_output(fmu)
        result = run_c(c_importer, odd_unzipped[name], name, "50", "-p", str(output.valueReference))
        assert result.returncode == 0, f"{name}: {result.stderr}"
        assert math.isfinite(float(result.stdout.split()[-1])), name


def test_c_host_reads_the_hover_quaternion_back(c_importer, all_fmus, odd_unzipped):
    fmu = all_fmus["Multirotor"]
    vrs = [real_vr(fmu, f"q[{i}]") for i in range(1, 5)]
    result = run_c(
        c_importer, odd_unzipped["Multirotor"], "Multirotor", "100", *[arg for vr in vrs for arg in ("-p", str(vr))]
    )
    assert result.returncode == 0, result.stderr
    q = [float(line.split()[1]) for line in result.stdout.splitlines()]
    assert q == pytest.approx([0.0, 0.0, 0.0, 1.0], abs=1e-12)


def test_c_host_with_logging_off_gets_the_parameter_message(c_importer, all_fmus, odd_unzipped):
    vr = real_vr(all_fmus["Multirotor"], "mass")
    result = run_c(c_importer, odd_unzipped["Multirotor"], "Multirotor", "0", "-s", f"{vr}=-1.0", "-e")
    assert result.returncode == 0, result.stderr
    assert "mass = -1.0 violates mass > 0" in result.stderr


def test_c_host_bad_calls_are_fmi2error_with_a_message(c_importer, odd_unzipped):
    result = run_c(c_importer, odd_unzipped["Multirotor"], "Multirotor", "3", "-b")
    assert result.returncode == 0, result.stderr
    for h in ("-0.01", "0.0", "nan", "inf"):
        assert f"step size {h} is not a finite number > 0" in result.stderr
    assert "communication point 0.5 is not the FMU's time 0.0" in result.stderr
    assert "is not a live FMU state of this instance" in result.stderr
    assert "are not a serialised state of this FMU" in result.stderr


def test_c_host_memory_stays_flat_over_1000_instances(c_importer, odd_unzipped):
    result = run_c(c_importer, odd_unzipped["Multirotor"], "Multirotor", "0", "-c", "1000")
    assert result.returncode == 0, result.stderr
    rss = [int(line.split()[-2]) for line in result.stdout.splitlines() if line.startswith("rss")]
    assert rss[1] - rss[0] < 1024, f"resident set grew {rss[1] - rss[0]} kB from cycle 100 to 1000"


def test_c_host_without_a_loadable_python_gets_null_and_the_reason(c_importer, odd_unzipped):
    result = run_c(
        c_importer, odd_unzipped["Motors"], "Motors", "1", env={"ROTORFMU_LIBPYTHON": "/nonexistent/libpython3.so"}
    )
    assert result.returncode == 1
    assert "cannot load the Python library /nonexistent/libpython3.so (ROTORFMU_LIBPYTHON)" in result.stderr
    assert "fmi2Instantiate returned NULL" in result.stderr


def test_c_host_loads_another_python_named_by_the_environment(c_importer, odd_unzipped):
    debian = Path("/usr/lib/x86_64-linux-gnu/libpython3.11.so.1.0")
    if not debian.exists():
        pytest.skip("Debian's libpython3.11 is not installed")
    result = run_c(
        c_importer, odd_unzipped["Multirotor"], "Multirotor", "5", "-l", env={"ROTORFMU_LIBPYTHON": str(debian)}
    )
    assert result.returncode == 0, result.stderr
    assert f"started Python 3.11 from {debian} with home /usr" in result.stderr


# --- fmpy in process, logging off ------------------------------------------------------


def test_fmpy_with_logging_off_gets_errors_and_refuses_bad_calls(all_fmus, odd_unzipped):
    md = read_model_description(str(all_fmus["Multirotor"]))
    messages = []

    def logger(env, name, status, category, message):
        messages.append((status, message.decode()))

    slave = FMU2Slave(
        guid=md.guid, unzipDirectory=odd_unzipped["Multirotor"], modelIdentifier="Multirotor", instanceName="m"
    )
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    slave.instantiate(loggingOn=False, callbacks=callbacks)
    try:
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.setReal([real_vr(all_fmus["Multirotor"], "mass")], [-1.0])
        with pytest.raises(FMICallException) as failure:
            slave.exitInitializationMode()
        assert failure.value.status == FMI2_ERROR
        assert (FMI2_ERROR, "mass = -1.0 violates mass > 0") in messages
        with pytest.raises(FMICallException) as failure:
            slave.doStep(0.0, -0.01)
        assert failure.value.status == FMI2_ERROR
    finally:
        slave.freeInstance()


def test_simulate_with_the_fmu_cache_under_an_odd_folder_exits_0(tmp_path):
    cache = tmp_path / ODD / "cache"
    env = dict(os.environ, ROTORFMU_CACHE=str(cache))
    done = subprocess.run(
        ["rotorfmu", "simulate", "--stop-time", "0.2", "--out", str(tmp_path / "r.csv")],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert any(cache.rglob("*.so")), "the FMUs were not extracted under the odd folder"


# --- what travels in the FMU ------------------------------------------------------------


def test_every_fmu_carries_the_gate_source_and_its_python(all_fmus):
    gate = (ROOT / "rotorfmu" / "fmu_runtime" / "native" / "status_gate.c").read_bytes()
    for name, fmu in all_fmus.items():
        with zipfile.ZipFile(fmu) as archive:
            assert archive.read("sources/status_gate.c") == gate, name
            record = archive.read("resources/rotorfmu_python.txt").decode()
        library = next(line.split("=", 1)[1] for line in record.splitlines() if line.startswith("library="))
        assert Path(library).is_file(), f"{name}: {library}"


def test_the_gate_compiles_from_the_shipped_source_alone(all_fmus, tmp_path):
    cc = shutil.which("cc")
    assert cc
    with zipfile.ZipFile(all_fmus["Motors"]) as archive:
        archive.extract("sources/status_gate.c", tmp_path)
    out = tmp_path / "Motors.so"
    subprocess.run(
        [cc, "-shared", "-fPIC", "-O2", "-o", str(out), str(tmp_path / "sources" / "status_gate.c"), "-ldl"], check=True
    )
    assert out.stat().st_size > 0


def test_build_force_is_byte_reproducible(tmp_path):
    first = build.build_fmu("Motors", out_dir=tmp_path / "a", force=True).read_bytes()
    second = build.build_fmu("Motors", out_dir=tmp_path / "b", force=True).read_bytes()
    assert first == second


# --- an FMU exported from a user's object (export_component) -------------------------


@pytest.fixture(scope="module")
def exported_wind(tmp_path_factory):
    """GustRamp (tests/support/user_wind.py) exported, and unzipped under a folder named like 'hömé #1%'."""
    from support.user_wind import export_gust_ramp

    fmu = export_gust_ramp(tmp_path_factory.mktemp("export"))
    return fmu, extract(str(fmu), unzipdir=str(tmp_path_factory.mktemp("exported") / ODD))


def test_c_host_runs_an_exported_user_component(c_importer, exported_wind):
    """No LD_PRELOAD, logging off: the gate loads the exporting Python, and the wind is the object's."""
    from support.user_wind import wind

    fmu, folder = exported_wind
    vrs = [real_vr(fmu, f"wind[{i}]") for i in (1, 2, 3)]
    result = run_c(c_importer, folder, "GustRamp", "50", *[arg for vr in vrs for arg in ("-p", str(vr))])
    assert result.returncode == 0, result.stderr
    values = [float(line.split()[1]) for line in result.stdout.splitlines()]
    assert values == pytest.approx(wind(0.5), abs=1e-12)


def test_c_host_gets_an_exported_components_exception_with_logging_off(c_importer, exported_wind):
    fmu, folder = exported_wind
    x, wind = real_vr(fmu, "x[1]"), real_vr(fmu, "wind[1]")
    result = run_c(c_importer, folder, "GustRamp", "1", "-s", f"{x}=-1000", "-p", str(wind))
    assert result.returncode == 1
    assert "position x = -1000.0 m is outside the gust field (x >= -100 m)" in result.stderr


def test_c_host_bad_calls_to_an_exported_component_are_fmi2error(c_importer, exported_wind):
    result = run_c(c_importer, exported_wind[1], "GustRamp", "3", "-b")
    assert result.returncode == 0, result.stderr
    for h in ("-0.01", "0.0", "nan", "inf"):
        assert f"step size {h} is not a finite number > 0" in result.stderr
    assert "communication point 0.5 is not the FMU's time 0.0" in result.stderr
    assert "is not a live FMU state of this instance" in result.stderr
    assert "are not a serialised state of this FMU" in result.stderr


def test_an_exported_component_carries_the_gate(exported_wind):
    gate = (ROOT / "rotorfmu" / "fmu_runtime" / "native" / "status_gate.c").read_bytes()
    with zipfile.ZipFile(exported_wind[0]) as archive:
        names = set(archive.namelist())
        assert archive.read("sources/status_gate.c") == gate
    assert {"binaries/linux64/GustRamp.so", "binaries/linux64/pythonfmu-export.so", build.PYTHON_RECORD} <= names


def test_an_exported_components_fmu_state_holds_its_object(tmp_path):
    """CallCounter counts its calls: a restored (and a deserialised) state continues from the saved count."""
    from support.user_wind import export_gust_ramp

    fmu = export_gust_ramp(tmp_path, "CallCounter")
    md = read_model_description(str(fmu))
    wind = real_vr(fmu, "wind[1]")
    slave = FMU2Slave(
        guid=md.guid, unzipDirectory=extract(str(fmu)), modelIdentifier="CallCounter", instanceName="counter"
    )
    slave.instantiate(loggingOn=False)
    try:
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()

        def steps(t0, n):
            out = []
            for k in range(n):
                slave.doStep(t0 + 0.01 * k, 0.01)
                out.append(slave.getReal([wind])[0])
            return out

        steps(0.0, 3)
        state = slave.getFMUstate()
        serialised = slave.serializeFMUstate(state)
        first = steps(0.03, 2)
        slave.setFMUstate(state)
        again = steps(0.03, 2)
        slave.setFMUstate(slave.deSerializeFMUstate(serialised))
        once_more = steps(0.03, 2)
        assert first == again == once_more == [5.0, 6.0]  # start, 3 steps, then 2 more calls
        slave.freeFMUstate(state)
    finally:
        slave.terminate()
        slave.freeInstance()
