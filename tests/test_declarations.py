"""Describing a system builds nothing: the ports come from the FMU scripts' declarations.

The system-description layer reads each FMU's ports from the variable table the FMU is
built from (:mod:`rotorfmu.declarations`); these tests check that those are the ports of
the built FMUs (their ``modelDescription.xml``, parsed by fmpy) and that
``python -m rotorfmu.systems`` regenerates ``ssp/`` with an empty FMU folder and an
empty cache, building and extracting nothing.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from rotorfmu import build, declarations
from rotorfmu.cosim.compare import xml_difference
from rotorfmu.cosim.fmu import load_model_description
from rotorfmu.systems.ports import Ports, ports

REPO = Path(__file__).resolve().parents[1]
SCRIPTS = sorted(build.fmu_scripts())


@pytest.mark.parametrize("name", [*SCRIPTS, build.sized_name("range_sensor", MAX_RAYS=3)])
def test_declared_ports_are_the_built_fmus(name):
    built = Ports.from_model_description(load_model_description(build.build_fmu(name))[1])
    declared = ports(name)
    assert declared.identifier == built.identifier == build.model_identifier(name)
    assert list(declared.variables.values()) == list(built.variables.values())
    assert declared.units == built.units


def test_a_script_name_and_its_identifier_are_one_declaration():
    assert declarations.fmu_class("multirotor") is declarations.fmu_class("Multirotor")
    assert declarations.script_path("motors") == build.fmu_scripts()["Motors"]


def test_regenerating_ssp_builds_and_extracts_no_fmu(tmp_path):
    """An empty FMU folder and cache: every ``ssp/`` file written, equal to the committed one; both stay empty."""
    fmus, cache, xdg, out = (tmp_path / n for n in ("fmus", "cache", "xdg", "ssp"))
    for folder in (fmus, cache, xdg, out):
        folder.mkdir()
    env = dict(os.environ, ROTORFMU_FMU_DIR=str(fmus), ROTORFMU_CACHE=str(cache), XDG_CACHE_HOME=str(xdg))
    run = subprocess.run(
        [sys.executable, "-m", "rotorfmu.systems", "--dir", str(out)], env=env, capture_output=True, text=True
    )
    assert run.returncode == 0, run.stderr
    written = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    committed = sorted(
        p.relative_to(REPO / "ssp").as_posix()
        for p in (REPO / "ssp").rglob("*")
        if p.is_file() and "native" not in p.name
    )
    assert written == committed
    assert sorted(run.stdout.split()) == sorted(str(out / name) for name in written)
    for name in written:
        assert xml_difference(REPO / "ssp" / name, out / name) is None, name
    assert list(fmus.iterdir()) == [], "an FMU was built"
    assert list(cache.iterdir()) == [], "an FMU was extracted"
    assert not (xdg / "rotorfmu").exists()
