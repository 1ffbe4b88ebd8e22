"""Every FMU in hosts nobody here wrote the FMU for: a plain C host without LD_PRELOAD,
logging off and Debian's /usr/bin first on PATH; fmpy with logging off; paths with
non-ASCII and URI-special characters.

Truth: the hover the FMUs start in (quaternion w = 1), the parameter checks' own
messages, FMI's rules on step sizes and FMU states, the resident set size of the host.
"""

import math
import os
import re
import shlex
import shutil
import subprocess
import sys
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
def all_fmus():
    # the shared build folder: builds are reproducible to the byte (test_build_force_is_byte_reproducible), so a private
    # folder would only build every FMU once more
    return build.build_all()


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


# --- README's "Using the FMUs in another tool", as written -----------------------------

README = (ROOT / "README.md").read_text()
EMPTY = {"PATH": "/usr/bin:/bin"}  # env -i PATH=/usr/bin:/bin


def test_readme_c_host_in_an_empty_environment_runs_every_fmu(c_importer, all_fmus, odd_unzipped):
    """README: no LD_PRELOAD, no Python on PATH, nothing else in the environment."""
    assert "under `env -i PATH=/usr/bin:/bin`" in README and f"Measured on all {len(all_fmus)}" in README
    exe, _ = c_importer
    for name in all_fmus:
        result = subprocess.run(
            [str(exe), odd_unzipped[name], name, "20", "-l"], env=EMPTY, capture_output=True, text=True, timeout=120
        )
        assert result.returncode == 0, f"{name}: {result.stderr}"
        assert f"started Python 3.{sys.version_info[1]} from " in result.stderr, name


FMPY_RUN = """
import sys
from fmpy import read_model_description, simulate_fmu

for path in sys.argv[1:]:
    md = read_model_description(path)
    outputs = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    result = simulate_fmu(path, stop_time=0.1, output_interval=0.01, output=outputs)
    print(md.coSimulation.modelIdentifier, len(result), *(repr(float(result[o][-1])) for o in outputs))
"""


def test_readme_fmpy_in_debians_python_runs_every_fmu(all_fmus):
    """Another interpreter than the builder's (Debian's /usr/bin/python3.11, its own libpython and
    standard library) hosts the FMUs through fmpy; fmpy and its packages are the test interpreter's,
    on PYTHONPATH (same CPython ABI, 3.11). The outputs are the builder's own run of the same FMUs."""
    debian = Path("/usr/bin/python3.11")
    if not debian.is_file() or sys.version_info[:2] != (3, 11):
        pytest.skip("needs Debian's Python 3.11 beside a CPython 3.11 test interpreter")
    assert "fmpy in Debian's Python\n3.11.2" in README
    site = str(Path(fmpy_file()).parents[1])
    paths = [str(p) for p in all_fmus.values()]
    env = {"PATH": "/usr/bin:/bin", "HOME": str(ROOT), "PYTHONPATH": site}
    theirs = subprocess.run([str(debian), "-c", FMPY_RUN, *paths], env=env, capture_output=True, text=True, timeout=300)
    assert theirs.returncode == 0, theirs.stderr
    assert "3.11.2" in subprocess.run([str(debian), "--version"], capture_output=True, text=True).stdout
    ours = subprocess.run([sys.executable, "-c", FMPY_RUN, *paths], capture_output=True, text=True, timeout=300)
    assert ours.returncode == 0, ours.stderr
    assert theirs.stdout.split() == ours.stdout.split()
    assert len(theirs.stdout.splitlines()) == len(all_fmus)


def fmpy_file():
    import fmpy

    return fmpy.__file__


