"""Least-squares fit of the drag coefficients from flight data.

The body force is affine in the drag coefficients theta = (c_Dx, c_Dy, c_Dz, k_d, k_z, k_h)
(:func:`rotorfmu.models.multirotor.body_wrench` is a sum of terms each linear in one
coefficient), so with the force F(theta) at one sample,

    F(theta) = F(0) + sum_j theta_j (F(e_j) - F(0)),

and the accelerometer reads a = F / m. Stacking the three axes of every sample gives a
linear least-squares problem m a - F(0) = Phi theta, solved with theta >= 0 (drag does
not push). The regressors come from the model itself, so the fit cannot drift from
what the simulation and the filter compute.

With ``thrust=True`` the thrust constant k_eta joins theta (as a factor of the given
one, for the conditioning): the force is affine in it too. What the accelerometer then
pins down is F / m, so a mass or k_eta that is a few per cent off is absorbed into the
fitted k_eta and drag (all relative to the given mass).
"""

import numpy as np
from scipy.optimize import nnls

from ..models import vec3
from ..models.multirotor import MultirotorParams, body_wrench
from ..models.rotation import rotation_matrix

COEFFICIENTS = ("c_Dx", "c_Dy", "c_Dz", "k_d", "k_z", "k_h")
#: The thrust constant, fitted with ``thrust=True``.
THRUST = "k_eta"


def _with(params, k_eta=None, **coefficients):
    base = dict(
        mass=params.mass,
        inertia=params.inertia,
        rotor_positions=params.rotor_positions,
        rotor_directions=params.rotor_directions,
        k_eta=params.k_eta if k_eta is None else k_eta,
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


def fit_drag(params, velocity, attitude, body_rates, rotor_speeds, accel, wind=None, thrust=False):
    """Fit (c_Dx, c_Dy, c_Dz, k_d, k_z, k_h), and with ``thrust`` k_eta, to accelerometer data.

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
    thrust : bool
        Also fit the thrust constant k_eta (``params.k_eta`` is then only its scale).

    Returns
    -------
    dict
        The fitted coefficients by RotorPy's names (with ``thrust``, ``"k_eta"`` too),
        and ``rms_residual`` (m/s^2).
    """
    velocity, attitude, body_rates, rotor_speeds, accel = (
        np.asarray(a, dtype=float) for a in (velocity, attitude, body_rates, rotor_speeds, accel)
    )
    wind = np.zeros_like(velocity) if wind is None else np.asarray(wind, dtype=float)
    names = COEFFICIENTS + ((THRUST,) if thrust else ())
    scale = [params.k_eta if name == THRUST else 1.0 for name in names]
    zero = _with(params, k_eta=0.0 if thrust else None)
    units = [_with(params, **{"k_eta": zero.k_eta, name: s}) for name, s in zip(names, scale)]
    # the equations on columns of samples: each entry is the scalar model's operations on that sample
    airspeed = vec3.transpose_matvec(rotation_matrix(tuple(attitude.T)), vec3.sub(tuple(velocity.T), tuple(wind.T)))
    omega, rates = tuple(rotor_speeds.T), tuple(body_rates.T)
    f0 = np.array(np.broadcast_arrays(*body_wrench(zero, rates, omega, airspeed)[0])).T
    basis = [np.array(np.broadcast_arrays(*body_wrench(p, rates, omega, airspeed)[0])).T - f0 for p in units]
    Phi = np.stack(basis, axis=-1).reshape(-1, len(units))  # rows: sample 0 x, y, z, sample 1 x, ...
    y = (params.mass * accel - f0).reshape(-1)
    theta, _ = nnls(Phi, y)
    residual = (y - Phi @ theta) / params.mass
    fitted = dict(zip(names, (float(t * s) for t, s in zip(theta, scale))))
    fitted["rms_residual"] = float(np.sqrt(np.mean(residual**2)))
    return fitted
