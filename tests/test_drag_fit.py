"""The drag fit recovers the coefficients that generated the data."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rotorfmu import vehicles
from rotorfmu.estimation import fit_drag
from rotorfmu.models import vec3
from rotorfmu.models.multirotor import MultirotorParams, body_wrench
from rotorfmu.models.rotation import rotation_matrix


def flight_data(params, rng, n=400, noise=0.0):
    v = rng.normal(scale=2.0, size=(n, 3))
    q = Rotation.random(n, random_state=1).as_quat()
    q = np.array([Rotation.from_rotvec(0.3 * r.as_rotvec() / np.pi).as_quat() for r in Rotation.from_quat(q)])
    w = rng.normal(scale=0.5, size=(n, 3))
    omega = rng.uniform(0.8, 1.2, size=(n, params.num_rotors)) * 470.0
    accel = []
    for vi, qi, wi, oi in zip(v, q, w, omega):
        airspeed = vec3.transpose_matvec(rotation_matrix(qi), vi)
        accel.append(np.array(body_wrench(params, wi, oi, airspeed)[0]) / params.mass)
    accel = np.array(accel) + rng.normal(scale=noise, size=(n, 3))
    return v, q, w, omega, accel


def test_recovers_hummingbird_coefficients_exactly_without_noise(rng):
    truth = vehicles.get("hummingbird")
    truth.update(c_Dx=0.011, c_Dy=0.004, c_Dz=0.02, k_d=3.1e-4, k_z=5.5e-4)
    params = MultirotorParams.from_quad_params(truth)
    fitted = fit_drag(params, *flight_data(params, rng))
    for name in ("c_Dx", "c_Dy", "c_Dz", "k_d", "k_z", "k_h"):
        assert fitted[name] == pytest.approx(truth[name], rel=1e-8), name
    assert fitted["rms_residual"] < 1e-10


def test_noisy_fit_is_close_and_non_negative(rng):
    truth = vehicles.get("crazyflie")  # no parasitic drag: the fit must find c_D near 0, never below
    params = MultirotorParams.from_quad_params(truth)
    fitted = fit_drag(params, *flight_data(params, rng, n=2000, noise=0.0102))
    assert fitted["k_d"] == pytest.approx(truth["k_d"], rel=0.05)
    assert fitted["k_z"] == pytest.approx(truth["k_z"], rel=0.05)
    assert all(fitted[f"c_D{a}"] >= 0 for a in "xyz")
    assert fitted["rms_residual"] == pytest.approx(0.0102, rel=0.1)


def test_the_thrust_fit_absorbs_a_mass_and_k_eta_that_are_off(rng):
    """With k_eta fitted too, what the accelerometer fixes is F / m: every fitted constant over the believed mass
    equals the true one over the true mass, whatever the believed mass and k_eta."""
    truth = vehicles.get("hummingbird")
    truth.update(c_Dx=0.011, c_Dy=0.004, c_Dz=0.02, k_d=3.1e-4, k_z=5.5e-4)
    params = MultirotorParams.from_quad_params(truth)
    data = flight_data(params, rng)
    off = MultirotorParams.from_quad_params({**truth, "mass": 1.04 * truth["mass"], "k_eta": 0.97 * truth["k_eta"]})
    fitted = fit_drag(off, *data, thrust=True)
    for name in ("k_eta", "c_Dx", "c_Dy", "c_Dz", "k_d", "k_z", "k_h"):
        assert fitted[name] / off.mass == pytest.approx(truth[name] / truth["mass"], rel=1e-8, abs=1e-14), name
    assert fitted["rms_residual"] < 1e-10
    assert fit_drag(off, *data)["rms_residual"] > 0.1  # without it the thrust error is left over