def test_readme_recipe_runs_an_fmu_built_without_the_gate(c_importer, tmp_path, monkeypatch):
    """No C compiler at build time: no gate, so a C host fails as README says, and README's recipe runs it."""
    monkeypatch.setenv("CC", "/nonexistent/cc")
    with pytest.warns(UserWarning, match="built without the status gate"):
        fmu = build.build_fmu("Motors", out_dir=tmp_path / "nogate", force=True)
    unzipped = extract(str(fmu), unzipdir=str(tmp_path / "motors"))
    exe, _ = c_importer
    command = [str(exe), str(unzipped), "Motors", "20", "-p", str(first_real_output(fmu).valueReference)]
    bare = subprocess.run(command, env=EMPTY, capture_output=True, text=True, timeout=120)
    assert bare.returncode != 0 and "undefined symbol" in bare.stderr
    recipe = re.search(r"```\n(VENV=.*?)\n```", README, re.S).group(1)
    script = recipe.replace("/path/to/the/venv/that/built/it", sys.prefix).replace(
        "your-fmi-tool Motors.fmu", " ".join(shlex.quote(c) for c in command)
    )
    result = subprocess.run(["bash", "-c", script], env=EMPTY, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert float(result.stdout.split()[1]) == pytest.approx(1788.5505426121624, rel=1e-12)  # the hover speed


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
            assert archive.read(build.GATE_ENTRY) == gate, name
            record = archive.read("resources/rotorfmu_python.txt").decode()
        library = next(line.split("=", 1)[1] for line in record.splitlines() if line.startswith("library="))
        assert Path(library).is_file(), f"{name}: {library}"


def test_the_gate_compiles_from_the_shipped_source_alone_and_runs(c_importer, all_fmus, tmp_path):
    """The gate's source in documentation/ (not sources/: alone it is no FMU) rebuilds the shipped binary."""
    cc = shutil.which("cc")
    assert cc
    unzipped = Path(extract(str(all_fmus["Motors"]), unzipdir=str(tmp_path / "motors")))
    binary = unzipped / "binaries" / "linux64" / "Motors.so"
    binary.unlink()
    subprocess.run(
        [cc, "-shared", "-fPIC", "-O2", "-o", str(binary), str(unzipped / build.GATE_ENTRY), "-ldl"], check=True
    )
    result = run_c(c_importer, str(unzipped), "Motors", "10", "-l")
    assert result.returncode == 0, result.stderr
    assert "status_gate: started Python" in result.stderr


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
        assert archive.read(build.GATE_ENTRY) == gate
    assert {"binaries/linux64/GustRamp.so", "binaries/linux64/pythonfmu-export.so", build.PYTHON_RECORD} <= names


VENV_ONLY = "def gust(t):\n    return 0.5 + 0.25 * t\n"
USER_MODULE = """import numpy as np

import gustlib


class VenvGust:
    def update(self, t, position):
        return np.array([gustlib.gust(t), 0.0, 0.0])
"""
EXPORT = """import sys
sys.path.insert(0, sys.argv[1])
from user_gust import VenvGust
from rotorfmu.frontend.export_component import export_component
print(export_component(VenvGust(), "wind", sys.argv[2]))
"""


def test_an_exported_component_finds_the_packages_of_the_venv_that_exported_it(c_importer, tmp_path):
    """A wind whose module imports ``gustlib``, a package only the exporting venv has: the C host's gate
    starts the base interpreter, and the FMU adds the venv's site-packages it recorded."""
    venv = tmp_path / "venv"
    subprocess.run(
        [sys._base_executable, "-m", "venv", "--system-site-packages", "--without-pip", str(venv)], check=True
    )
    site = next((venv / "lib").glob("python3.*/site-packages"))
    (site / "rotorfmu_checkout.pth").write_text(f"{ROOT}\n")  # rotorfmu as an editable install would put it
    (site / "gustlib").mkdir()
    (site / "gustlib" / "__init__.py").write_text(VENV_ONLY)
    base = subprocess.run([sys._base_executable, "-c", "import gustlib"], capture_output=True, text=True)
    assert "No module named 'gustlib'" in base.stderr  # the base interpreter does not see it
    (tmp_path / "user").mkdir()
    (tmp_path / "user" / "user_gust.py").write_text(USER_MODULE)
    exported = subprocess.run(
        [str(venv / "bin" / "python"), "-c", EXPORT, str(tmp_path / "user"), str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert exported.returncode == 0, exported.stderr
    fmu = Path(exported.stdout.split()[-1])
    with zipfile.ZipFile(fmu) as archive:
        record = archive.read("resources/rotorfmu_site.txt").decode()
    assert f"site={site}" in record.splitlines()
    folder = extract(str(fmu), unzipdir=str(tmp_path / "unzipped"))
    exe, _ = c_importer
    result = subprocess.run(
        [str(exe), str(folder), "VenvGust", "50", "-p", str(real_vr(fmu, "wind[1]"))],
        env={"PATH": "/usr/bin:/bin"},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert float(result.stdout.split()[1]) == pytest.approx(0.5 + 0.25 * 0.5, abs=1e-12)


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
