"""What ``rotorfmu simulate`` writes for a multirotor: the rotors it has, and a figure of what the system holds.

Truth: the vehicle's rotor count (4 for the Crazyflie, 6 for the hexarotor), the
hover speed the rotors turn about, the benchmark circle (radius 1.5 m, centre 0).
"""

import re

import numpy as np
import pytest

from rotorfmu.cosim import Results, simulate
from rotorfmu.cosim.ssd import write_ssd
from rotorfmu.systems.plots import quadrotor_panels, top_view
from rotorfmu.systems.ports import PER_ROTOR
from rotorfmu.systems.repository import closed_loop_quadrotor
from support.cli import REPO, rotorfmu

ELEMENT = re.compile(r"^\w+\.(\w+)\[(\d+)\]$")


def per_rotor(names):
    """``{component.base: [indices]}`` of the per-rotor columns."""
    found = {}
    for name in names:
        m = ELEMENT.match(name)
        if m and m[1] in PER_ROTOR:
            found.setdefault(name.rpartition("[")[0], []).append(int(m[2]))
    return found


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    """The default system over 4 s (a whole lap of the circle), its CSV and figure."""
    folder = tmp_path_factory.mktemp("default")
    result = rotorfmu("simulate", "--stop-time", "4", "--out", "q.csv", "--plot", "q.png", cwd=folder)
    assert result.returncode == 0, result.stderr
    return Results.read_csv(folder / "q.csv"), folder / "q.png"


def test_the_quadrotors_csv_has_four_rotors_not_eight_slots(default_run):
    results, _ = default_run
    columns = per_rotor(results.names)
    assert set(columns) == {
        "motors.rotor_speeds",
        "motors.rotor_speeds_dot",
        "controller.cmd_motor_speeds",
        "controller.cmd_motor_thrusts",
    }
    assert all(indices == [1, 2, 3, 4] for indices in columns.values()), columns
    assert len(results.names) == 98  # 114 before: 16 columns of rotors 5-8 the Crazyflie does not have
    speeds = np.column_stack([results[f"motors.rotor_speeds[{i}]"] for i in (1, 2, 3, 4)])
    assert np.all((speeds > 1500) & (speeds < 2200))  # about the hover speed, 1788.55 rad/s


def test_a_hexarotor_records_its_six_rotors(tmp_path):
    structure = closed_loop_quadrotor(
        "hexarotor", stop_time=0.2, fmu_dir=str(REPO / "fmus" / "build"), ssv_dir=str(REPO / "ssp" / "vehicles")
    )
    write_ssd(structure, tmp_path / "hexa.ssd")
    result = rotorfmu("simulate", tmp_path / "hexa.ssd", "--out", tmp_path / "h.csv", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    results = Results.read_csv(tmp_path / "h.csv")
    assert all(indices == [1, 2, 3, 4, 5, 6] for indices in per_rotor(results.names).values())
    assert np.all(results["motors.rotor_speeds[6]"] > 0)
    library = simulate(tmp_path / "hexa.ssd")  # rotorfmu.cosim.simulate records what the command line does
    assert library.names == results.names
    for name in ("motors.rotor_speeds[6]", "vehicle.x[1]"):
        np.testing.assert_allclose(library[name], results[name], rtol=1e-15, atol=0)
    panels = dict(quadrotor_panels(results))
    assert [label for label, *_ in panels["rotor speed (rad/s)"]] == [f"rotor {i}" for i in range(1, 7)]


def test_a_set_rotor_count_is_what_is_recorded(tmp_path):
    """``--set motors.num_rotors=3`` on the default system: the motors' columns follow the value set."""
    result = rotorfmu(
        "simulate", "--stop-time", "0.05", "--set", "motors.num_rotors=3", "--out", tmp_path / "r.csv", cwd=tmp_path
    )
    assert result.returncode == 0, result.stderr
    columns = per_rotor(Results.read_csv(tmp_path / "r.csv").names)
    assert columns["motors.rotor_speeds"] == [1, 2, 3] and columns["controller.cmd_motor_speeds"] == [1, 2, 3, 4]


def test_the_library_records_the_rotors_there_are():
    """``rotorfmu.cosim.simulate``, no ``record``: four rotors of the Crazyflie, three when ``num_rotors`` says so."""
    system = REPO / "ssp" / "quadrotor.ssd"
    results = simulate(system, stop_time=0.05)
    assert all(indices == [1, 2, 3, 4] for indices in per_rotor(results.names).values()), per_rotor(results.names)
    assert len(results.names) == 98 and len(results) == 6
    assert np.all(results["motors.rotor_speeds[4]"] > 1500)  # about the hover speed
    three = per_rotor(simulate(system, stop_time=0.05, parameters={"motors.num_rotors": 3}).names)
    assert three["motors.rotor_speeds"] == [1, 2, 3] and three["controller.cmd_motor_speeds"] == [1, 2, 3, 4]


def test_the_figure_names_axes_and_leaves_out_the_calm_wind(default_run):
    results, png = default_run
    assert png.read_bytes()[:4] == b"\x89PNG"
    panels = dict(quadrotor_panels(results))
    assert [label for label, *_ in panels["position (m)"]] == ["x", "y", "z", "x desired", "y desired", "z desired"]
    assert [label for label, *_ in panels["attitude (deg)"]] == ["roll", "pitch", "yaw"]
    assert [label for label, *_ in panels["rotor speed (rad/s)"]] == ["rotor 1", "rotor 2", "rotor 3", "rotor 4"]
    assert panels["wind (m/s)"] == []  # the default system's wind is kind 0: no panel of zeros


def test_the_wind_panel_shows_a_wind_that_blows(default_run):
    results, _ = default_run
    names = [*results.names]
    values = np.column_stack([results[n] for n in names])
    values[:, names.index("wind.wind[1]")] = 1.5
    windy = Results(results.time, names, values)
    lines = dict(quadrotor_panels(windy))["wind (m/s)"]
    assert [label for label, *_ in lines] == ["x", "y", "z"]


def test_the_top_view_is_the_circle(default_run):
    results, _ = default_run
    x_label, y_label, lines = top_view(results)
    assert (x_label, y_label) == ("x (m)", "y (m)")
    (vehicle, xs, ys), (desired, xd, yd, style) = lines
    assert (vehicle, desired, style) == ("vehicle", "desired", "--")
    np.testing.assert_allclose(np.hypot(xd, yd), 1.5, rtol=1e-9)  # the reference circle itself
    radius = np.hypot(xs, ys)
    assert radius.min() > 1.35 and radius.max() < 1.7  # the vehicle tracks it (10 cm at 2.5 m/s)
    angle = np.unwrap(np.arctan2(ys, xs))
    assert angle[-1] - angle[0] > 2 * np.pi  # a whole lap in 4 s (3.77 s a lap)
    assert top_view(Results(results.time, ["other.x[1]"], results["vehicle.x[1]"][:, None])) is None
