"""One cache root: ``$ROTORFMU_CACHE``, else ``$XDG_CACHE_HOME/rotorfmu``, else ``~/.cache/rotorfmu``.

Every cache rotorfmu writes (extracted FMUs and archives, the compiled sweep, built FMUs
of an installed package) is under it, and an empty variable counts as unset: nothing
is ever written into the current folder but what the command was asked for.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from rotorfmu import build, paths
from rotorfmu.cosim import archive

VARIABLES = ("ROTORFMU_CACHE", "XDG_CACHE_HOME", "ROTORFMU_FMU_DIR", "ROTORFMU_MAX_EXTRACT_BYTES")


def files_under(folder):
    return sorted(p.relative_to(folder).as_posix() for p in Path(folder).rglob("*") if p.is_file())


@pytest.fixture
def clean(monkeypatch, tmp_path):
    """No cache variable set, HOME in ``tmp_path/home``; returns the environment for a child."""
    for name in VARIABLES:
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    return {k: v for k, v in os.environ.items() if k not in VARIABLES}


def run(args, cwd, env):
    """``python -m rotorfmu ARGS`` in ``cwd`` with exactly ``env``."""
    return subprocess.run(
        [sys.executable, "-m", "rotorfmu", *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=300
    )


def test_the_root_and_its_order(clean, tmp_path, monkeypatch):
    assert paths.cache_root() == tmp_path / "home" / ".cache" / "rotorfmu"
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert paths.cache_root() == archive.cache_root() == tmp_path / "xdg" / "rotorfmu"
    monkeypatch.setenv("ROTORFMU_CACHE", str(tmp_path / "mine"))
    assert paths.cache_root() == archive.cache_root() == tmp_path / "mine"


def test_empty_and_relative_variables(clean, tmp_path, monkeypatch):
    for name in ("ROTORFMU_CACHE", "XDG_CACHE_HOME", "ROTORFMU_FMU_DIR"):
        monkeypatch.setenv(name, "")
    assert paths.cache_root() == tmp_path / "home" / ".cache" / "rotorfmu"
    assert build.default_out_dir() == build.sources_dir() / "build"  # a checkout's fmus/build, not "."
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/cache")  # the XDG rule: only an absolute path counts
    assert paths.cache_root() == tmp_path / "home" / ".cache" / "rotorfmu"
    monkeypatch.setenv("ROTORFMU_MAX_EXTRACT_BYTES", " ")
    assert archive._limits() == archive.MAX_BYTES


def test_empty_variables_write_nothing_into_the_current_folder(clean, tmp_path):
    work = tmp_path / "work"
    work.mkdir()
    env = {**clean, "ROTORFMU_CACHE": "", "XDG_CACHE_HOME": "", "ROTORFMU_FMU_DIR": ""}
    result = run(["simulate", "--stop-time", "0.05", "--out", "r.csv"], work, env)
    assert result.returncode == 0, result.stderr
    assert files_under(work) == ["r.csv"]  # before: fmu/ and sweep/ here too
    cache = files_under(tmp_path / "home" / ".cache" / "rotorfmu")
    assert any(f.startswith("fmu/") for f in cache) and any(f.startswith("sweep/") for f in cache)


def test_xdg_cache_home_moves_the_extraction_cache_too(clean, tmp_path):
    work = tmp_path / "work"
    work.mkdir()
    result = run(
        ["simulate", "--stop-time", "0.05", "--out", "r.csv"], work, {**clean, "XDG_CACHE_HOME": str(tmp_path / "xdg")}
    )
    assert result.returncode == 0, result.stderr
    assert any(f.startswith("fmu/") for f in files_under(tmp_path / "xdg" / "rotorfmu"))
    assert not (tmp_path / "home" / ".cache").exists()  # before: the FMUs were extracted there
    shown = run(["cache"], work, {**clean, "XDG_CACHE_HOME": str(tmp_path / "xdg")})
    assert shown.stdout.splitlines()[0] == f"cache {tmp_path / 'xdg' / 'rotorfmu'}"
