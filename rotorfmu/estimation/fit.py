"""Least-squares fit of the drag coefficients from flight data.

The body force is affine in the drag coefficients theta = (c_Dx, c_Dy, c_Dz, k_d, k_z, k_h)
(:func:`rotorfmu.models.multirotor.body_wrench` is a sum of terms each linear in one
coefficient), so with the force F(theta) at one sample,

    F(theta) = F(0) + sum_j theta_j (F(e_j) - F(0)),

and the accelerometer reads a = F / m. Stacking the three axes of every sample gives a
linear least-squares problem m a - F(0) = Phi theta, solved with theta >= 0 (drag does
not push). The regressors come from the model itself, so the fit cannot drift from
what the simulation and the filter compute.
"""

import numpy as np
from scipy.optimize import nnls

from ..models import vec3
from ..models.multirotor import MultirotorParams, body_wrench
from ..models.rotation import rotation_matrix

COEFFICIENTS = ("c_Dx", "c_Dy", "c_Dz", "k_d", "k_z", "k_h")


def _with(params, **coefficients):
    base = dict(
        mass=params.mass,
        inertia=params.inertia,
        rotor_positions=params.rotor_positions,
        rotor_directions=params.rotor_directions,
        k_eta=params.k_eta,
        k_m=params.k_m,
        k_d=0.0,
        k_z=0.0,
        k_h=0.0,
        k_flap=params.k_flap,
        c_D=(0.0, 0.0, 0.0),
        gravity=params.gravity,
    )
    c_D = [coefficients.pop(f"c_D{axis}", 0.0) for axis in "xyz"]
    base.update(coefficients, c_D=c_D)
    return MultirotorParams(**base)


def fit_drag(params, velocity, attitude, body_rates, rotor_speeds, accel, wind=None):
    """Fit (c_Dx, c_Dy, c_Dz, k_d, k_z, k_h) to accelerometer data.

    Parameters
    ----------
    params : MultirotorParams
        The vehicle's known constants (mass, rotor geometry, k_eta); its drag is ignored.
    velocity : (N, 3) array
        World velocity, m/s.
    attitude : (N, 4) array
        Quaternions (qx, qy, qz, qw).
    body_rates : (N, 3) array
        rad/s.
    rotor_speeds : (N, n) array
        rad/s.
    accel : (N, 3) array
        Accelerometer specific force at the centre of mass, body axes, m/s^2.
    wind : (N, 3) array, optional
        World wind during the flight (default still air).

    Returns
    -------
    dict
        The fitted coefficients by RotorPy's names, and ``rms_residual`` (m/s^2).
    """
    velocity, attitude, body_rates, rotor_speeds, accel = (
        np.asarray(a, dtype=float) for a in (velocity, attitude, body_rates, rotor_speeds, accel)
    )
    wind = np.zeros_like(velocity) if wind is None else np.asarray(wind, dtype=float)
    zero = _with(params)
    units = [_with(params, **{name: 1.0}) for name in COEFFICIENTS]
    rows, targets = [], []
    for v, q, w, omega, a, u in zip(velocity, attitude, body_rates, rotor_speeds, accel, wind):
        airspeed = vec3.transpose_matvec(rotation_matrix(q), vec3.sub(v, u))
        f0 = np.array(body_wrench(zero, w, omega, airspeed)[0])
        basis = [np.array(body_wrench(p, w, omega, airspeed)[0]) - f0 for p in units]
        rows.append(np.column_stack(basis))
        targets.append(params.mass * a - f0)
    Phi = np.vstack(rows)
    y = np.concatenate(targets)
    theta, _ = nnls(Phi, y)
    residual = (y - Phi @ theta) / params.mass
    fitted = dict(zip(COEFFICIENTS, (float(t) for t in theta)))
    fitted["rms_residual"] = float(np.sqrt(np.mean(residual**2)))
    return fitted
