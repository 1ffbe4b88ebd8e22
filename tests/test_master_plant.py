"""The master on the open-loop quadrotor plant (Multirotor + Motors FMUs)."""

from pathlib import Path

import numpy as np
import pytest

from rotorfmu.cosim import Master, load_system, simulate
from rotorfmu.errors import UserError
from rotorfmu.parameters.ssv import hover_speed
from rotorfmu.provision import build_on_demand

QUADROTOR = Path(__file__).resolve().parents[1] / "ssp" / "quadrotor_plant.ssd"
HOVER = hover_speed("crazyflie")
TAU_M = 0.072


@pytest.fixture(scope="module")
def plant():
    return load_system(QUADROTOR, stop_time=1.0, resolve_fmu=build_on_demand)


def test_plant_loads_with_its_bindings(plant):
    assert [c.name for c in plant.components] == ["vehicle", "motors"]
    assert plant.step_size == 0.01 and plant.stop_time == 1.0
    motors = plant.component("motors")
    assert {v.name for v, _, _ in motors.values} >= {"tau_m", "cmd_motor_speeds[1]", "rotor_speeds0[4]"}
    # rotor_speeds_dot depends on the command, so the motors come first
    assert plant.order == ["motors", "vehicle"]


def test_symmetric_hover_stays_put(plant):
    held = {f"motors.cmd_motor_speeds[{i}]": HOVER for i in range(1, 5)}
    r = simulate(plant, parameters=held)
    position = np.column_stack([r[f"vehicle.x[{i}]"] for i in (1, 2, 3)])
    assert np.max(np.abs(position)) < 1e-9


def test_motors_follow_the_exact_first_order_response(plant):
    """w(t) = c + (w0 - c) exp(-t / tau_m) for a held command c."""
    command = 1.05 * HOVER
    r = simulate(plant, parameters={"motors.cmd_motor_speeds[3]": command})
    expected = command + (HOVER - command) * np.exp(-r.time / TAU_M)
    np.testing.assert_allclose(r["motors.rotor_speeds[3]"], expected, rtol=1e-12)
    np.testing.assert_allclose(r["motors.rotor_speeds_dot[3]"], (command - expected) / TAU_M, rtol=1e-9, atol=1e-9)


def test_open_loop_asymmetry_rolls_the_vehicle_to_minus_y(plant):
    r = simulate(plant)
    assert r["vehicle.x[2]"][-1] < -1e-3
    assert abs(r["vehicle.x[1]"][-1]) < 1e-9  # rotors 1 and 4 are on the left: pure roll


def test_plant_gauss_seidel_equals_jacobi_without_feedthrough_loop(plant):
    """The held command makes the motor outputs independent of any connection, so both agree."""
    g = simulate(plant, record=["vehicle.x[2]", "vehicle.q[1]"])
    j = simulate(plant, algorithm="jacobi", record=["vehicle.x[2]", "vehicle.q[1]"])
    assert np.array_equal(g.values, j.values)


def test_seed_reaches_the_motors(plant):
    noisy = {"motors.motor_noise_std": 5.0}
    a = simulate(plant, parameters=noisy, seed=1, record=["motors.rotor_speeds[1]"])
    b = simulate(plant, parameters=noisy, seed=1, record=["motors.rotor_speeds[1]"])
    c = simulate(plant, parameters=noisy, seed=2, record=["motors.rotor_speeds[1]"])
    assert np.array_equal(a.values, b.values) and not np.array_equal(a.values, c.values)


def test_system_state_restores_the_plant_bit_for_bit(plant):
    with Master(plant, parameters={"motors.motor_noise_std": 5.0}, seed=3) as m:
        m.step(20)
        s = m.save_state()
        first = m.run().values.copy()
        m.restore_state(s)
        second = m.run().values.copy()
    assert np.array_equal(first, second)


def test_bad_vehicle_parameter_is_refused_with_the_fmus_message(plant):
    # Within every declared min/max, so only the FMU's own check can refuse it.
    with pytest.raises(UserError, match=r"'vehicle'.*Ixy.*violates inertia is positive definite"):
        simulate(plant, parameters={"vehicle.Ixy": 1.0})


def test_parameter_beyond_its_declared_bound_is_refused_before_the_run(plant):
    with pytest.raises(UserError, match=r"vehicle\.mass: -1.0 is below the variable's min 0"):
        simulate(plant, parameters={"vehicle.mass": -1.0})
