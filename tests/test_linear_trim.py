"""Trim against hand-derived physics and against RotorPy's equations (rotorpy as oracle)."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.spatial.transform import Rotation

from rotorfmu import vehicles
from rotorfmu.errors import UserError
from rotorfmu.linear import TrimError, trim
from rotorfmu.models.multirotor import MultirotorParams, rigid_body_derivative

G = 9.81


def _balance_with_models(quad_params, op):
    """dv/dt and dw/dt at the trim from the models' float path (not casadi)."""
    p = MultirotorParams.from_quad_params(quad_params)
    _, v_dot, _, w_dot = rigid_body_derivative(
        p, tuple(op.v), tuple(op.q), tuple(op.w), tuple(op.rotor_speeds), tuple(op.wind)
    )
    return np.array(v_dot + w_dot)


def _balance_with_rotorpy(quad_params, op):
    """dv/dt and dw/dt at the trim from rotorpy.vehicles.multirotor.Multirotor._s_dot_fn."""
    from rotorpy.vehicles.multirotor import Multirotor

    vehicle = Multirotor(quad_params)
    s = np.concatenate([op.x, op.v, op.q, op.w, op.wind, op.rotor_speeds])
    s_dot = vehicle._s_dot_fn(0.0, s, op.rotor_speeds)
    return np.concatenate([s_dot[3:6], s_dot[10:13]])


@pytest.mark.parametrize("name", sorted(vehicles.VEHICLES))
def test_hover_rotor_speed_is_sqrt_mg_over_n_k_eta(name):
    qp = vehicles.get(name)
    op = trim(name)
    expected = math.sqrt(qp["mass"] * G / (qp["num_rotors"] * qp["k_eta"]))
    np.testing.assert_allclose(op.rotor_speeds, expected, rtol=1e-12)
    np.testing.assert_allclose(op.q, [0, 0, 0, 1], atol=1e-14)
    assert op.roll == pytest.approx(0, abs=1e-14) and op.pitch == pytest.approx(0, abs=1e-14)
    np.testing.assert_array_equal(op.w, 0.0)


def test_hover_with_yaw_keeps_level_and_turns_the_quaternion():
    op = trim("hummingbird", yaw=0.7)
    np.testing.assert_allclose(op.q, Rotation.from_euler("z", 0.7).as_quat(), atol=1e-14)


def _forward_flight_by_hand(qp, speed):
    """Rotor drag only (C_D = k_h = k_flap = 0), airspeed along world x, equal rotor speeds.

    Pitch theta tilts thrust forward; the body airspeed is (V cos, 0, V sin). Per rotor:
    H_x = -k_d W V cos, F_z = k_eta W^2 - k_z W V sin. Force balance in the body frame,
    n H_x = -m g sin and n F_z = m g cos, gives
        tan(theta) = n k_d W V / (m g),
        n k_eta W^2 - n k_z V sin(theta) W - m g cos(theta) = 0.
    """
    n, m, kd, kz, ke = qp["num_rotors"], qp["mass"], qp["k_d"], qp["k_z"], qp["k_eta"]

    def rotor_speed(theta):
        b = n * kz * speed * math.sin(theta)
        return (b + math.sqrt(b * b + 4 * n * ke * m * G * math.cos(theta))) / (2 * n * ke)

    def force_x(theta):
        return n * kd * rotor_speed(theta) * speed * math.cos(theta) - m * G * math.sin(theta)

    theta = brentq(force_x, 0.0, 1.5, xtol=1e-15)
    return theta, rotor_speed(theta)


def test_crazyflie_forward_flight_at_5_m_s_matches_hand_derived_rotor_drag_balance():
    qp = vehicles.get("crazyflie")
    assert qp["c_Dx"] == qp["c_Dy"] == qp["c_Dz"] == qp["k_h"] == qp["k_flap"] == 0.0
    theta, omega = _forward_flight_by_hand(qp, 5.0)
    op = trim("crazyflie", velocity=(5, 0, 0))
    assert op.pitch == pytest.approx(theta, rel=1e-10)
    assert op.roll == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(op.rotor_speeds, omega, rtol=1e-11)
    # and the hand-computed figures of this trim: pitch 7.11 deg, mean rotor speed 1791.85 rad/s
    assert math.degrees(op.pitch) == pytest.approx(7.11, abs=0.005)
    assert op.rotor_speeds.mean() == pytest.approx(1791.85, abs=0.005)


@pytest.mark.parametrize("speed", [1.0, 2.0, 12.0])
def test_forward_flight_table_follows_the_hand_derivation(speed):
    theta, omega = _forward_flight_by_hand(vehicles.get("crazyflie"), speed)
    op = trim("crazyflie", velocity=(speed, 0, 0))
    assert op.pitch == pytest.approx(theta, rel=1e-10)
    np.testing.assert_allclose(op.rotor_speeds, omega, rtol=1e-11)


def test_hover_in_an_equal_headwind_trims_like_forward_flight():
    flying = trim("crazyflie", velocity=(5, 0, 0))
    hovering = trim("crazyflie", wind=(-5, 0, 0))
    np.testing.assert_allclose(hovering.rotor_speeds, flying.rotor_speeds, rtol=1e-13)
    np.testing.assert_allclose(hovering.euler, flying.euler, atol=1e-13)
    np.testing.assert_array_equal(hovering.v, 0.0)
    np.testing.assert_array_equal(hovering.wind, [-5, 0, 0])


