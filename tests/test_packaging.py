"""Packaging: one version, the shipped systems, and the FMU folder they name.

The installed wheel itself is exercised by ``.ci/install_smoke.sh`` (a fresh venv, an
empty folder); these tests check, in the checkout, what that relies on.
"""

import glob
import os
import subprocess
import sys
import zipfile
from importlib.metadata import version
from pathlib import Path

import pytest

import rotorfmu
from rotorfmu import build
from rotorfmu.paths import default_system, shipped_fmu_dir, systems_dir
from rotorfmu.provision import build_on_demand

tomllib = pytest.importorskip("tomllib")  # the standard library from Python 3.11 on
REPO = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))


def test_version_has_one_source():
    assert "version" not in PYPROJECT["project"] and "version" in PYPROJECT["project"]["dynamic"]
    assert PYPROJECT["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "rotorfmu.__version__"}
    out = subprocess.run([sys.executable, "-m", "rotorfmu", "--version"], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == f"rotorfmu {rotorfmu.__version__}"
    assert version("rotorfmu") == rotorfmu.__version__


def test_systems_dir_is_the_repositorys_ssp():
    assert (REPO / "rotorfmu" / "ssp").is_symlink()
    assert systems_dir() == (REPO / "ssp").resolve()
    assert default_system() == (REPO / "ssp" / "quadrotor.ssd").resolve()
    assert shipped_fmu_dir() == (REPO / "fmus" / "build").resolve()


def _shipped_data():
    """The files under rotorfmu/ that the package-data patterns select (as setuptools globs them)."""
    shipped = set()
    for package, patterns in PYPROJECT["tool"]["setuptools"]["package-data"].items():
        folders = [REPO / "rotorfmu"] if package == "*" else [REPO / package.replace(".", "/")]
        if package == "*":
            folders = sorted({p.parent for p in (REPO / "rotorfmu").rglob("__init__.py")})
        for folder in folders:
            for pattern in patterns:
                shipped |= {(folder / p).relative_to(REPO) for p in glob.glob(pattern, root_dir=folder, recursive=True)}
    return shipped


def test_package_data_ships_every_data_file():
    """Every file the package needs besides its modules (systems, FMU scripts, C sources) ships."""
    needed = set()
    for folder, _, files in os.walk(REPO / "rotorfmu", followlinks=True):  # rotorfmu/ssp is a link
        for name in files:
            relative = (Path(folder) / name).relative_to(REPO)
            if (
                Path(name).suffix not in (".py", ".pyc")
                and name != "README.md"
                and "build" not in relative.parts
                and "__pycache__" not in relative.parts
            ):
                needed.add(relative)
    for script in (REPO / "fmus").glob("*_fmu.py"):
        needed.add(Path("rotorfmu", "fmu_scripts", script.name))
    assert any(p.parts[1] == "ssp" for p in needed) and any(p.parts[1] == "native" for p in needed)
    missing = needed - _shipped_data()
    assert not missing, sorted(map(str, missing))


def test_the_shipped_systems_fmu_folder_stands_for_rotorfmus(tmp_path, monkeypatch):
    monkeypatch.setenv("ROTORFMU_FMU_DIR", str(tmp_path))
    named = shipped_fmu_dir() / "Motors.fmu"
    built = build_on_demand(named)
    assert built == tmp_path / "Motors.fmu" == build.fmu_path("Motors") and built.is_file()
    with zipfile.ZipFile(built) as fmu:
        notices = fmu.read(build.LICENSE_ENTRY).decode()
    assert notices == (REPO / "LICENSE").read_text() and "pythonfmu" in notices and "MIT License" in notices
    stranger = shipped_fmu_dir() / "NotOurs.fmu"
    assert build_on_demand(stranger) == stranger
    native = build_on_demand(shipped_fmu_dir() / "native" / "Motors.fmu")
    assert native == tmp_path / "native" / "Motors.fmu" and native.is_file()
