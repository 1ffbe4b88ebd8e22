"""Smoke test of an installed rotorfmu, run from an empty folder by ``.ci/install_smoke.sh``.

Checks that the rotorfmu imported is the installed one (not a checkout), then runs the
command line (``--version``, ``build``, ``simulate`` of the default system, ``pack``,
``linearize``, ``montecarlo`` with two trials), a native FMU built from the shipped C
sources, and the RotorPy-style ``Environment``.
Prints one line per check and a summary (worded so that it is not read as the test
suite's closing line); exits non-zero on any failure.
"""

import csv
import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import rotorfmu

CHECKS = []


def check(function):
    CHECKS.append(function)
    return function


def rotorfmu_cli(*args):
    """Run the installed ``rotorfmu`` script; return its stdout, raise on a non-zero exit."""
    result = subprocess.run(["rotorfmu", *map(str, args)], capture_output=True, text=True)
    if result.returncode != 0:
        raise AssertionError(
            f"rotorfmu {' '.join(map(str, args))} exited {result.returncode}: {result.stderr.strip()[-2000:]}"
        )
    return result.stdout


@check
def installed_not_checkout():
    package = Path(rotorfmu.__file__).resolve().parent
    assert "site-packages" in package.parts, f"rotorfmu imported from {package}, not an installed package"
    assert not (package.parent / "pyproject.toml").exists(), f"{package} is a source checkout"
    shipped = package / "ssp"
    assert not shipped.is_symlink() and (shipped / "quadrotor.ssd").is_file(), f"{shipped}: the systems do not ship"


@check
def version():
    from importlib.metadata import version as distribution_version

    out = rotorfmu_cli("--version").strip()
    assert out == f"rotorfmu {rotorfmu.__version__}", out
    assert distribution_version("rotorfmu") == rotorfmu.__version__


@check
def build():
    rotorfmu_cli("build")
    from rotorfmu.build import default_out_dir, fmu_scripts

    built = sorted(p.stem for p in default_out_dir().glob("*.fmu"))
    assert built == sorted(fmu_scripts()), f"built {built}, expected {sorted(fmu_scripts())}"


@check
def native_fmu():
    from rotorfmu.paths import shipped_fmu_dir
    from rotorfmu.provision import build_on_demand

    built = build_on_demand(shipped_fmu_dir() / "native" / "Motors.fmu")
    assert built.is_file() and "site-packages" not in built.parts, built


@check
def simulate_default_system():
    rotorfmu_cli("simulate")
    with open("results.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert len(rows) - 1 == 1001, f"results.csv has {len(rows) - 1} rows, expected 1001"
    assert Path("results.png").stat().st_size > 10_000, "results.png missing or empty"


@check
def pack():
    from rotorfmu.paths import systems_dir

    rotorfmu_cli("pack", systems_dir() / "quadrotor_plant.ssd", "--out", "plant.ssp")
    names = zipfile.ZipFile("plant.ssp").namelist()
    assert "SystemStructure.ssd" in names and any(n.endswith(".fmu") for n in names), names
    out = rotorfmu_cli("simulate", "plant.ssp", "--stop-time", "0.5", "--out", "plant.csv")
    assert "plant.ssp" in out, out


@check
def linearize():
    result = json.loads(rotorfmu_cli("linearize", "--json"))
    assert result["controllable_rank"] == len(result["states"]) == 16, result["controllable_rank"]


@check
def montecarlo():
    rotorfmu_cli(
        "montecarlo",
        "wind-ukf",
        "--trials",
        "2",
        "--seed",
        "1",
        "--workers",
        "1",
        "--out",
        "mc.csv",
        "--plot",
        "mc.png",
    )
    with open("mc.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) >= 2, f"mc.csv has {len(rows)} rows"


@check
def environment():
    import numpy as np

    from rotorfmu import Environment, Multirotor, SE3Control
    from rotorfmu.trajectories import HoverTraj
    from rotorfmu.vehicles import crazyflie

    hover = np.sqrt(crazyflie["mass"] * 9.81 / (4 * crazyflie["k_eta"]))
    start = {
        "x": np.zeros(3),
        "v": np.zeros(3),
        "q": np.array([0, 0, 0, 1.0]),
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(4, hover),
    }
    sim = Environment(
        vehicle=Multirotor(crazyflie, initial_state=start), controller=SE3Control(crazyflie), trajectory=HoverTraj()
    )
    result = sim.run(t_final=1.0)
    assert abs(result["time"][-1] - 1.0) < 0.011, result["time"][-1]
    assert np.abs(result["state"]["x"]).max() < 1e-3, "hover drifted"


def main():
    assert not any(Path.cwd().iterdir()), f"run from an empty folder, not {Path.cwd()}"
    print(f"rotorfmu {rotorfmu.__version__} from {Path(rotorfmu.__file__).parent} in {Path.cwd()}")
    passed = failed = 0
    for function in CHECKS:
        try:
            function()
        except Exception as error:  # report every check, then fail
            failed += 1
            print(f"FAIL {function.__name__}: {type(error).__name__}: {error}", flush=True)
        else:
            passed += 1
            print(f"ok   {function.__name__}", flush=True)
    print(f"install smoke test: {passed} of {passed + failed} checks ok")
    return 1 if failed else 0


if __name__ == "__main__":
    os.environ.setdefault("MPLBACKEND", "Agg")
    sys.exit(main())
