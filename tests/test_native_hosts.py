"""Native FMUs in hosts with no Python anywhere: the plain C importer (tests/c/importer.c) in a
bare environment, Ecos's C++ command-line host, and libcosim (C++), against our master.

Truth: the hover the FMUs start in, the twins' own messages for parameter errors and bad
calls, the resident set size of the host, and, for Ecos flying ``rotorfmu pack``'s archive
at the step it declares, RotorPy 3.0.0's flight of the circle and rotorfmu's default flight
(libcosim flies it in tests/test_libcosim.py).
"""

import math
import shutil
import subprocess
import zipfile

import pytest
from fmpy import extract, read_model_description
from fmpy.validation import validate_fmu
from lxml import etree

from rotorfmu.cosim import ssv
from rotorfmu.native import build as native_build
from support import flights
from test_ecos import SHORT, ecos_binaries, flies_the_circle, run_cli  # noqa: F401 - ecos_binaries is a fixture

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
NATIVE_SYSTEM = ROOT / "ssp" / "quadrotor_native.ssd"
ALL = tuple(native_build.MODELS)


@pytest.fixture(scope="module")
def unzipped(tmp_path_factory):
    root = tmp_path_factory.mktemp("native hosts")
    return {name: extract(str(native_build.build_native_fmu(name)), unzipdir=str(root / name)) for name in ALL}


def vr(directory, name):
    return next(v.valueReference for v in read_model_description(directory).modelVariables if v.name == name)


def run_c(c_importer, directory, name, *args):
    exe, env = c_importer
    return subprocess.run([str(exe), directory, name, *args], env=env, capture_output=True, text=True, timeout=120)


def test_every_native_fmu_runs_in_the_c_host_without_python(c_importer, unzipped):
    for name, directory in unzipped.items():
        outputs = [
            v for v in read_model_description(directory).modelVariables if v.causality == "output" and v.type == "Real"
        ]
        result = run_c(c_importer, directory, name, "100", "-p", str(outputs[0].valueReference))
        assert result.returncode == 0, f"{name}: {result.stderr}"
        assert math.isfinite(float(result.stdout.split()[-1])), name


def test_c_host_reads_the_hover_back_and_the_parameter_message(c_importer, unzipped):
    d = unzipped["Multirotor"]
    result = run_c(c_importer, d, "Multirotor", "100", *[a for i in range(1, 5) for a in ("-p", str(vr(d, f"q[{i}]")))])
    assert result.returncode == 0, result.stderr
    assert [float(line.split()[1]) for line in result.stdout.splitlines()] == pytest.approx([0, 0, 0, 1], abs=1e-12)
    result = run_c(c_importer, d, "Multirotor", "0", "-s", f"{vr(d, 'mass')}=-1.0", "-e")
    assert result.returncode == 0, result.stderr
    assert "mass = -1.0 violates mass > 0" in result.stderr


@pytest.mark.parametrize("name", ["Multirotor", "Motors", "IMU"])
def test_c_host_bad_calls_are_fmi2error_with_the_twins_messages(c_importer, unzipped, name):
    result = run_c(c_importer, unzipped[name], name, "3", "-b")
    assert result.returncode == 0, result.stderr
    for h in ("-0.01", "0.0", "nan", "inf"):
        assert f"step size {h} is not a finite number > 0" in result.stderr
    assert "communication point 0.5 is not the FMU's time 0.0" in result.stderr
    assert "is not a live FMU state of this instance" in result.stderr
    assert "are not a serialised state of this FMU" in result.stderr


def test_c_host_memory_stays_flat_over_1000_instances(c_importer, unzipped):
    result = run_c(c_importer, unzipped["Multirotor"], "Multirotor", "0", "-c", "1000")
    assert result.returncode == 0, result.stderr
    rss = [int(line.split()[-2]) for line in result.stdout.splitlines() if line.startswith("rss")]
    assert rss[1] - rss[0] < 256, f"resident set grew {rss[1] - rss[0]} kB from cycle 100 to 1000"


@pytest.fixture(scope="module")
def packed(tmp_path_factory):
    ssp = flights.pack(NATIVE_SYSTEM, tmp_path_factory.mktemp("native ssp") / "quadrotor_native.ssp")
    with zipfile.ZipFile(ssp) as z:
        sources = [c.get("source") for c in etree.fromstring(z.read("SystemStructure.ssd")).iter("{*}Component")]
        assert all(f"{name}.fmu" in " ".join(sources) for name in ("Multirotor", "Motors", "SE3Controller"))
    return ssp


def test_native_system_in_ecos_command_line_host_flies_the_circle_for_10_s(packed, ecos_binaries, tmp_path):  # noqa: F811
    times, positions = run_cli(ecos_binaries, packed, tmp_path / "cli", stop=10.0)
    flies_the_circle(times, positions, "quadrotor_native.ssd", t_final=9.99)


