"""The designed LQR as a controller on RotorPy's nonlinear Multirotor."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rotorfmu import vehicles
from rotorfmu.linear import analysis, linearize, trim
from rotorfmu.linear.controller import LinearStateFeedback, minimal_state
from rotorfmu.linear.export import STATE_LIMITS, input_limits

INPUT_LIMITS = input_limits(0.03)


def test_minimal_state_matches_scipys_euler_angles():
    q = Rotation.from_euler("ZYX", [2.5, -0.4, 0.3]).as_quat()
    s = minimal_state([1, 2, 3], [4, 5, 6], q, [7, 8, 9], [10, 11, 12, 13])
    np.testing.assert_allclose(s[6:9], [0.3, -0.4, 2.5], atol=1e-12)
    np.testing.assert_array_equal(s[[0, 3, 9, 12, 15]], [1, 4, 7, 10, 13])


def test_yaw_deviation_is_wrapped():
    op = trim("crazyflie", yaw=3.1)
    plant = linearize("crazyflie", op, inputs="wrench")
    law = LinearStateFeedback("crazyflie", op, analysis.lqr(plant, STATE_LIMITS, INPUT_LIMITS).K)
    state = op.rotorpy_state()
    state["q"] = Rotation.from_euler("z", -3.1).as_quat()
    assert law.deviation(state)[8] == pytest.approx(2 * math.pi - 6.2, abs=1e-12)


def test_lqr_brings_rotorpys_crazyflie_back_from_half_a_metre_as_predicted():
    """Issue 5's scenario on RotorPy's plant: 0.5 m offset in x, 100 Hz, first 2 s.

    x stays within 2 % of the offset from the linear prediction (measured 0.32 %). The
    linear model has no altitude change; the nonlinear vehicle sags by cos(pitch) thrust
    loss at up to ~17 deg pitch: measured 1.05 cm, 2.1 % of the offset.
    """
    from rotorpy.vehicles.multirotor import Multirotor

    qp = vehicles.get("crazyflie")
    op = trim("crazyflie")
    plant = linearize("crazyflie", op, inputs="wrench")
    design = analysis.lqr(plant, STATE_LIMITS, INPUT_LIMITS)
    law = LinearStateFeedback("crazyflie", op, design.K)
    dt = 0.01
    plant_d = analysis.discretize(plant, dt)
    Acl = np.asarray(plant_d.A) - np.asarray(plant_d.B) @ design.K
    vehicle = Multirotor(
        qp, initial_state=op.rotorpy_state(), integrator_kwargs={"method": "RK45", "rtol": 1e-9, "atol": 1e-11}
    )
    state = op.rotorpy_state()
    state["x"] = np.array([0.5, 0.0, 0.0])
    linear = law.deviation(state)
    worst = np.zeros(3)
    for k in range(400):
        if k < 200:
            worst = np.maximum(worst, np.abs(law.deviation(state)[0:3] - linear[0:3]))
        state = vehicle.step(state, {"cmd_motor_speeds": law.command(state)}, dt)
        linear = Acl @ linear
    assert worst[0] < 0.02 * 0.5 and worst[1] < 1e-9
    assert 0.01 * 0.5 < worst[2] < 0.03 * 0.5  # the altitude sag the linear model cannot show
    assert np.linalg.norm(state["x"]) < 0.01 and np.linalg.norm(state["v"]) < 0.02
