"""RotorPy 3.0.0's wind-filter model: Euler angles, body velocity and wind, near level flight, Euler steps.

State (9): three Euler angles, the body velocity (u, v, w) and the wind (w_x, w_y, w_z),
which is held constant. Input: (T/m, p, q, r) with T the commanded collective thrust and
(p, q, r) the body rates. With the airspeed v_a = |(u, v, w) - wind| and k_i = c_Di / m:

    u' = -k_x (u - w_x) v_a + g theta + v r - w p     (RotorPy's: the kinematic term is w q)
    v' = -k_y (v - w_y) v_a - g phi   + w p - u r
    w' = T/m - k_z (w - w_z) v_a - g  + u q - v p

Measurement (9): the angles, the body velocity, and the specific force
(-k_x (u - w_x) v_a, -k_y (v - w_y) v_a, T/m - k_z (w - w_z) v_a). The angle measurement
is mocap's ``as_euler('zyx')`` = (yaw, pitch, roll), matched to the first three states as
RotorPy does. The two filters order their angle equations differently; :func:`euler_rates`
takes the filter's ``order``.
"""

import copy

import numpy as np
from scipy.spatial.transform import Rotation

GRAVITY = 9.81


def drag_gains(quad_params):
    """(k_x, k_y, k_z) = c_D / m of ``quad_params``."""
    m = float(quad_params["mass"])
    return np.array([float(quad_params.get(k, 0.0)) for k in ("c_Dx", "c_Dy", "c_Dz")]) / m


def euler_rates(x, u, order):
    """The three angle rates of RotorPy's EKF (``order='ekf'``: phi, theta, psi) or UKF (``'ukf'``: psi, theta, phi)."""
    p, q, r = u[1], u[2], u[3]
    if order == "ekf":
        return np.array([p + x[0] * x[1] * q + x[2] * r, q - x[0] * r, x[0] * q + r])
    return np.array([x[2] * q + r, q - x[2] * r, p + x[2] * x[1] * q + x[0] * r])


def velocity_rates(x, u, k, g=GRAVITY, order="ekf"):
    """(u', v', w') of the module text; the UKF's roll is its third angle, the EKF's its first."""
    roll, pitch = (x[0], x[1]) if order == "ekf" else (x[2], x[1])
    air = x[3:6] - x[6:9]
    va = np.sqrt(air @ air)
    p, q, r = u[1], u[2], u[3]
    return np.array(
        [
            -k[0] * air[0] * va + g * pitch + x[4] * r - x[5] * p,
            -k[1] * air[1] * va - g * roll + x[5] * p - x[3] * r,
            u[0] - k[2] * air[2] * va - g + x[3] * q - x[4] * p,
        ]
    )


def process(x, u, k, dt, order):
    """One Euler step of the state."""
    return x + dt * np.concatenate((euler_rates(x, u, order), velocity_rates(x, u, k, order=order), np.zeros(3)))


def measurement_model(x, u, k):
    """The predicted measurement of state ``x``."""
    air = x[3:6] - x[6:9]
    va = np.sqrt(air @ air)
    specific_force = -k * air * va + np.array([0.0, 0.0, u[0]])
    return np.concatenate((x[0:3], x[3:6], specific_force))


def control_vector(ground_truth_state, controller_command, mass):
    """(T/m, p, q, r): the commanded thrust over the mass, and the true body rates (RotorPy's choice)."""
    w = np.asarray(ground_truth_state["w"], dtype=float)
    return np.array([float(np.ravel(controller_command["cmd_thrust"])[0]) / mass, w[0], w[1], w[2]])


def measurement(imu_measurement, mocap_measurement):
    """(mocap angles as_euler('zyx'), mocap velocity in the body frame, accelerometer)."""
    orientation = Rotation.from_quat(copy.deepcopy(np.asarray(mocap_measurement["q"], dtype=float)))
    body_speed = orientation.as_matrix().T @ np.asarray(mocap_measurement["v"], dtype=float)
    return np.concatenate((orientation.as_euler("zyx"), body_speed, np.asarray(imu_measurement["accel"], float)))
