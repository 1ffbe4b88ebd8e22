"""The wind UKF's equations: convergence on a vehicle the model describes, covariance health."""

import random

import numpy as np
import pytest

from rotorfmu import vehicles
from rotorfmu.models import linalg, ukf
from rotorfmu.models.multirotor import MultirotorParams, body_wrench, hover_rotor_speed
from rotorfmu.models.rotation import quaternion_from_euler_zyx, rotation_matrix
from rotorfmu.models.wind_estimation import HeldInputForce, WindUKF, specific_force, step_averaged_speeds


@pytest.mark.parametrize("name", ["crazyflie", "hummingbird"])
def test_estimates_a_steady_wind_from_noisy_sensors(name):
    """Hover in a steady wind, sensors with RotorPy's default noise: the estimate converges.

    The Crazyflie has no parasitic drag: the wind shows only through rotor drag.
    """
    params = MultirotorParams.from_quad_params(vehicles.get(name))
    omega = [hover_rotor_speed(params)] * 4
    q = quaternion_from_euler_zyx(0.4, 0.05, -0.03)
    w = (0.01, -0.02, 0.0)
    wind = (1.5, -2.0, 0.5)
    v = (0.2, -0.1, 0.0)
    gen = random.Random(7)
    estimator = WindUKF(params, 0.01)
    R = rotation_matrix(q)
    errors = []
    for _ in range(600):
        accel = specific_force(params, R, v, wind, w, omega)
        estimator.step(
            q, w, omega, [c + 0.007 * gen.gauss(0, 1) for c in v], [a + 0.0102 * gen.gauss(0, 1) for a in accel]
        )
        errors.append(np.subtract(estimator.wind, wind))
    rmse_last_second = np.sqrt(np.mean(np.square(errors[-100:]), axis=0))
    assert np.all(rmse_last_second < 0.1), rmse_last_second
    P = np.array(estimator.covariance)
    np.testing.assert_array_equal(P, P.T)
    assert np.all(np.linalg.eigvalsh(P) > 0)
    assert estimator.repairs == 0


def test_unscented_transform_is_exact_for_linear_maps():
    sigma = ukf.SigmaPoints(3, alpha=0.5, beta=2.0, kappa=0.0)
    mean = [1.0, -2.0, 0.5]
    cov = [[2.0, 0.3, 0.0], [0.3, 1.0, -0.2], [0.0, -0.2, 0.5]]
    A = np.array([[1.0, 2.0, 0.0], [0.0, 1.0, -1.0], [3.0, 0.0, 1.0]])
    m, P, _, repaired = ukf.predict(sigma, mean, cov, lambda s: list(A @ s), linalg.identity(3, 0.0))
    np.testing.assert_allclose(m, A @ mean, atol=1e-12)
    np.testing.assert_allclose(P, A @ np.array(cov) @ A.T, atol=1e-12)
    assert not repaired


def test_cholesky_repair_of_an_indefinite_matrix():
    bad = [[1.0, 2.0], [2.0, 1.0]]  # eigenvalues 3 and -1
    with pytest.raises(ValueError):
        linalg.cholesky(bad)
    L, repaired = ukf.robust_cholesky(bad)
    assert repaired
    assert np.all(np.isfinite(L))


def test_cholesky_matches_numpy(rng):
    A = rng.normal(size=(6, 6))
    M = A @ A.T + 6 * np.eye(6)
    L = np.array(linalg.cholesky(M.tolist()))
    np.testing.assert_allclose(L, np.linalg.cholesky(M), rtol=1e-12, atol=1e-14)
    B = rng.normal(size=(6, 2))
    np.testing.assert_allclose(linalg.cholesky_solve(L.tolist(), B.tolist()), np.linalg.solve(M, B), rtol=1e-10)


def test_non_finite_measurement_never_reaches_the_estimate():
    params = MultirotorParams.from_quad_params(vehicles.get("crazyflie"))
    omega = [hover_rotor_speed(params)] * 4
    estimator = WindUKF(params, 0.01)
    before = list(estimator.mean)
    repaired = estimator.step((0, 0, 0, 1), (0, 0, 0), omega, [float("nan"), 0.0, 0.0], [0.0, 0.0, 9.81])
    assert repaired
    assert estimator.corrected_mean == before
    assert all(np.isfinite(estimator.mean)) and all(np.isfinite(np.ravel(estimator.covariance)))
    np.testing.assert_allclose(estimator.wind, before[3:6], atol=1e-12)


@pytest.mark.parametrize("aero", [True, False])
def test_held_input_force_is_body_wrench_regrouped(rng, aero):
    """The filter's per-step force model equals the simulation's body force, to rounding."""
    quad_params = vehicles.get("hummingbird")
    quad_params.update(c_Dx=0.011, c_Dy=0.004, c_Dz=0.02, k_d=3.1e-4, k_z=5.5e-4, k_h=4e-3)
    params = MultirotorParams.from_quad_params(quad_params, aero=aero)
    for _ in range(20):
        w = rng.normal(scale=2.0, size=3)
        omega = rng.uniform(300, 700, size=4)
        force = HeldInputForce(params, w, omega)
        for airspeed in rng.normal(scale=4.0, size=(5, 3)):
            expected = np.array(body_wrench(params, w, omega, airspeed)[0]) / params.mass
            np.testing.assert_allclose(force(*airspeed), expected, rtol=1e-12, atol=1e-12)


def test_prediction_follows_the_motor_response_inside_the_step():
    """Rotors spinning up within a step: the averaged prediction matches the vehicle's exact
    motor coupling; holding the speeds would read the extra thrust as a gust."""
    from rotorfmu.models import motors
    from rotorfmu.models.multirotor import step as vehicle_step

    quad_params = vehicles.get("hummingbird")
    params = MultirotorParams.from_quad_params(quad_params)
    tau, h = quad_params["tau_m"], 0.01
    omega = [hover_rotor_speed(params)] * 4
    target = [1400.0, 300.0, 1400.0, 300.0]
    omega_dot = [(c - o) / tau for c, o in zip(target, omega)]
    q, w, v, wind = (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0), (1.0, -0.5, 0.2), (2.0, 0.0, 0.0)
    _, v_true, _, _ = vehicle_step(
        params, (0, 0, 0), v, q, w, omega, omega_dot, wind, h, tau, motors.FIRST_ORDER_LAG, substeps=8
    )
    errors = {}
    for label, dot in (("averaged", omega_dot), ("held", None)):
        estimator = WindUKF(params, h, tau_m=tau)
        process, _ = estimator._models(q, w, omega, dot)
        errors[label] = np.abs(np.subtract(process([*v, *wind])[0:3], v_true)).max()
    assert errors["averaged"] < 1e-3 < 0.1 < errors["held"], errors


def test_step_averaged_speeds_are_the_means_of_the_response():
    tau, h = 0.005, 0.01
    omega, omega_dot = [400.0, 900.0], [2e5, -8e4]
    means, squares = step_averaged_speeds(omega, omega_dot, tau, h)
    s = np.linspace(0.0, h, 200001)
    for i in range(2):
        response = omega[i] + tau * omega_dot[i] * (1 - np.exp(-s / tau))
        assert means[i] == pytest.approx(np.trapezoid(response, s) / h, rel=1e-9)
        assert squares[i] == pytest.approx(np.trapezoid(response**2, s) / h, rel=1e-9)
    assert step_averaged_speeds(omega, None, tau, h) == (omega, [o * o for o in omega])
