"""The study across its cells (rotorfmu.estimation.cells) and the stored results the README quotes."""

from pathlib import Path

import pandas as pd
import pytest

from rotorfmu.estimation import cells
from rotorfmu.estimation.report import box_plot, by_filter


def study(vehicle, gusts, mismatch, ours, theirs, failed_seed=None, fit_thrust=True):
    """A ``--filter both`` study's CSV table as the CLI writes it (by_filter applied), RMSEs given per trial."""
    rows = [
        {
            "seed": seed,
            "status": "ok",
            "reason": "",
            "vehicle": vehicle,
            "gusts": gusts,
            "filter": "both",
            "mismatch": mismatch,
            "fit_thrust": fit_thrust,
            **{f"rmse_{a}": r for a, r in zip("xyz", mine)},
            **{f"rotorpy_rmse_{a}": r for a, r in zip("xyz", other)},
        }
        for seed, (mine, other) in enumerate(zip(ours, theirs))
    ]
    if failed_seed is not None:
        rows.append({"seed": failed_seed, "status": "failed", "reason": "TrialFailed: FLY_AWAY"})
    return by_filter(pd.DataFrame(rows), "both")


@pytest.fixture
def csvs(tmp_path):
    a = study("crazyflie", "rotorpy", 0.05, [(0.1, 0.2, 0.6), (0.01, 0.02, 0.03)], [(0.7, 0.1, 0.9)] * 2, 2)
    b = study("crazyflie", "mil-f-8785c", 0.0, [(0.1, 0.1, 0.1)] * 3, [(0.4, 0.6, 0.2)] * 3)
    # an earlier run of a's setting, our calibration taking k_eta as given (its CSV has no fit_thrust column)
    c = study("crazyflie", "rotorpy", 0.05, [(0.9, 0.2, 0.6)] * 2, [(0.7, 0.1, 0.9)] * 2, 2).drop(columns="fit_thrust")
    paths = [tmp_path / "a.csv", tmp_path / "b.csv", tmp_path / "c.csv"]
    for frame, path in zip((a, b, c), paths):
        frame.to_csv(path, index=False)
    return paths


def test_the_cells_count_as_the_summary_does(csvs, tmp_path):
    rows = cells.collect(csvs[:2])
    assert len(rows) == 2 * 3 + 2 * 3  # a failed trial is a row of each filter's cell
    failed = rows[rows["status"] == "failed"]
    assert sorted(failed["filter"]) == ["ours", "rotorpy"] and set(failed["mismatch"]) == {0.05}
    table = cells.table(rows).set_index(["gusts", "mismatch", "filter"])
    # rotorpy gusts, ours: 5 of the 6 RMSEs of the two ok trials under 0.5, and the failed trial's 3 missed
    assert table.loc[("rotorpy", 0.05, "ours"), ["trials", "failed", "under"]].tolist() == [3, 1, 5]
    assert table.loc[("rotorpy", 0.05, "ours"), "fraction_under"] == pytest.approx(5 / 9)
    assert table.loc[("rotorpy", 0.05, "ours"), "worst_z"] == 0.6
    assert table.loc[("rotorpy", 0.05, "rotorpy"), "under"] == 2
    assert table.loc[("mil-f-8785c", 0.0, "rotorpy"), "fraction_under"] == pytest.approx(6 / 9)
    text = cells.markdown(cells.table(rows))
    assert (
        "| crazyflie | rotorpy | 0.05 | 5/9 = 55.6 % (median 0.055, 0.11, 0.32; worst 0.1, 0.2, 0.6; 1 failed)" in text
    )
    path = cells.figure(rows, "crazyflie", tmp_path / "cells.png")
    assert path.stat().st_size > 10_000


def test_an_earlier_run_with_k_eta_given_is_a_cell_of_its_own(csvs, tmp_path):
    rows = cells.collect(csvs)
    table = cells.table(rows).set_index(["gusts", "mismatch", "filter"])
    assert table.loc[("rotorpy", 0.05, cells.GIVEN), ["trials", "failed", "under"]].tolist() == [3, 1, 2]
    assert ("mil-f-8785c", 0.0, cells.GIVEN) not in table.index
    lines = cells.markdown(cells.table(rows)).splitlines()
    assert lines[0].endswith("| ours, k_η given |")
    assert lines[3].startswith("| crazyflie | rotorpy | 0.05 | 5/9") and lines[3].endswith("| 22.2 % |")
    assert cells.figure(rows, "crazyflie", tmp_path / "cells.png").stat().st_size > 10_000


def test_the_readmes_table_is_the_stored_results():
    """The README quotes the stored cells (cells.markdown of them, verbatim), and they meet the issue's targets."""
    rows = cells.stored()
    table = cells.table(rows)
    assert set(table["vehicle"]) == {"hummingbird", "crazyflie"} and (table["trials"] == 50).all()
    assert len(table[table["filter"] == "rotorpy"]) == 12  # 2 vehicles x 2 gust models x 3 mismatch levels
    readme = (Path(cells.__file__).parent / "README.md").read_text(encoding="utf-8")
    assert cells.markdown(table) in readme
    # the targets, RotorPy's gusts: >= 90 % without a mismatch, >= 80 % at 0.05 (our filter as it is)
    fraction = table.set_index(["vehicle", "gusts", "mismatch", "filter"])["fraction_under"]
    for vehicle in ("hummingbird", "crazyflie"):
        if (vehicle, "rotorpy", 0.0, "ours") in fraction.index:
            assert fraction[(vehicle, "rotorpy", 0.0, "ours")] >= 0.9, vehicle
        assert fraction[(vehicle, "rotorpy", 0.0, cells.GIVEN)] >= 0.9, vehicle
        if (vehicle, "rotorpy", 0.05, "ours") in fraction.index:
            assert fraction[(vehicle, "rotorpy", 0.05, "ours")] >= 0.8, vehicle


def test_a_long_title_is_wrapped_inside_the_figure(tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    frame = study("hummingbird", "rotorpy", 0.05, [(0.1, 0.2, 0.3)], [(0.5, 0.6, 0.7)])
    title = "Hummingbird, RotorPy gusts, mismatch 0.05, seeds 0-49: RMSEs < 0.5 m/s: ours 92.0 %, rotorpy 65.3 %"
    saved = []
    original = plt.Figure.savefig

    def keep(fig, *args, **kwargs):
        result = original(fig, *args, **kwargs)
        saved.append((fig.axes[0].title.get_window_extent(fig.canvas.get_renderer()), fig.bbox.width))
        saved.append(fig.axes[0].get_title())
        return result

    monkeypatch.setattr(plt.Figure, "savefig", keep)
    box_plot(frame, tmp_path / "long.png", title=title)
    (box, width), text = saved
    assert box.x0 >= 0 and box.x1 <= width
    assert text.count("\n") == 1 and text.replace("\n", " ") == title
