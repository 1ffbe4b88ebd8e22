"""Control allocation f <-> (T, M) against RotorPy 3.0.0 and linear algebra."""

import casadi as ca
import numpy as np
import pytest
from rotorpy.controllers.quadrotor_control import SE3Control

from rotorfmu import vehicles
from rotorfmu.models import allocation, linalg
from rotorfmu.models.multirotor import inertia_and_rotors

ROTORPY_VEHICLES = ["crazyflie", "crazyflie_brushless", "hummingbird"]


def layout(name):
    quad_params = vehicles.get(name)
    _, positions, directions = inertia_and_rotors(quad_params)
    return quad_params, positions, directions


@pytest.mark.parametrize("name", ROTORPY_VEHICLES)
def test_four_rotors_equal_rotorpy_inverse(name):
    quad_params, positions, directions = layout(name)
    oracle = SE3Control(quad_params)
    B = allocation.f_to_TM(positions, directions, quad_params["k_eta"], quad_params["k_m"])
    A = allocation.TM_to_f(positions, directions, quad_params["k_eta"], quad_params["k_m"])
    np.testing.assert_array_equal(np.array(B), oracle.f_to_TM)
    np.testing.assert_allclose(np.array(A), oracle.TM_to_f, rtol=1e-14, atol=1e-14 * np.abs(oracle.TM_to_f).max())


def test_crazyflie_numbers_from_the_reference():
    quad_params, positions, directions = layout("crazyflie")
    A = np.array(allocation.TM_to_f(positions, directions, quad_params["k_eta"], quad_params["k_m"]))
    np.testing.assert_allclose(np.abs(A), [[0.25, 8.222172, 8.222172, 7.371795]] * 4, rtol=1e-6)


@pytest.mark.parametrize("n", [5, 6, 8])
def test_more_rotors_minimum_norm(n, rng):
    quad_params = vehicles.get("hexarotor")
    positions = [(0.3 * np.cos(2 * np.pi * i / n + 0.2), 0.3 * np.sin(2 * np.pi * i / n + 0.2), 0.0) for i in range(n)]
    directions = [(-1) ** i for i in range(n)]
    B = np.array(allocation.f_to_TM(positions, directions, quad_params["k_eta"], quad_params["k_m"]))
    A = np.array(allocation.TM_to_f(positions, directions, quad_params["k_eta"], quad_params["k_m"]))
    np.testing.assert_allclose(B @ A, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(A, np.linalg.pinv(B), rtol=1e-11, atol=1e-12 * np.abs(A).max())
    # Minimum norm: any other split f + null-space component is longer.
    tm = rng.normal(size=4)
    f = A @ tm
    null = np.linalg.svd(B)[2][4:].T
    for _ in range(20):
        other = f + null @ rng.normal(size=null.shape[1])
        assert np.linalg.norm(other) >= np.linalg.norm(f)


def test_hexarotor_parameter_set():
    quad_params, positions, directions = layout("hexarotor")
    B = np.array(allocation.f_to_TM(positions, directions, quad_params["k_eta"], quad_params["k_m"]))
    A = np.array(allocation.TM_to_f(positions, directions, quad_params["k_eta"], quad_params["k_m"]))
    np.testing.assert_allclose(B @ A, np.eye(4), atol=1e-12)
    # Pure thrust splits evenly.
    np.testing.assert_allclose(A @ [6.0, 0, 0, 0], [1.0] * 6, rtol=1e-14)


def test_three_rotors_least_squares():
    positions = [(0.2 * np.cos(a), 0.2 * np.sin(a), 0.0) for a in (0.0, 2.1, 4.2)]
    B = np.array(allocation.f_to_TM(positions, [1, -1, 1], 1e-5, 1e-7))
    A = np.array(allocation.TM_to_f(positions, [1, -1, 1], 1e-5, 1e-7))
    np.testing.assert_allclose(A, np.linalg.pinv(B), rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("n", [1, 2, 5, 12, 40])
def test_solve_matches_numpy(n, rng):
    M = rng.normal(size=(n, n))
    b = rng.normal(size=n)
    np.testing.assert_allclose(linalg.solve(M.tolist(), b.tolist()), np.linalg.solve(M, b), rtol=1e-9, atol=1e-10)
    B = rng.normal(size=(n, 3))
    np.testing.assert_allclose(linalg.solve(M.tolist(), B.tolist()), np.linalg.solve(M, B), rtol=1e-9, atol=1e-10)
    np.testing.assert_allclose(linalg.inverse(M.tolist()), np.linalg.inv(M), rtol=1e-9, atol=1e-10)


def test_solve_needs_pivoting():
    # A zero leading entry: elimination without row exchanges would divide by zero.
    assert linalg.solve([[0.0, 1.0], [1.0, 0.0]], [2.0, 3.0]) == [3.0, 2.0]


def test_singular_raises():
    with pytest.raises(ZeroDivisionError):
        linalg.solve([[1.0, 2.0], [2.0, 4.0]], [1.0, 1.0])
    with pytest.raises(ZeroDivisionError):  # all rotors on a line: no roll moment
        allocation.TM_to_f([(1, 0, 0), (-1, 0, 0), (2, 0, 0), (-2, 0, 0)], [1, -1, 1, -1], 1.0, 0.1)


def test_allocate_on_symbols():
    quad_params, positions, directions = layout("crazyflie")
    A = allocation.TM_to_f(positions, directions, quad_params["k_eta"], quad_params["k_m"])
    T = ca.SX.sym("T")
    M = ca.SX.sym("M", 3)
    f = allocation.allocate(A, T, [M[0], M[1], M[2]])
    fun = ca.Function("f", [T, M], [ca.vertcat(*f)])
    np.testing.assert_allclose(
        np.array(fun(0.3, [1e-3, -2e-3, 5e-4])).ravel(), np.array(A) @ [0.3, 1e-3, -2e-3, 5e-4], rtol=1e-15
    )
    jacobian = ca.Function("J", [T, M], [ca.jacobian(ca.vertcat(*f), ca.vertcat(T, M))])
    np.testing.assert_allclose(np.array(jacobian(0, [0, 0, 0])), np.array(A), rtol=1e-15)
