"""The FMU runtime on its own: the variable table, and toy FMUs built through rotorfmu.build."""

import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from rotorfmu import build
from rotorfmu.fmu_runtime import INPUT, OUTPUT, PARAMETER, Table, boolean, integer, matrix, real, vector

README = Path(__file__).resolve().parents[1] / "fmus" / "README.md"


def test_table_orders_value_references_and_slices_vectors():
    table = Table(
        [
            real("k", PARAMETER, "gain", "1", start=2.0),
            *matrix(real, "r", 2, 3, PARAMETER, "positions", "m", start=[[1, 2, 3], [4, 5, 6]]),
            integer("n", PARAMETER, "count", start=3),
            *vector(real, "u", 3, INPUT, "input", "m"),
            boolean("on", PARAMETER, "switch", start=True),
            *vector(real, "y", 3, OUTPUT, "output", "m", depends=("u[{i}]",)),
            *vector(real, "z", 2, OUTPUT, "sum", "m", depends=("u",)),
            real("s", OUTPUT, "state", "m"),
        ]
    )
    assert [v.name for v in table.variables[:8]] == [
        "k",
        "r[1,1]",
        "r[1,2]",
        "r[1,3]",
        "r[2,1]",
        "r[2,2]",
        "r[2,3]",
        "n",
    ]
    assert table.slots["k"] == 0 and table.slots["r"] == slice(1, 7) and table.slots["u"] == slice(8, 11)
    assert table.starts()[1:7] == [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    assert table.variables[7].variability == "fixed" and table.variables[11].variability == "fixed"
    assert table.variables[8].variability == "continuous" and table.variables[8].initial is None
    y2 = table.index["y[2]"]
    assert table.dependencies[y2] == (table.index["u[2]"],)
    assert table.dependencies[table.index["z[1]"]] == (8, 9, 10)
    assert table.dependencies[table.index["s"]] == ()
    assert table.feedthrough == frozenset(range(12, 17))
    assert table.writable["Real"] == frozenset(range(0, 7)) | {8, 9, 10}


@pytest.mark.parametrize(
    "variables, message",
    [
        (lambda: [real("x y", PARAMETER, "bad", "m")], "not a structured FMI name"),
        (lambda: [real("a", PARAMETER, "a", "m"), real("a", PARAMETER, "again", "m")], "appears twice"),
        (
            lambda: [real("u[1]", INPUT, "u", "m"), real("k", PARAMETER, "k", "1"), real("u[2]", INPUT, "u", "m")],
            "not contiguous",
        ),
        (lambda: [real("y", OUTPUT, "y", "m", depends=("nothing",))], "not in the table"),
        (lambda: [real("k", PARAMETER, "k", "1"), real("y", OUTPUT, "y", "m", depends=("k",))], "not an input"),
    ],
    ids=["name", "twice", "contiguous", "unknown dependency", "parameter dependency"],
)
def test_table_refuses_bad_declarations(variables, message):
    with pytest.raises(ValueError, match=message):
        Table(variables())


def test_integer_variable_has_no_unit():
    with pytest.raises(ValueError, match="only Real variables have a unit"):
        from rotorfmu.fmu_runtime.table import Variable

        Variable("n", "Integer", PARAMETER, "count", unit="m")


@pytest.fixture
def toy_sources(tmp_path, monkeypatch):
    folder = tmp_path / "fmus"
    folder.mkdir()
    monkeypatch.setenv("ROTORFMU_FMU_SOURCES", str(folder))
    return folder


def readme_example():
    return README.read_text().split("## Writing another FMU")[1].split("```python")[1].split("```")[0]


def test_readme_example_builds_validates_and_runs(toy_sources):
    (toy_sources / "gain_fmu.py").write_text(readme_example())
    reports = []
    paths = build.build_all(report=lambda name, path, built: reports.append((name, built)))
    assert paths == {"Gain": toy_sources / "build" / "Gain.fmu"}
    stamp = paths["Gain"].stat().st_mtime_ns
    assert build.build_all(report=lambda name, path, built: reports.append((name, built))) == paths
    assert reports == [("Gain", True), ("Gain", False)] and paths["Gain"].stat().st_mtime_ns == stamp
    (toy_sources / "gain_fmu.py").write_text(readme_example() + "\n# changed\n")
    assert not build.is_up_to_date("Gain")
    assert validate_fmu(str(paths["Gain"])) == []
    result = simulate_fmu(str(paths["Gain"]), stop_time=0.02, output_interval=0.01, start_values={"u[2]": 1.5})
    assert list(result[-1])[1:] == [0.0, 3.0, 0.0]
    md = read_model_description(str(paths["Gain"]))
    deps = {u.variable.name: [v.name for v in u.dependencies] for u in md.outputs}
    assert deps == {"y[1]": ["u[1]"], "y[2]": ["u[2]"], "y[3]": ["u[3]"]}


BROKEN = '''
from rotorfmu_fmu_runtime import OUTPUT, TableSlave, real


class Broken(TableSlave):
    """An FMU whose getReal raises past the runtime, as a bug would."""
    VARIABLES = [real("y", OUTPUT, "output", "m")]

    def step(self, t, h):
        pass

    def get_real(self, vrs):
        raise RuntimeError("boom")
'''

HOST = """
import sys
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
path = sys.argv[1]
md = read_model_description(path)
s = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier="Broken", instanceName="b")
s.instantiate(loggingOn=False)
s.setupExperiment(startTime=0.0)
s.enterInitializationMode()
s.exitInitializationMode()
try:
    s.getReal([0])
except FMICallException as e:
    print("status", e.status)
try:
    s.doStep(0.0, 0.01)
except FMICallException as e:
    print("then", e.status)
s.freeInstance()
print("host alive")
"""


def test_an_exception_escaping_into_pythonfmu_is_fatal_but_does_not_crash_the_host(toy_sources, tmp_path):
    (toy_sources / "broken_fmu.py").write_text(textwrap.dedent(BROKEN))
    path = build.build_fmu("Broken")
    result = subprocess.run([sys.executable, "-c", HOST, str(path)], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.split("\n")
    # the fatal message reaches fmpy's default logger although logging is off
    assert any(line.startswith("[FATAL]") and "boom" in result.stdout for line in lines)
    assert [line for line in lines if line.startswith(("status", "then", "host"))] == [
        "status 4",
        "then 4",
        "host alive",
    ]


SHARED = """
import sys
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
simulate_fmu(sys.argv[1], stop_time=0.01, output_interval=0.01)  # its extraction is deleted afterwards
md = read_model_description(sys.argv[2])
s = FMU2Slave(guid=md.guid, unzipDirectory=extract(sys.argv[2]), modelIdentifier="Multirotor", instanceName="m")
s.instantiate()
s.setupExperiment(startTime=0.0)
s.enterInitializationMode()
s.exitInitializationMode()
s.doStep(0.0, 0.01)
s.terminate()
s.freeInstance()
print("ok")
"""


def test_fmus_share_modules_even_after_the_first_fmus_folder_is_deleted(toy_sources, tmp_path):
    """Gain imports a few runtime modules from a folder fmpy then deletes; Multirotor needs more."""
    (toy_sources / "gain_fmu.py").write_text(readme_example())
    gain = build.build_fmu("Gain")
    env = {k: v for k, v in __import__("os").environ.items() if k != "ROTORFMU_FMU_SOURCES"}
    multirotor = subprocess.run(
        [
            sys.executable,
            "-c",
            "from rotorfmu import build; import sys; print(build.build_fmu('Multirotor', sys.argv[1]))",
            str(tmp_path / "out"),
        ],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    result = subprocess.run(
        [sys.executable, "-c", SHARED, str(gain), multirotor], capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "ok"


SCALED = '''
from rotorfmu_fmu_runtime import INPUT, OUTPUT, TableSlave, real
from rotorfmu_models.toy_gain import gain


class Scaled(TableSlave):
    """y = gain(u), the equation living in the vendored models."""
    VARIABLES = [real("u", INPUT, "input", "1"), real("y", OUTPUT, "output", "1", depends=("u",))]

    def step(self, t, h):
        pass

    def update_outputs(self):
        self.values[1] = gain(self.values[0])
'''

TWO_BUILDS = """
import sys
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
outputs = []
slaves = []
for path in sys.argv[1:]:
    md = read_model_description(path)
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier="Scaled", instanceName=path)
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    slaves.append(s)
for s in slaves:  # both alive at once, each set and read after the other was loaded
    s.setReal([0], [2.0])
    outputs.append(s.getReal([1])[0])
for s in slaves:
    s.terminate()
    s.freeInstance()
print(outputs)
"""


def test_two_builds_with_different_equations_run_side_by_side(toy_sources, tmp_path, monkeypatch):
    """An old FMU beside a fresh one: each runs the equations it was built with."""
    (toy_sources / "scaled_fmu.py").write_text(SCALED)
    paths = []
    for k in (3.0, 5.0):
        models = tmp_path / f"models_{k:g}"
        shutil.copytree(build.MODELS, models)
        (models / "toy_gain.py").write_text(f"def gain(u):\n    return {k!r} * u\n")
        monkeypatch.setattr(build, "MODELS", models)
        paths.append(build.build_fmu("Scaled", out_dir=tmp_path / f"out_{k:g}"))
    result = subprocess.run(
        [sys.executable, "-c", TWO_BUILDS, *map(str, paths)], capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().splitlines()[-1] == "[6.0, 10.0]"
