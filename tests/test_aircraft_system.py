"""``ssp/aerosonde.ssd``: the Aerosonde under the book's autopilot in a steady wind and light Dryden gusts."""

import math
from pathlib import Path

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


@pytest.fixture(scope="module")
def minute(tmp_path_factory):
    return _fly(tmp_path_factory.mktemp("minute"), "--stop-time", "60")


def test_the_autopilot_holds_airspeed_and_altitude_for_a_minute(minute):
    run = minute
    assert run["time"].iloc[-1] == pytest.approx(60.0)
    last = run[run["time"] >= 50.0]
    assert np.max(np.abs(last["aircraft.Va"] - 25.0)) < 1.0
    assert np.max(np.abs(last["aircraft.altitude"] - run["aircraft.altitude"].iloc[0])) < 2.0
    assert np.std(run["wind.wind[1]"]) > 0.2  # the gusts blew
    # the track: north at the commanded course 0 (the autopilot flies the course, not the heading, in the crosswind)
    assert np.max(np.abs(last["aircraft.chi"])) < math.radians(2.0)
    assert last["aircraft.position[1]"].iloc[-1] > 50 * 20.0


def test_the_sensors_measure_the_flight(minute):
    # the readings against the aircraft's truth over the minute in turbulence: the differences are the
    # sensors' white noise, sigma as the book's (the pressures' through rho g and rho Va), zero mean
    def residual(sensor, truth):
        difference = minute[f"sensors.{sensor}"] - minute[f"aircraft.{truth}"]
        return np.mean(difference), np.std(difference)

    rho, g = 1.2682, 9.81
    n = math.sqrt(len(minute))
    for sensor, truth, sigma in [
        ("pressure_altitude", "altitude", 10.0 / (rho * g)),
        ("accel[1]", "specific_force[1]", 0.0025 * g),
        ("accel[3]", "specific_force[3]", 0.0025 * g),
        ("gyro[2]", "rates[2]", math.radians(0.13)),
    ]:
        mean, spread = residual(sensor, truth)
        assert abs(mean) < 4 * sigma / n and spread == pytest.approx(sigma, rel=0.1), sensor
    mean, spread = residual("airspeed", "Va")  # d(Va) = d(p) / (rho Va), Va within 1 m/s of 25
    assert abs(mean) < 0.01 and spread == pytest.approx(2.0 / (rho * 25.0), rel=0.15)
    # the GPS at its samples (1 Hz, held between): errors of a near random walk (k = 1/1100 s^-1) of
    # sigma 0.21, 0.21, 0.40 m per sample, within 5 sigma sqrt(61) after the minute's 61 samples
    samples = minute[np.isclose(minute["time"] % 1.0, 0.0, atol=1e-9)]
    assert len(samples) == 61 and minute["sensors.gps_position[1]"].nunique() == 61
    for i, sigma in ((1, 0.21), (2, 0.21)):
        error = samples[f"sensors.gps_position[{i}]"] - samples[f"aircraft.position[{i}]"]
        assert np.max(np.abs(error)) < 5 * sigma * math.sqrt(61), i
    error = samples["sensors.gps_position[3]"] - samples["aircraft.altitude"]
    assert np.max(np.abs(error)) < 5 * 0.4 * math.sqrt(61)
    # the accelerometers see the weight: along body z about -g on average over the minute of level flight
    assert np.mean(minute["sensors.accel[3]"]) == pytest.approx(-g, rel=0.01)


def _flown(stop_time, resolve_fmu):
    from rotorfmu.cosim import load_system, simulate

    return simulate(load_system(SYSTEM, stop_time=stop_time, resolve_fmu=resolve_fmu))


def test_the_native_autopilot_flies_as_the_pythonfmu_one(minute):
    # the autopilot native, the rest pythonfmu (the same gusts): the minute's first 10 s again
    from rotorfmu.native import build_native_fmu
    from rotorfmu.provision import build_on_demand

    def autopilot_native(path):
        return build_native_fmu("Autopilot") if Path(path).stem == "Autopilot" else build_on_demand(path)

    run = _flown(10.0, autopilot_native)
    first = minute[minute["time"] <= 10.0 + 1e-9]
    assert len(first) == len(run) == 1001
    for name in ("aircraft.position[1]", "aircraft.position[2]", "aircraft.altitude", "autopilot.elevator"):
        np.testing.assert_allclose(run[name], first[name], rtol=0, atol=1e-9, err_msg=name)
    assert np.ptp(run["autopilot.aileron"]) > 1e-3  # the loops worked in the gusts


def test_the_native_system_holds_airspeed_and_altitude_for_a_minute():
    # aircraft, autopilot and wind native (the native Wind's own Dryden stream), the sensors pythonfmu
    from rotorfmu.provision import resolve_native

    run = _flown(60.0, resolve_native)
    last = run.time >= 50.0
    assert np.max(np.abs(run["aircraft.Va"][last] - 25.0)) < 1.0
    assert np.max(np.abs(run["aircraft.altitude"][last] - run["aircraft.altitude"][0])) < 2.0
    assert np.std(run["wind.wind[1]"]) > 0.2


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
