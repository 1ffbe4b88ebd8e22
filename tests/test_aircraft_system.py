"""``ssp/aerosonde.ssd``: the Aerosonde under the book's autopilot in a steady wind and light Dryden gusts."""

import math

import numpy as np
import pandas as pd
import pytest

from support.cli import REPO, refused, rotorfmu

SYSTEM = REPO / "ssp" / "aerosonde.ssd"


def _fly(tmp_path, *args, name="run"):
    out, plot = tmp_path / f"{name}.csv", tmp_path / f"{name}.png"
    result = rotorfmu("simulate", SYSTEM, *args, "--out", out, "--plot", plot, "--quiet", timeout=600)
    assert result.returncode == 0, result.stderr
    assert plot.stat().st_size > 0
    return pd.read_csv(out)


def test_the_autopilot_holds_airspeed_and_altitude_for_a_minute(tmp_path):
    run = _fly(tmp_path, "--stop-time", "60")
    assert run["time"].iloc[-1] == pytest.approx(60.0)
    last = run[run["time"] >= 50.0]
    assert np.max(np.abs(last["aircraft.Va"] - 25.0)) < 1.0
    assert np.max(np.abs(last["aircraft.altitude"] - run["aircraft.altitude"].iloc[0])) < 2.0
    assert np.std(run["wind.wind[1]"]) > 0.2  # the gusts blew
    # the track: north at the commanded course 0 (the autopilot flies the course, not the heading, in the crosswind)
    assert np.max(np.abs(last["aircraft.chi"])) < math.radians(2.0)
    assert last["aircraft.position[1]"].iloc[-1] > 50 * 20.0


def test_an_altitude_and_a_course_step_are_flown(tmp_path):
    steps = ("autopilot.step_time=2", "autopilot.altitude_step=10", "autopilot.course_step=0.5")
    run = _fly(tmp_path, "--stop-time", "40", *(a for s in steps for a in ("--set", s)), name="steps")
    last = run[run["time"] >= 35.0]
    assert np.max(np.abs(last["aircraft.altitude"] - 110.0)) < 1.0
    assert np.max(np.abs(last["aircraft.chi"] - 0.5)) < math.radians(2.0)
    before = run[run["time"] < 2.0]
    assert np.max(np.abs(before["aircraft.altitude"] - 100.0)) < 1.0  # nothing moved before the step


def test_a_surface_driven_beyond_its_limit_is_refused_naming_the_bound(tmp_path):
    # the autopilot let past the aircraft's +-45 deg: its first command reaches the aircraft at initialisation
    limits = ("autopilot.elevator_trim=0.9", "autopilot.elevator_max=1.0")
    result = rotorfmu("simulate", SYSTEM, *(a for s in limits for a in ("--set", s)), "--out", tmp_path / "x.csv")
    refused(result, "component 'aircraft' failed to initialise", "elevator = 0.", "violates -0.785398")


def test_a_connected_surface_cannot_be_set(tmp_path):
    result = rotorfmu("simulate", SYSTEM, "--set", "aircraft.elevator=1.0", "--out", tmp_path / "x.csv")
    refused(result, "--set aircraft.elevator", "autopilot.elevator -> aircraft.elevator")
