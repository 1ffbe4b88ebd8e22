"""The step a Jacobi master flies a system at (``rotorfmu.systems.hosts``): the sampled components on a
feedback loop set it, a fast sensor nobody reads does not; the command line's refusal and a flight at the
step the rule gives, against rotorfmu's default flight and RotorPy's."""

import numpy as np
import pytest

from rotorfmu.cosim import Results, load_system
from rotorfmu.provision import build_on_demand
from rotorfmu.systems.hosts import in_loop, jacobi_step, sample_rates
from support import flights
from support.cli import REPO, refused, rotorfmu

NATIVE = REPO / "ssp" / "quadrotor_native.ssd"
FAST_IMU = "imu.sampling_rate=1000"


@pytest.fixture(scope="module")
def native():
    return load_system(NATIVE, resolve_fmu=build_on_demand)


def test_the_loop_is_the_vehicle_its_motors_controller_and_wind(native):
    # the IMU and the mocap read the vehicle and nobody reads them; the trajectory reads nothing
    assert in_loop(native) == {"vehicle", "motors", "controller", "wind"}


def test_a_fast_sensor_nobody_reads_leaves_the_step_a_fast_controller_sets_it(native):
    fast_imu = {"imu.sampling_rate": 1000.0}
    assert sample_rates(native, fast_imu) == {"controller": 100.0, "imu": 1000.0, "mocap": 100.0}
    assert jacobi_step(native) == pytest.approx(0.002)
    assert jacobi_step(native, fast_imu) == pytest.approx(0.002)  # a fifth of the IMU's period would be 0.2 ms
    assert jacobi_step(native, {"controller.sampling_rate": 500.0}) == pytest.approx(0.0004)


def test_a_fast_controller_at_the_default_jacobi_step_is_refused_in_one_line(tmp_path):
    result = rotorfmu(
        "simulate", NATIVE, "--algorithm", "jacobi", "--step", "0.002", "--set", "controller.sampling_rate=500",
        "--out", tmp_path / "j.csv",
    )  # fmt: skip
    refused(result, "at step 0.002 s", "'controller' (sampled at 500 Hz)", "--step 0.0004 or less")
    assert not (tmp_path / "j.csv").exists()


def test_with_a_fast_unread_imu_jacobi_at_2_ms_flies_the_default_flight(tmp_path):
    result = rotorfmu(
        "simulate", NATIVE, "--algorithm", "jacobi", "--step", "0.002", "--stop-time", "2", "--set", FAST_IMU,
        "--out", tmp_path / "j.csv",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    r = Results.read_csv(tmp_path / "j.csv")
    assert r.partial is None and len(r) == 1001
    flown = np.column_stack([r[n] for n in flights.NAMES])
    from_default, from_rotorpy = flights.off_course(r.time, flown, "quadrotor_native.ssd", t_final=2.0)
    assert from_default < flights.HOST_TOLERANCE and from_rotorpy < flights.HOST_TOLERANCE, (from_default, from_rotorpy)
    # the IMU measured the flight: specific force about g (thrust over mass) at every point
    force = np.linalg.norm(np.column_stack([r[f"imu.accel_true[{i}]"] for i in (1, 2, 3)]), axis=1)
    assert np.all(force > 9.0)
