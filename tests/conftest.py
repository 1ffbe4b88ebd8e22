import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)


@pytest.fixture
def instance(fmus):
    """``instance(name, **parameters)``: an FMU instance from the module's ``fmus`` fixture, freed after the test."""
    from support.fmi import Instance

    made = []

    def make(name, **parameters):
        made.append(Instance(fmus[name], **parameters))
        return made[-1]

    yield make
    for inst in made:
        inst.free()


@pytest.fixture(scope="session")
def c_importer(tmp_path_factory):
    """The C importer and the environment it runs in: a bare venv's python and Debian's
    /usr/bin first on PATH, no LD_PRELOAD (the status gate loads the FMU's Python itself)."""
    assert shutil.which("cc"), "the C importer test needs the system C compiler (cc)"
    folder = tmp_path_factory.mktemp("c")
    exe = folder / "importer"
    source = Path(__file__).resolve().parent / "c" / "importer.c"
    subprocess.run(["cc", "-O1", "-o", str(exe), str(source), "-ldl", "-lm"], check=True)
    bare = folder / "bare"
    subprocess.run([sys._base_executable, "-m", "venv", "--without-pip", str(bare)], check=True)
    env = {"PATH": f"/usr/bin:{bare / 'bin'}:/bin", "HOME": str(folder)}
    probe = subprocess.run(
        [str(bare / "bin" / "python"), "-c", "import pythonfmu"], env=env, capture_output=True, text=True
    )
    assert probe.returncode != 0, "the bare venv must not see pythonfmu or any other package"
    return exe, env
