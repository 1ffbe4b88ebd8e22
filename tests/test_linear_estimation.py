"""Kalman filter, LQG, LQI and the design checks, against independent computations."""

import control
import numpy as np
import pytest
import scipy.linalg

from rotorfmu.linear import analysis, linearize, trim
from rotorfmu.linear.analysis import DesignError, kalman, lqg, lqi, lqr, place
from rotorfmu.linear.export import STATE_LIMITS, input_limits

INPUT_LIMITS = input_limits(0.03)
POSE = ["x", "y", "z", "roll", "pitch", "yaw"]
NOISE = {"wind_x": 1.0, "wind_y": 1.0, "wind_z": 1.0, "wx": 1.0, "wy": 1.0, "wz": 1.0}


@pytest.fixture(scope="module")
def plant():
    return linearize("crazyflie", trim("crazyflie"), inputs="wrench", wind_input=True)


def test_position_alone_is_refused_naming_yaw(plant):
    with pytest.raises(DesignError, match=r"outputs x, y, z do not see the integrator \(s = 0\) in yaw$|in yaw;"):
        kalman(plant, ["x", "y", "z"], NOISE, {y: 1e-4 for y in "xyz"})


def test_wind_alone_does_not_stir_the_attitude(plant):
    with pytest.raises(DesignError, match=r"process noise cannot move the integrator \(s = 0\) in roll, pitch, yaw"):
        kalman(plant, POSE, {"wind_x": 1, "wind_y": 1, "wind_z": 1}, {y: 1e-4 for y in POSE})


def test_pose_filter_solves_the_riccati_equation_and_is_stable(plant):
    f = kalman(plant, POSE, NOISE, {y: 1e-4 for y in POSE})
    A, C = np.asarray(plant.A), f.C
    GW = f.G @ f.W @ f.G.T
    residual = A @ f.P + f.P @ A.T - f.P @ C.T @ np.linalg.inv(f.V) @ C @ f.P + GW
    assert np.max(np.abs(residual)) < 1e-8 * max(1.0, np.max(np.abs(GW)))
    assert np.allclose(f.L, f.P @ C.T / 1e-4)
    assert f.poles.real.max() < -1e-3
    np.testing.assert_allclose(np.sort_complex(f.poles), np.sort_complex(np.linalg.eigvals(f.system.A)))
    assert f.system.input_labels[-6:] == [f"{y}_meas" for y in POSE]


def test_wind_enters_through_its_own_column(plant):
    f = kalman(plant, POSE, NOISE, {y: 1e-4 for y in POSE})
    np.testing.assert_allclose(f.G[:, 0], np.asarray(plant.B)[:, 4])  # wind_x's column is B_w's
    assert f.G[9, 3] == 1.0 and f.W[0, 0] == 1.0


def test_discrete_filter_matches_the_dare_predictor(plant):
    d = analysis.discretize(plant, 0.01)
    f = kalman(d, POSE, NOISE, np.eye(6) * 1e-4)
    A, C = np.asarray(d.A), f.C
    P = scipy.linalg.solve_discrete_are(A.T, C.T, f.G @ f.W @ f.G.T, f.V)
    np.testing.assert_allclose(f.L, A @ P @ C.T @ np.linalg.inv(C @ P @ C.T + f.V), rtol=1e-8, atol=1e-12)
    assert np.abs(f.poles).max() < 1.0


def test_lqg_poles_are_the_design_and_estimator_poles(plant):
    design = lqr(plant, STATE_LIMITS, INPUT_LIMITS)
    f = kalman(plant, POSE, NOISE, {y: 1e-4 for y in POSE})
    g = lqg(plant, design, f)
    expected = np.concatenate([design.poles, f.poles])
    for p in expected:
        assert np.min(np.abs(g.poles - p)) < 1e-6 * max(1.0, abs(p))


def test_lqg_loses_margin_against_lqr_and_margins_agree_with_eigenvalues(plant):
    design = lqr(plant, STATE_LIMITS, INPUT_LIMITS)
    g = lqg(plant, design, kalman(plant, POSE, NOISE, {y: 1e-4 for y in POSE}))
    full = analysis.margins(analysis.loop_at_input(plant, design, "My"))
    loop = analysis.loop_at_input(plant, g, "My")
    output = analysis.margins(loop)
    assert full.phase_margin > 60 and output.phase_margin < full.phase_margin - 20
    # independent check: scale the broken loop by k and look at the closed-loop eigenvalues
    A, B, C = (np.asarray(m) for m in (loop.A, loop.B, loop.C))
    for k, stable in (
        (0.98 * output.upper_gain, True),
        (1.02 * output.upper_gain, False),
        (1.02 * output.lower_gain, True),
        (0.98 * output.lower_gain, False),
    ):
        assert (np.linalg.eigvals(A - k * B @ C).real.max() < 0) == stable


