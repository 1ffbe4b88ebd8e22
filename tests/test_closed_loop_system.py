"""The closed-loop default system ssp/quadrotor.ssd and the LQR variant, run by rotorfmu's master.

Truth: RotorPy 3.0.0's Environment on the same flight with its vehicle integrated at
rtol 1e-10, atol 1e-12 (positions compared by sample index: RotorPy accumulates
t += dt), and for the LQR system the linear closed loop of rotorfmu.linear sampled
at the control rate.
"""

from pathlib import Path

import numpy as np
import pytest
from rotorpy.wind.default_winds import SinusoidWind

from rotorfmu import build
from rotorfmu.cosim import Results, load_system, simulate
from rotorfmu.cosim.ssd import write_ssd
from rotorfmu.cosim.ssv import read_ssv
from rotorfmu.linear import analysis
from rotorfmu.linear.export import hover_lqr, read_gain
from rotorfmu.systems.repository import closed_loop_quadrotor
from support.cli import rotorfmu
from support.flights import H, default_flight, rotorpy_circle, rotorpy_flight

REPO = Path(__file__).resolve().parents[1]
SSP = REPO / "ssp"
TOLERANCE = 1e-4  # m, at every sample


@pytest.fixture(scope="module")
def fmus():
    return build.build_all()


def position(results, component="vehicle"):
    return np.column_stack([results[f"{component}.x[{i}]"] for i in (1, 2, 3)])


def max_error(ours, theirs):
    n = min(len(ours), len(theirs))
    return float(np.max(np.linalg.norm(ours[:n] - theirs[:n], axis=1))), n


# --- structure ---------------------------------------------------------------------------


def test_default_system_has_the_contract_components_and_order(fmus):
    system = load_system(SSP / "quadrotor.ssd")
    assert [c.name for c in system.components] == [
        "vehicle",
        "motors",
        "controller",
        "trajectory",
        "wind",
        "imu",
        "mocap",
    ]
    assert system.stop_time == 10.0 and system.step_size == H
    order = system.order
    # feedthrough chain controller -> motors -> vehicle, wind -> vehicle, vehicle -> imu, mocap; the
    # trajectory has no inputs, so its outputs at t_k are read before any component is visited
    assert order.index("controller") < order.index("motors") < order.index("vehicle")
    assert order.index("wind") < order.index("vehicle") < min(order.index("imu"), order.index("mocap"))
    assert not any(system.component("trajectory").feedthrough.values())
    links = {str(link) for link in system.links}
    assert {
        "trajectory.x_ddot[3] -> controller.flat_x_ddot[3]",
        "trajectory.yaw_dot -> controller.flat_yaw_dot",
        "vehicle.q[4] -> controller.q[4]",
        "controller.cmd_motor_speeds[2] -> motors.cmd_motor_speeds[2]",
        "motors.rotor_speeds_dot[1] -> vehicle.rotor_speeds_dot[1]",
        "wind.wind[1] -> vehicle.wind[1]",
        "vehicle.x[2] -> wind.x[2]",
        "vehicle.w_dot[3] -> imu.w_dot[3]",
        "vehicle.v[1] -> mocap.v[1]",
    } <= links


# --- fidelity ----------------------------------------------------------------------------


def test_benchmark_circle_matches_rotorpy_within_1e4_m_at_every_sample(fmus):
    times, ours = default_flight()  # simulate's flight of ssp/quadrotor.ssd, shared with the hosts' tests
    assert times[-1] == 10.0
    theirs = rotorpy_flight()
    error, n = max_error(ours, theirs)
    assert n == 1001 and len(ours) == 1001
    assert error <= TOLERANCE, f"max position difference {error:.3g} m"
    assert np.max(np.linalg.norm(ours[:, :2], axis=1)) > 1.4  # it flew the circle


def test_other_vehicle_in_a_sinusoid_wind_matches_rotorpy(fmus, tmp_path):
    """The hummingbird (drag, 544/46.64 attitude gains) in a gusty wind sampled as RotorPy's loop does."""
    structure = closed_loop_quadrotor(
        "hummingbird", stop_time=5.0, fmu_dir=str(REPO / "fmus" / "build"), ssv_dir=str(SSP / "vehicles")
    )
    write_ssd(structure, tmp_path / "hummingbird.ssd")
    amplitudes, frequencies, phase = [1.5, -1.0, 0.3], [0.4, 0.7, 1.1], [0.0, 0.2, 0.1]
    wind = {"wind.kind": 2, "wind.lead_time": H}
    for i in range(3):
        wind.update(
            {
                f"wind.amplitudes[{i + 1}]": amplitudes[i],
                f"wind.frequencies[{i + 1}]": frequencies[i],
                f"wind.phase[{i + 1}]": phase[i],
            }
        )
    ours = position(simulate(tmp_path / "hummingbird.ssd", parameters=wind))
    theirs = rotorpy_circle(
        "hummingbird", 5.0, SinusoidWind(np.array(amplitudes), np.array(frequencies), np.array(phase))
    )
    error, n = max_error(ours, theirs)
    assert n == 501 and error <= TOLERANCE, f"max position difference {error:.3g} m"


