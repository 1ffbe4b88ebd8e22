"""Analyses: modes, rank tests, LQR and its margins (three independent ways), time responses,
and the linear prediction against RotorPy's nonlinear simulation."""

import math

import control
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rotorfmu import vehicles
from rotorfmu.linear import allocation_matrix, analysis, linearize, trim
from rotorfmu.linear.export import STATE_LIMITS, input_limits

# Bryson limits of the hover design (rotorfmu/linear/README.md)
INPUT_LIMITS = input_limits(0.03)


@pytest.fixture(scope="module")
def hover():
    return trim("crazyflie")


@pytest.fixture(scope="module")
def plant(hover):
    return linearize("crazyflie", hover, inputs="wrench")


@pytest.fixture(scope="module")
def design(plant):
    return analysis.lqr(plant, STATE_LIMITS, INPUT_LIMITS)


def test_hover_modes_carry_physical_labels(hover):
    qp = vehicles.get("crazyflie")
    found = analysis.modes(linearize("crazyflie", hover))
    by_label = {m.label: m for m in found}
    assert set(by_label) == {
        "x, y, z, roll, pitch, yaw (position, attitude)",
        "vz (velocity)",
        "vx, vy (velocity)",
        "wx, wy (body rate)",
        "wz (body rate)",
        "rotor_speed1..4 (motor lag)",
    }
    assert by_label["x, y, z, roll, pitch, yaw (position, attitude)"].multiplicity == 6
    assert by_label["x, y, z, roll, pitch, yaw (position, attitude)"].kind == "integrator"
    motors = by_label["rotor_speed1..4 (motor lag)"]
    assert motors.multiplicity == 4 and motors.time_constant == pytest.approx(qp["tau_m"], rel=1e-12)
    vx = by_label["vx, vy (velocity)"]
    assert vx.eigenvalue.real == pytest.approx(-4 * qp["k_d"] * hover.rotor_speeds[0] / qp["mass"], rel=1e-9)
    assert sum(m.multiplicity for m in found) == 16


def test_closed_loop_modes_report_damping(design):
    for mode in analysis.modes(design.closed_loop):
        assert mode.eigenvalue.real < 0
        if mode.kind == "oscillatory":
            s = mode.eigenvalue
            assert mode.damping == pytest.approx(-s.real / abs(s))
            assert 0 < mode.damping < 1


def test_discrete_modes_are_shown_in_the_s_plane(plant):
    continuous = sorted(m.eigenvalue.real for m in analysis.modes(plant))
    discrete = sorted(m.eigenvalue.real for m in analysis.modes(analysis.discretize(plant, 0.01)))
    np.testing.assert_allclose(discrete, continuous, atol=1e-9)


def test_staircase_finds_full_controllability_where_the_kalman_rank_fails(hover):
    full = analysis.controllability(linearize("crazyflie", hover))
    assert (full.rank, full.n) == (16, 16) and full.full and full.pbh_margin > 1e-8
    assert full.kalman_rank < 16  # the pitfall: numpy's rank of [B AB ...] is meaningless
    rigid = analysis.controllability(linearize("crazyflie", hover, motors=False))
    assert (rigid.rank, rigid.n) == (12, 12)


def test_position_alone_cannot_see_yaw(hover):
    """At hover yaw, yaw rate and the yaw-torque rotor pattern (+,-,+,-) leave x, y, z alone."""
    qp = vehicles.get("crazyflie")
    test = analysis.observability(linearize("crazyflie", hover, outputs=["x", "y", "z"]))
    assert test.rank == 13
    radii_squared = np.sum(np.array(list(qp["rotor_pos"].values())) ** 2)  # sum |r_i|^2 = 4 d^2
    wz_pole = -hover.rotor_speeds[0] * qp["k_d"] * radii_squared / qp["Izz"]
    expected = sorted([0.0, wz_pole, -1 / qp["tau_m"]])
    np.testing.assert_allclose(sorted(np.real(test.uncontrollable)), expected, rtol=1e-9, atol=1e-12)
    assert analysis.observability(linearize("crazyflie", hover, outputs=["x", "y", "z", "yaw"])).rank == 16


