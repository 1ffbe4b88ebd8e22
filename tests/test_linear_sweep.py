"""Modes across forward speed, tracked by continuity."""

import numpy as np
import pytest

from rotorfmu.linear import linearize, trim
from rotorfmu.linear.analysis import plot_sweep, sweep


@pytest.fixture(scope="module")
def table():
    return sweep("hummingbird", np.linspace(0.0, 12.0, 10))


def test_ten_speeds_give_tracked_modes(table):
    assert sorted(table.speed.unique()) == pytest.approx(np.linspace(0.0, 12.0, 10))
    assert len(table) >= 10 and table.groupby("speed").size().min() == 16  # all real here
    assert set(table.columns) >= {"speed", "track", "mode", "label", "real", "imag", "damping"}


def test_each_row_is_an_eigenvalue_of_its_trim(table):
    row = table[table.speed == table.speed.max()]
    op = trim("hummingbird", velocity=(12.0, 0.0, 0.0))
    lam = np.linalg.eigvals(np.asarray(linearize("hummingbird", op).A))
    for s in row.real + 1j * row.imag:
        assert np.min(np.abs(lam - s)) < 1e-6


def test_tracks_move_continuously(table):
    # tracking, not sorting: a track's step between neighbouring speeds is small
    for _, rows in table.groupby("track"):
        steps = np.abs(np.diff((rows.real + 1j * rows.imag).to_numpy()))
        assert steps.max() < 0.3


def test_integrators_have_no_damping(table):
    integrators = table[table.real == 0.0]
    assert len(integrators) == 6 * 10 and integrators.damping.isna().all()


def test_untrimmable_speeds_are_left_out_with_a_warning():
    with pytest.warns(UserWarning, match=r"no trim at 1 speed\(s\) \[40.0\]"):
        table = sweep("hummingbird", [0.0, 40.0])
    assert table.speed.unique().tolist() == [0.0]


def test_plot_has_a_legend(table, tmp_path):
    fig = plot_sweep(table, title="hummingbird")
    legend = fig.axes[0].get_legend()
    assert legend is not None and any("vz" in t.get_text() for t in legend.get_texts())
    fig.savefig(tmp_path / "sweep.png")


def test_direction_and_wind_set_the_trim():
    sideways = sweep("hummingbird", [4.0], direction=(0.0, 2.0, 0.0))
    assert sideways.roll_deg.iloc[0] < -1.0 and abs(sideways.pitch_deg.iloc[0]) < 1e-6  # leaning into +y
    headwind = sweep("hummingbird", [0.0], wind=(-4.0, 0.0, 0.0))
    forward = sweep("hummingbird", [4.0])
    np.testing.assert_allclose(np.sort(headwind.real), np.sort(forward.real), atol=1e-9)  # airspeed is what counts
