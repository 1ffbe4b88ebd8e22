"""The coursework notebooks run from top to bottom without error (their run time is printed)."""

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
    return notebook


@pytest.mark.parametrize(
    "name",
    [
        "01_hover_trim_and_linearisation",
        "02_lqr_design_and_margins",
        "03_controller_fmu_in_ssp",
        "05_estimation_and_lqg",
        "07_aerosonde",
    ],
)
def test_notebook_runs(name, tmp_path, monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")
    execute(name, tmp_path)


def test_wind_estimation_notebook_runs_its_study(tmp_path, monkeypatch):
    """Notebook 04: calibration, the UKF in the loop, a 4-trial study on 2 workers."""
    monkeypatch.setenv("MPLBACKEND", "Agg")
    notebook = execute("04_wind_estimation_monte_carlo", tmp_path)
    text = "".join(o.get("text", "") for c in notebook.cells if c.cell_type == "code" for o in c.outputs)
    assert "4 trials (4 ok, 0 failed)" in text
    assert (tmp_path / "wind_ukf_mc.png").is_file()
    assert "one trial, both filters" in text  # the apples-to-apples section: RotorPy's filter on the same flight
    assert (tmp_path / "wind_ukf_cells_crazyflie.png").stat().st_size > 10_000


def test_design_sweep_notebook_runs_its_sweeps(tmp_path, monkeypatch):
    """Notebook 06: two sweeps of the circle (mass x kp_att, kp_att x kd_att) on one 2-worker cluster."""
    monkeypatch.setenv("MPLBACKEND", "Agg")
    notebook = execute("06_design_sweep", tmp_path)
    text = "".join(o.get("text", "") for c in notebook.cells if c.cell_type == "code" for o in c.outputs)
    assert "12 runs in" in text and "9 runs in" in text and "{'ok': 12}" in text
    for name in ("06_mass_kp_att.png", "06_mass_lines.png", "06_attitude_gains.png"):
        assert (tmp_path / name).stat().st_size > 10_000