def test_lqr_is_stable_and_keeps_lqr_guarantees_at_the_pitch_moment(plant, design):
    assert np.max(design.poles.real) < 0
    loop = analysis.loop_at_input(plant, design.K, "My")
    m = analysis.margins(loop)
    # LQR with diagonal R: phase margin >= 60 deg, gain may halve or grow without bound
    assert m.phase_margin >= 60.0 and m.lower_gain <= 0.5 and m.upper_gain == math.inf
    assert m.stability_margin >= 1 - 1e-6  # Kalman's |1 + L| >= 1
    # control.md section 2: PM 62.2 deg at 18.6 rad/s; gain may drop to 0.264 (at 5.96 rad/s)
    assert m.phase_margin == pytest.approx(62.2, abs=0.1)
    assert m.gain_crossover == pytest.approx(18.6, abs=0.05)
    assert m.lower_gain == pytest.approx(0.264, abs=0.001)
    assert m.phase_crossover == pytest.approx(5.96, abs=0.01)


@pytest.mark.parametrize("dt", [None, 0.01, 0.002], ids=["continuous", "100 Hz", "500 Hz"])
def test_frd_margins_agree_with_eigenvalue_sweeps(plant, design, dt):
    sys = plant if dt is None else analysis.discretize(plant, dt)
    m = analysis.margins(analysis.loop_at_input(sys, design.K, "My"))
    lower, upper = analysis.gain_range_by_eigenvalues(sys, design.K, "My")
    assert m.lower_gain == pytest.approx(lower, rel=1e-6)
    assert (m.upper_gain == upper == math.inf) or m.upper_gain == pytest.approx(upper, rel=1e-6)
    assert m.phase_margin == pytest.approx(analysis.phase_margin_by_eigenvalues(sys, design.K, "My"), abs=1e-3)


def test_margins_with_a_100_hz_zero_order_hold_match_control_md(plant, design):
    """control.md: PM 56.9 deg, stable for gain scalings 0.271 .. 10.99 at 100 Hz."""
    m = analysis.margins(analysis.loop_at_input(analysis.discretize(plant, 0.01), design.K, "My"))
    assert m.phase_margin == pytest.approx(56.9, abs=0.1)
    assert m.lower_gain == pytest.approx(0.271, abs=0.001)
    assert m.upper_gain == pytest.approx(10.99, abs=0.02)


def test_margins_of_a_textbook_loop():
    """L = 4 / ((s + 1)^2 (0.1 s + 1)): phase -180 deg at w^2 = 21, where |L| = 4 / 24.2."""
    m = analysis.margins(control.tf([4], [1, 2, 1]) * control.tf([1], [0.1, 1]))
    assert m.phase_crossover == pytest.approx(math.sqrt(21), rel=1e-6)
    assert m.upper_gain == pytest.approx(24.2 / 4, rel=1e-6)
    assert m.lower_gain == 0.0


def test_step_in_x_matches_control_md(design):
    """control.md: rise 0.605 s, 2 % settling 1.11 s, overshoot 1.25 %, peak pitch 0.59 rad per m."""
    specs = analysis.step_specs(design, "x", T=6)
    assert specs["rise_time"] == pytest.approx(0.605, abs=0.01)
    assert specs["settling_time"] == pytest.approx(1.11, abs=0.02)
    assert specs["overshoot"] == pytest.approx(1.25, abs=0.05)
    assert specs["peaks"]["pitch"] == pytest.approx(0.59, abs=0.01)
    assert specs["peaks"]["y"] < 1e-9