def test_native_system_in_ecos_without_a_parameter_set(packed, ecos_binaries, tmp_path):  # noqa: F811
    """No --parameterSet: the packed native FMUs start from the system's values (their start-values file)."""
    times, positions = run_cli(ecos_binaries, packed, tmp_path / "cli", parameter_set=None)
    flies_the_circle(times, positions, "quadrotor_native.ssd", t_final=SHORT - 0.01)


@pytest.fixture(scope="module")
def copy(packed, tmp_path_factory):
    """The packed vehicle: a copy of the native Multirotor that starts from the system's values."""
    root = tmp_path_factory.mktemp("packed copy")
    with zipfile.ZipFile(packed) as ssp:
        (root / "Multirotor.fmu").write_bytes(ssp.read("resources/Multirotor.fmu"))
        values = ssv.from_element(etree.fromstring(ssp.read("resources/parameters/vehicle.ssv")))
    return root / "Multirotor.fmu", extract(str(root / "Multirotor.fmu"), unzipdir=str(root / "unzipped")), values


def test_packed_native_copy_validates_links_libc_only_and_the_c_host_reads_its_values(copy, c_importer):
    fmu, directory, values = copy
    assert validate_fmu(str(fmu)) == []
    needed = subprocess.run(["ldd", f"{directory}/binaries/linux64/Multirotor.so"], capture_output=True, text=True)
    assert {line.split()[0].split(".so")[0] for line in needed.stdout.splitlines() if line.strip()} <= {
        "linux-vdso",
        "libm",
        "libc",
        "/lib64/ld-linux-x86-64",
    }
    reals = [p for p in values.parameters if isinstance(p.value, float)]
    result = run_c(
        c_importer, directory, "Multirotor", "0", *[a for p in reals for a in ("-p", str(vr(directory, p.name)))]
    )
    assert result.returncode == 0, result.stderr
    assert [float(line.split()[1]) for line in result.stdout.splitlines()] == [p.value for p in reals]


@pytest.mark.parametrize(
    "text, message",
    [
        (
            '{"mass": 0.5,}',
            'rotorfmu_start_values.json: entry "mass": byte 14: expected a variable name in double quotes',
        ),
        ('{"mas": 0.5}', 'rotorfmu_start_values.json: entry "mas": no such variable in Multirotor'),
        ('{"mass": true}', 'rotorfmu_start_values.json: entry "mass": a Real, so a number, not true or false'),
        ('{"num_rotors": 4.0}', 'entry "num_rotors": an Integer, so a whole number'),
        ('{"mass": "0.5"}', 'entry "mass": byte 10: a string, not a number, true or false'),
        ('{"x[1]": 0.5}', 'entry "x[1]": not a parameter or input of Multirotor'),
        ('{"mass": 0.5', "json: entry \"mass\": byte 13: expected ',' or '}' (the file ends)"),
        ('{"mass": -1.0}', "mass = -1.0 violates mass > 0"),  # a value read is checked as any other
    ],
)
def test_a_bad_start_values_file_is_one_fmi2error_line(copy, c_importer, tmp_path, text, message):
    # a folder name with a space and a percent sign: the importer percent-encodes the resource URI
    directory = shutil.copytree(copy[1], tmp_path / "a 100% copy")
    (directory / "resources" / "rotorfmu_start_values.json").write_text(text)
    result = run_c(c_importer, str(directory), "Multirotor", "0", "-e")
    assert result.returncode == 0, result.stderr
    errors = [line for line in result.stderr.splitlines() if "status 3" in line]
    assert len(errors) == 1 and message in errors[0], result.stderr
    if "json" in message:
        assert str(directory / "resources" / "rotorfmu_start_values.json") in errors[0]


def test_no_start_values_file_or_an_empty_one_keeps_the_table(copy, c_importer, tmp_path):
    directory = shutil.copytree(copy[1], tmp_path / "bare")
    mass = str(vr(str(directory), "mass"))
    (directory / "resources" / "rotorfmu_start_values.json").write_text('{"mass": 0.75, "num_rotors": 4}\n')
    assert run_c(c_importer, str(directory), "Multirotor", "0", "-p", mass).stdout.split() == [mass, "0.75"]
    built = read_model_description(str(native_build.build_native_fmu("Multirotor")))
    default = next(v.start for v in built.modelVariables if v.name == "mass")
    for text in (None, "{}", " { }\n"):
        target = directory / "resources" / "rotorfmu_start_values.json"
        target.unlink(missing_ok=True)
        if text is not None:
            target.write_text(text)
        result = run_c(c_importer, str(directory), "Multirotor", "0", "-p", mass)
        assert result.returncode == 0, result.stderr
        assert float(result.stdout.split()[1]) == float(default)