@pytest.mark.parametrize(
    "name, velocity, wind, yaw",
    [
        ("hummingbird", (5, 0, 0), (0, 0, 0), 0.0),
        ("hummingbird", (3, -2, 0.5), (1, -0.5, 0.2), 0.3),
        ("crazyflie", (2, 1, -0.3), (0.5, 0.5, 0), -1.0),
        ("crazyflie_brushless", (4, 0, 0), (0, 2, 0), 2.0),
    ],
)
def test_trim_balances_rotorpys_own_equations(name, velocity, wind, yaw):
    qp = vehicles.get(name)
    op = trim(name, velocity=velocity, wind=wind, yaw=yaw)
    residual = _balance_with_rotorpy(qp, op)
    assert np.max(np.abs(residual)) < 1e-9
    assert Rotation.from_quat(op.q).as_euler("ZYX")[0] == pytest.approx(yaw, abs=1e-12)


def test_hexarotor_trims_at_equal_speeds_and_balances_the_models():
    qp = vehicles.get("hexarotor")
    op = trim("hexarotor", velocity=(6, 2, 0), wind=(0, 1, 0), yaw=0.4)
    assert len(op.rotor_speeds) == 6
    assert np.ptp(op.rotor_speeds) < 1e-9 * op.rotor_speeds.mean()  # symmetric frame
    assert np.max(np.abs(_balance_with_models(qp, op))) < 1e-9


def test_off_centre_hexarotor_newton_and_ipopt_both_balance_and_ipopt_deviates_least():
    qp = vehicles.get("hexarotor")
    for key in qp["rotor_pos"]:
        qp["rotor_pos"][key] = qp["rotor_pos"][key] + np.array([0.03, 0.01, 0.0])
    newton = trim(qp, velocity=(4, 0, 0), method="newton")
    ipopt = trim(qp, velocity=(4, 0, 0), method="ipopt")
    assert (newton.method, ipopt.method) == ("newton", "ipopt")
    for op in (newton, ipopt):
        assert np.max(np.abs(_balance_with_models(qp, op))) < 1e-8
        assert np.ptp(op.rotor_speeds) > 50.0  # the off-centre mass needs unequal speeds

    def spread(op):
        return float(np.sum((op.rotor_speeds - op.rotor_speeds.mean()) ** 2))

    assert spread(ipopt) <= spread(newton)
    np.testing.assert_allclose(ipopt.rotor_speeds, newton.rotor_speeds, rtol=0.02)


def test_newton_and_ipopt_agree_on_a_quadrotor():
    a = trim("hummingbird", velocity=(5, 1, 0), method="newton")
    b = trim("hummingbird", velocity=(5, 1, 0), method="ipopt")
    np.testing.assert_allclose(a.rotor_speeds, b.rotor_speeds, rtol=1e-9)
    np.testing.assert_allclose(a.euler, b.euler, atol=1e-9)


def test_a_vehicle_three_times_too_heavy_raises_and_says_by_how_much():
    qp = vehicles.get("crazyflie")
    qp["mass"] *= 3
    max_thrust = qp["num_rotors"] * qp["k_eta"] * qp["rotor_speed_max"] ** 2
    ratio = qp["mass"] * G / max_thrust
    with pytest.raises(TrimError) as caught:
        trim(qp)
    assert isinstance(caught.value, ValueError)
    assert caught.value.thrust_ratio == pytest.approx(ratio, rel=1e-10)
    assert f"{ratio:.2f}x the maximum thrust" in str(caught.value)
    assert "rotor_speed_max = 2500" in str(caught.value)


def test_a_speed_beyond_the_rotors_raises_with_the_largest_trimmable_airspeed():
    qp = vehicles.get("crazyflie")
    with pytest.raises(TrimError) as caught:
        trim("crazyflie", velocity=(100, 0, 0))
    limit = caught.value.max_airspeed
    assert 10 < limit < 100
    assert f"{limit:.2f} m/s" in str(caught.value)
    # just inside, the fastest rotor is at the limit; just outside, there is no trim
    inside = trim("crazyflie", velocity=(limit * (1 - 1e-6), 0, 0))
    assert inside.rotor_speeds.max() == pytest.approx(qp["rotor_speed_max"], rel=1e-4)
    with pytest.raises(TrimError):
        trim("crazyflie", velocity=(limit * 1.01, 0, 0))


def test_bad_requests_are_user_errors():
    with pytest.raises(UserError, match="unknown vehicle"):
        trim("blimp")
    with pytest.raises(UserError, match="velocity"):
        trim("crazyflie", velocity=(1, 2))
    with pytest.raises(UserError, match="method"):
        trim("crazyflie", method="secant")


def test_rotors_that_cannot_balance_the_yaw_moment_are_refused():
    from rotorfmu.parameters._geometry import ring

    tricopter = vehicles.get("hummingbird")
    tricopter.update(num_rotors=3, rotor_pos=ring(0.17, 3, 0.0), rotor_directions=np.array([1, -1, 1]))
    same_way = vehicles.get("hummingbird")
    same_way["rotor_directions"] = np.array([1, 1, 1, 1])
    for qp in (tricopter, same_way):
        with pytest.raises(TrimError, match="span only 2 of the 3 body moments"):
            trim(qp)


def test_high_speed_trim_follows_the_branch_from_hover():
    """At 29.5 m/s the hover guess lands on a branch with negative rotor speeds; the
    trim continues from hover instead (the refusal used to quote 29.50 m/s as the limit)."""
    op = trim("hummingbird", velocity=(29.5, 0.0, 0.0))
    assert op.rotor_speeds.min() >= 0.0 and op.residual < 1e-9
    assert np.degrees(op.pitch) == pytest.approx(79.0, abs=0.1)