def test_root_locus_axes_carry_units_and_pass_through_the_design_poles(plant, design):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    loop = analysis.loop_at_input(plant, design, "My")
    fig, ax = plt.subplots()
    assert analysis.root_locus(loop, [0.5, 1.0, 2.0], ax=ax) is ax
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("Re(s) (1/s)", "Im(s) (rad/s)")
    drawn = np.concatenate([line.get_xdata() + 1j * line.get_ydata() for line in ax.lines])
    closed = np.linalg.eigvals(np.asarray(loop.A) - np.asarray(loop.B) @ np.asarray(loop.C))  # k = 1
    assert all(np.min(np.abs(drawn - pole)) < 1e-6 * max(1.0, abs(pole)) for pole in closed)
    fig, ax = plt.subplots()
    analysis.root_locus(analysis.discretize(loop, 0.01), [1.0], ax=ax)
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("Re(z)", "Im(z)")  # the z-plane has no unit
    plt.close("all")


def test_pole_placement_puts_the_poles_there(hover):
    plant = linearize("crazyflie", hover, motors=False, inputs="wrench")
    poles = [-2, -2.5, -3, -3.5, -4, -4.5, -5, -6, -7, -8, -9, -10]
    design = analysis.place(plant, poles)
    np.testing.assert_allclose(np.sort(design.poles.real), np.sort(poles), rtol=1e-8)
    np.testing.assert_allclose(np.linalg.eigvals(design.closed_loop.A).real.max(), -2, rtol=1e-8)


def test_bryson_weights():
    Q = analysis.bryson_weights(["a", "b", "rotor_speed1", "rotor_speed2"], {"a": 0.5, "rotor_speed*": 10.0})
    np.testing.assert_allclose(np.diag(Q), [4.0, 0.0, 0.01, 0.01])
    with pytest.raises(ValueError, match="no signal"):
        analysis.bryson_weights(["a"], {"c": 1.0})


def test_discretisation_keeps_names_and_maps_eigenvalues(plant):
    sysd = analysis.discretize(plant, 0.01)
    assert sysd.dt == 0.01 and sysd.state_labels == plant.state_labels
    np.testing.assert_allclose(
        np.sort(np.abs(np.linalg.eigvals(sysd.A))), np.sort(np.exp(np.linalg.eigvals(plant.A).real * 0.01)), rtol=1e-9
    )


def test_linear_prediction_matches_rotorpys_nonlinear_simulation(hover, plant, design):
    """The LQR (100 Hz, ZOH) on RotorPy's Multirotor from a 0.1 m offset vs the linear ZOH loop."""
    from rotorpy.vehicles.multirotor import Multirotor

    qp = vehicles.get("crazyflie")
    dt, steps = 0.01, 200
    to_speeds = np.linalg.pinv(allocation_matrix("crazyflie", hover))
    vehicle = Multirotor(
        qp, initial_state=hover.rotorpy_state(), integrator_kwargs={"method": "RK45", "rtol": 1e-10, "atol": 1e-12}
    )
    state = hover.rotorpy_state()
    state["x"] = state["x"] + np.array([0.1, 0.0, 0.0])
    s0 = hover.state()

    def minimal(state):
        yaw, pitch, roll = Rotation.from_quat(state["q"]).as_euler("ZYX")
        return np.concatenate([state["x"], state["v"], [roll, pitch, yaw], state["w"], state["rotor_speeds"]])

    sysd = analysis.discretize(plant, dt)
    Acl = np.asarray(sysd.A) - np.asarray(sysd.B) @ design.K
    linear = minimal(state) - s0
    worst_x = worst_pitch = 0.0
    for _ in range(steps):
        deviation = minimal(state) - s0
        worst_x = max(worst_x, abs(deviation[0] - linear[0]))
        worst_pitch = max(worst_pitch, abs(deviation[7] - linear[7]))
        command = hover.rotor_speeds + to_speeds @ (-design.K @ deviation)
        state = vehicle.step(state, {"cmd_motor_speeds": command}, dt)
        linear = Acl @ linear
    assert abs(minimal(state)[0]) < 0.01  # back near hover after 2 s
    assert worst_x < 1e-4  # of a 0.1 m offset (control.md: 2.9e-5 m)
    assert math.degrees(worst_pitch) < 0.02