# --- the command line --------------------------------------------------------------------


def test_simulate_without_arguments_writes_the_benchmark_and_a_figure(fmus, tmp_path):
    result = rotorfmu("simulate", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    r = Results.read_csv(tmp_path / "results.csv")
    assert len(r) >= 1001 and "vehicle.x[1]" in r and r.time[-1] == 10.0
    assert {"trajectory.x[1]", "wind.wind[1]", "imu.accel[3]", "mocap.x_measured[1]", "controller.cmd_thrust"} <= set(
        r.names
    )
    assert (tmp_path / "results.png").read_bytes()[:4] == b"\x89PNG"


def test_seed_reproduces_bit_for_bit_and_different_seeds_differ(fmus, tmp_path):
    runs = {}
    for label, seed in (("a", 1), ("b", 1), ("c", 2)):
        result = rotorfmu(
            "simulate", "--stop-time", "1", "--seed", seed, "--out", tmp_path / f"{label}.csv", cwd=tmp_path
        )
        assert result.returncode == 0, result.stderr
        runs[label] = (tmp_path / f"{label}.csv").read_bytes()
    assert runs["a"] == runs["b"]
    a, c = Results.read_csv(tmp_path / "a.csv"), Results.read_csv(tmp_path / "c.csv")
    for name in ("imu.accel[1]", "imu.gyro[3]", "mocap.x_measured[2]", "mocap.q_measured[1]"):
        assert not np.array_equal(a[name], c[name]), name
    for name in ("vehicle.x[1]", "imu.accel_true[1]"):
        assert np.array_equal(a[name], c[name]), name  # the noise does not feed back: the controller sees the truth


def test_imu_in_the_loop_measures_the_flight(fmus):
    r = simulate(SSP / "quadrotor.ssd", stop_time=2.0, seed=3)
    noise = np.column_stack([r[f"imu.accel[{i}]"] - r[f"imu.accel_true[{i}]"] for i in (1, 2, 3)])
    sigma = 0.038**2 * np.sqrt(100 / 2)
    assert np.std(noise) == pytest.approx(sigma, rel=0.15)
    specific_force = np.linalg.norm(np.column_stack([r[f"imu.accel_true[{i}]"] for i in (1, 2, 3)]), axis=1)
    assert np.all(specific_force > 9.0)  # thrust over mass: at least g in level flight around the circle
    mocap = np.column_stack([r[f"mocap.x_measured[{i}]"] for i in (1, 2, 3)]) - position(r)
    assert np.std(mocap) == pytest.approx(0.0005 * np.sqrt(50), rel=0.15)


# --- LQR ---------------------------------------------------------------------------------


def test_lqr_system_returns_to_hover_and_follows_the_linear_prediction(fmus):
    system = load_system(SSP / "quadrotor_lqr.ssd")
    assert system.order == ["controller", "motors", "vehicle"]
    r = simulate(system)
    ours = position(r)
    assert np.allclose(ours[0], [0.5, 0.0, 0.0])
    assert np.max(np.abs(ours[-1])) < 1e-3 and r.time[-1] == 5.0  # back at the hover point
    K, s0, u0 = read_gain(read_ssv(SSP / "quadrotor_lqr.ssv"))
    plant = analysis.discretize(hover_lqr("crazyflie").plant, H)
    A = np.asarray(plant.A) - np.asarray(plant.B) @ K
    s = np.zeros(len(s0))
    s[0] = 0.5
    linear = []
    for _ in range(201):
        linear.append(s[:3].copy())
        s = A @ s
    error = np.abs(ours[:201] - np.array(linear))
    # the commanded direction follows the linear loop within 2 % of the offset over the first 2 s;
    # the height dips by what the linear model cannot see (thrust tilt, second order in pitch)
    assert error[:, 0].max() <= 0.02 * 0.5, f"x: {error[:, 0].max():.3g} m"
    assert error[:, 1].max() < 1e-9
    assert error[:, 2].max() < 0.015