def test_static_loop_at_input_is_the_old_formula(plant):
    design = lqr(plant, STATE_LIMITS, INPUT_LIMITS)
    loop = analysis.loop_at_input(plant, design.K, "My")
    K = design.K[:4]
    A, B = np.asarray(plant.A), np.asarray(plant.B)[:, :4]
    others = [0, 1, 3]
    expected = control.ss(A - B[:, others] @ K[others], B[:, [2]], K[[2]], 0)
    w = np.logspace(-2, 3, 9)
    np.testing.assert_allclose(np.squeeze(loop(1j * w)), np.squeeze(expected(1j * w)), rtol=1e-9)


def test_lqi_removes_the_steady_wind_offset(plant):
    design = lqi(plant, STATE_LIMITS, INPUT_LIMITS, {"x": 0.05, "y": 0.05, "z": 0.05, "yaw": 0.1})
    cl = design.closed_loop
    assert np.linalg.eigvals(cl.A).real.max() < 0
    steady = np.squeeze(cl.dcgain())
    outputs, inputs = list(cl.output_labels), list(cl.input_labels)
    assert abs(steady[outputs.index("x"), inputs.index("wind_x")]) < 1e-9
    plain = lqr(plant, STATE_LIMITS, INPUT_LIMITS).closed_loop
    offset = np.squeeze(plain.dcgain())[list(plain.output_labels).index("x"), list(plain.input_labels).index("wind_x")]
    assert offset == pytest.approx(0.0388, abs=5e-4)  # without integrals: 3.9 cm per m/s (RotorPy: 3.88 cm)
    assert design.controller.state_labels == ["int_x", "int_y", "int_z", "int_yaw"]


def test_lqi_of_an_unreachable_output_names_it(plant):
    with pytest.raises(DesignError, match="int_roll"):
        lqi(plant, STATE_LIMITS, INPUT_LIMITS, {"x": 0.05, "y": 0.05, "z": 0.05, "yaw": 0.1, "roll": 0.1})


def test_lqr_accepts_wind_inputs_without_limits(plant):
    design = lqr(plant, STATE_LIMITS, INPUT_LIMITS)
    assert design.K.shape == (7, 16) and not np.any(design.K[4:])
    assert design.closed_loop.input_labels[-3:] == ["wind_x", "wind_y", "wind_z"]


def test_lqr_refuses_what_the_weights_do_not_see(plant):
    without_x = {k: v for k, v in STATE_LIMITS.items() if k != "x"}
    with pytest.raises(DesignError, match=r"state weights do not see the integrator \(s = 0\) in x;"):
        lqr(plant, without_x, INPUT_LIMITS)
    with pytest.raises(DesignError, match=r"in y, z, roll, yaw;"):
        lqr(plant, {"x": 0.1}, INPUT_LIMITS)
    with pytest.raises(DesignError, match=r"inputs \['Mz'\] have no limit"):
        lqr(plant, STATE_LIMITS, {k: v for k, v in INPUT_LIMITS.items() if k != "Mz"})


def test_lqr_refuses_an_unreachable_mode():
    plant = linearize("crazyflie", trim("crazyflie"), motors=False, inputs="wrench")
    only_thrust = analysis.subsystem(plant, inputs=["thrust"])
    with pytest.raises(
        DesignError,
        match=r"not stabilisable: the inputs cannot move the integrator \(s = 0\) in "
        r"x, y, roll, pitch, yaw",
    ):
        lqr(only_thrust, STATE_LIMITS, {"thrust": 0.1})


def test_place_refuses_unstable_poles_and_unreachable_modes():
    plant = linearize("crazyflie", trim("crazyflie"), motors=False, inputs="wrench")
    with pytest.raises(DesignError, match="pole at 0.5"):
        place(plant, [0.5, -2.5, -3, -3.5, -4, -4.5, -5, -6, -7, -8, -9, -10])
    only_thrust = analysis.subsystem(plant, inputs=["thrust"])
    with pytest.raises(DesignError, match="inputs cannot move"):
        place(only_thrust, [-1, -2, -3, -4, -5, -6, -7, -8, -9, -10, -11, -12])


def test_clean_transfer_function_matches_the_full_model():
    plant = linearize("hummingbird", trim("hummingbird", velocity=(5, 0, 0)), inputs="wrench")
    G = analysis.transfer_function(plant, "My", "x")
    assert len(G.poles()) == 6 and len(G.zeros()) == 1  # 16 states, 6 of them in this channel
    assert np.all(np.abs(G.zeros()) < 10) and np.sum(G.poles() == 0) == 2
    w = np.logspace(-1, 2, 13)
    np.testing.assert_allclose(np.squeeze(G(1j * w)), np.squeeze(plant["x", "My"](1j * w)), rtol=1e-7)


def test_subsystem_keeps_the_state_names(plant):
    sub = analysis.subsystem(plant, inputs=["My"], outputs=["pitch"])
    assert sub.state_labels == plant.state_labels and sub.input_labels == ["My"]


def test_mode_labels_name_the_rotors_that_take_part():
    assert analysis._label(["rotor_speed1", "rotor_speed3"]) == "rotor_speed1, 3 (motor lag)"
    assert analysis._label(["wx", "rotor_speed2", "rotor_speed3"]) == "wx, rotor_speed2..3 (body rate, motor lag)"
