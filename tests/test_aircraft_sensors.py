"""The AircraftSensors FMU (Beard & McLain, chapter 7) against analytic values.

Level trimmed flight in still air, the Aerosonde FMU feeding the sensors at 100 Hz: the
accelerometers read R^T (0, 0, -g), the gyros their bias, the static pressure rho g h
(the pressure altitude is the altitude), the differential pressure rho Va^2 / 2 (the
airspeed 25 m/s), the magnetometer R^T m_i, each within its noise (the mean of N samples
within 4 sigma / sqrt(N), the spread within 25 % of sigma); the GPS holds between its 1 Hz
samples and its errors are the book's Gauss-Markov process (the lag-1 correlation
exp(-k T_s), the stationary spread sigma / sqrt(1 - exp(-2 k T_s))).
"""

import math

import numpy as np
import pytest

from rotorfmu.build import build_fmu
from rotorfmu.linear import aircraft as ac
from rotorfmu.models.aircraft_sensors import magnetic_field
from rotorfmu.models.fixed_wing import euler_rotation
from rotorfmu.models.rotation import quaternion_from_euler_zyx
from support.fmi import Instance

SENSED = ("position", "velocity", "q", "rates", "Va", "specific_force")
SIZES = {"position": 3, "velocity": 3, "q": 4, "rates": 3, "Va": None, "specific_force": 3}
READINGS = {"gyro": 3, "accel": 3, "abs_pressure": None, "pressure_altitude": None, "airspeed": None, "mag": 3}
READINGS.update({"diff_pressure": None, "gps_position": 3, "gps_Vg": None, "gps_course": None})
BIAS = (0.01, -0.02, 0.005)  # rad/s
SECONDS, RATE = 2.0, 100.0


@pytest.fixture(scope="module")
def fmus():
    return {"aircraft": build_fmu("aerosonde"), "sensors": build_fmu("aircraft_sensors")}


def _inputs(aircraft):
    values = {}
    for name in SENSED:
        got = aircraft.get(name, SIZES[name])
        if SIZES[name] is None:
            values[name] = got
        else:
            values.update({f"{name}[{i}]": x for i, x in enumerate(got, start=1)})
    return values


@pytest.fixture(scope="module")
def level(fmus):
    """The trim flown for 2 s with the sensors: (op, the aircraft's last outputs, {reading: samples})."""
    op = ac.trim("aerosonde", 25.0)
    start = {"q0": quaternion_from_euler_zyx(0.0, op.theta, op.phi), "velocity0": op.state[3:6]}
    start.update(zip(("elevator", "aileron", "rudder", "throttle"), op.inputs))
    aircraft = Instance(fmus["aircraft"], **start).init()
    sensors = Instance(fmus["sensors"], seed=7, gyro_bias=BIAS)
    sensors.set(**_inputs(aircraft)).init()
    samples = {name: [] for name in READINGS}
    for _ in range(int(SECONDS * RATE)):  # a master's step: the sensors read the aircraft at t, both step
        sensors.set(**_inputs(aircraft))
        for name, n in READINGS.items():
            samples[name].append(sensors.get(name, n))
        aircraft.step(1.0 / RATE)
        sensors.step(1.0 / RATE)
    truth = {name: aircraft.get(name, SIZES.get(name)) for name in ("position", "Va", "q")}
    aircraft.free()
    sensors.free()
    return op, truth, {name: np.array(v) for name, v in samples.items()}


def _within_noise(samples, mean, sigma):
    n = len(samples)
    assert np.all(np.abs(np.mean(samples, axis=0) - mean) < 4.0 * sigma / math.sqrt(n)), np.mean(samples, axis=0)
    assert np.all(np.abs(np.std(samples, axis=0) / sigma - 1.0) < 0.25), np.std(samples, axis=0)


def test_level_flight_reads_the_weight_the_bias_and_the_field(level):
    op, _, samples = level
    R = euler_rotation(op.phi, op.theta, 0.0)  # the trim holds its attitude: R^T to 1e-9 over the 2 s
    down = np.array(R).T @ np.array([0.0, 0.0, -9.81])
    assert down[2] == pytest.approx(-9.81 * math.cos(op.theta), rel=1e-6)  # -g along body z (pitched 2.9 deg)
    _within_noise(samples["accel"], down, 0.0025 * 9.81)
    _within_noise(samples["gyro"], BIAS, math.radians(0.13))
    field = np.array(R).T @ np.array(magnetic_field(math.radians(66.0), math.radians(12.5)))
    _within_noise(samples["mag"], field, math.radians(0.03))


def test_the_pressures_give_the_altitude_and_the_airspeed(level):
    _, truth, samples = level
    rho, g, altitude = 1.2682, 9.81, -truth["position"][2]
    assert altitude == pytest.approx(100.0, abs=1e-3)
    _within_noise(samples["abs_pressure"], rho * g * altitude, 10.0)
    _within_noise(samples["pressure_altitude"], altitude, 10.0 / (rho * g))
    _within_noise(samples["diff_pressure"], 0.5 * rho * 25.0**2, 2.0)
    _within_noise(samples["airspeed"], 25.0, 2.0 / (rho * 25.0))  # d(Va) = d(p) / (rho Va)


def test_the_gps_holds_between_its_samples_and_measures_the_track(level):
    _, _, samples = level
    gps = samples["gps_position"]
    per_sample = int(RATE)  # 1 Hz
    assert len({tuple(row) for row in gps}) == 2  # the samples of t = 0 and t = 1 s, each held
    assert np.all(gps[:per_sample] == gps[0]) and np.all(gps[per_sample:] == gps[per_sample])
    assert gps[per_sample][0] == pytest.approx(25.0, abs=5 * 0.21 * math.sqrt(2))  # 1 s north at 25 m/s
    assert gps[per_sample][2] == pytest.approx(100.0, abs=5 * 0.4 * math.sqrt(2))
    assert samples["gps_Vg"][-1] == pytest.approx(25.0, abs=5 * 0.05)
    assert samples["gps_course"][-1] == pytest.approx(0.0, abs=5 * 0.05 / 25.0 + 1e-3)


def test_the_gps_errors_are_the_books_gauss_markov_process(fmus):
    # 10 Hz and k = 2/s (a time constant of 0.5 s, so that 600 samples see many of them):
    # nu[k+1] = exp(-k T_s) nu[k] + sigma n, the lag-1 correlation exp(-0.2) = 0.819
    sigma, k, period = 0.21, 2.0, 0.1
    fmu = Instance(fmus["sensors"], seed=3, gps_rate=1.0 / period, gps_k=k).init()
    errors = []
    for _ in range(600):
        fmu.step(period)
        errors.append(fmu.get("gps_position", 3)[0])  # the input's north is 0
    fmu.free()
    e = np.array(errors[50:])
    decay = math.exp(-k * period)
    assert np.corrcoef(e[:-1], e[1:])[0, 1] == pytest.approx(decay, abs=0.06)
    assert np.std(e) == pytest.approx(sigma / math.sqrt(1.0 - decay**2), rel=0.2)


def test_the_seed_sets_the_noise(fmus):
    def readings(seed):
        fmu = Instance(fmus["sensors"], seed=seed).init()
        out = [fmu.step(0.01).get("accel", 3) for _ in range(3)]
        fmu.free()
        return out

    assert readings(5) == readings(5)
    assert readings(5) != readings(6)
