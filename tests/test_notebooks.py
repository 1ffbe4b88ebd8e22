"""The coursework notebooks run from top to bottom without error (their run time is printed),
show their figures as the docs site does, and say what they need.

They run as the docs build runs them (``docs/conf.py``, myst-nb): with the kernel's own
matplotlib backend (inline), so every figure is an ``image/png`` output of the page.
"""

import ast
import importlib.metadata
import re
import sys
import time
from pathlib import Path

import nbclient
import nbformat
import pytest

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"


def execute(name, folder):
    """Run notebook ``name`` with ``folder`` as its working directory; the executed notebook."""
    notebook = nbformat.read(NOTEBOOKS / f"{name}.ipynb", as_version=4)
    start = time.perf_counter()
    nbclient.NotebookClient(
        notebook, timeout=120, kernel_name="python3", resources={"metadata": {"path": str(folder)}}
    ).execute()
    print(f"{name}: {time.perf_counter() - start:.1f} s")
    errors = [o for c in notebook.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert not errors
    figures = [
        o for c in notebook.cells if c.cell_type == "code" for o in c.outputs if "image/png" in o.get("data", {})
    ]
    assert figures, f"{name} shows no figure"  # what its docs page shows
    return notebook


@pytest.fixture(autouse=True)
def inline_figures(monkeypatch):
    """The kernel picks its inline backend, as in the docs build (the tests' Agg would show none)."""
    monkeypatch.delenv("MPLBACKEND", raising=False)


@pytest.mark.parametrize(
    "name",
    [
        "01_hover_trim_and_linearisation",
        "02_lqr_design_and_margins",
        "03_controller_fmu_in_ssp",
        "05_estimation_and_lqg",
        "08_calibration_on_real_flights",
        "07_aerosonde",
    ],
)
def test_notebook_runs(name, tmp_path, monkeypatch):
    execute(name, tmp_path)


def test_wind_estimation_notebook_runs_its_study(tmp_path, monkeypatch):
    """Notebook 04: calibration, the UKF in the loop, a 4-trial study on 2 workers."""
    notebook = execute("04_wind_estimation_monte_carlo", tmp_path)
    text = "".join(o.get("text", "") for c in notebook.cells if c.cell_type == "code" for o in c.outputs)
    assert "4 trials (4 ok, 0 failed)" in text
    assert (tmp_path / "wind_ukf_mc.png").is_file()
    assert "one trial, both filters" in text  # the apples-to-apples section: RotorPy's filter on the same flight
    assert (tmp_path / "wind_ukf_cells_crazyflie.png").stat().st_size > 10_000


def test_design_sweep_notebook_runs_its_sweeps(tmp_path, monkeypatch):
    """Notebook 06: two sweeps of the circle (mass x kp_att, kp_att x kd_att) on one 2-worker cluster."""
    notebook = execute("06_design_sweep", tmp_path)
    text = "".join(o.get("text", "") for c in notebook.cells if c.cell_type == "code" for o in c.outputs)
    assert "12 runs in" in text and "9 runs in" in text and "{'ok': 12}" in text
    for name in ("06_mass_kp_att.png", "06_mass_lines.png", "06_attitude_gains.png"):
        assert (tmp_path / name).stat().st_size > 10_000


CORE = {re.split(r"[ ;<>=!\[]", r)[0].lower() for r in importlib.metadata.requires("rotorfmu") if "extra ==" not in r}
KERNEL = {"ipykernel", "ipython", "matplotlib-inline"}


def _distributions(notebook):
    """The distributions (lower case) a notebook's code imports, beyond the standard library and rotorfmu."""
    found = set()
    for cell in notebook.cells:
        if cell.cell_type != "code":
            continue
        for node in ast.walk(ast.parse(cell.source)):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else []
            if isinstance(node, ast.ImportFrom) and not node.level:
                names = [node.module]
            for top in {n.split(".")[0] for n in names} - set(sys.stdlib_module_names) - {"rotorfmu"}:
                found.update(d.lower() for d in importlib.metadata.packages_distributions()[top])
    return found


@pytest.mark.parametrize("path", sorted(NOTEBOOKS.glob("*.ipynb")), ids=lambda p: p.stem)
def test_every_notebook_says_what_it_needs(path):
    """Its first cell names what it imports beyond rotorfmu's own dependencies (notebook 02: RotorPy)."""
    notebook = nbformat.read(path, as_version=4)
    needs = notebook.cells[0].source.partition("**You need**")[2].lower()
    assert needs, f"{path.name}: no '**You need**' in its first cell"
    assert "ipykernel" in needs
    for distribution in _distributions(notebook) - CORE - KERNEL:
        assert distribution in needs, f"{path.name} imports {distribution} and does not say so"
