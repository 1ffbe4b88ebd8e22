"""Inertial measurement unit: accelerometer (specific force) and gyroscope.

The sensor frame S sits at p_BS in the body frame, rotated by R_BS (columns: the
sensor axes in body coordinates). Everything is done in the body frame, so the lever
arm is used consistently (RotorPy mixes a world-frame lever arm with body-frame rates):

    a_B = R^T (dv/dt - g_W) + dw/dt x p_BS + w x (w x p_BS)   specific force at S, body axes
    accel = R_BS^T a_B + b_a + sigma_a n_a
    gyro  = R_BS^T w   + b_g + sigma_g n_g

with n ~ N(0, 1) per axis and per sample. A noise density N (unit/sqrt(Hz)) sampled at
f_s gives sigma = N sqrt(f_s / 2), RotorPy's scaling. Each bias walks once per sample:
b <- b + W sqrt(1 / f_s) n_b for a random-walk density W (unit/(s sqrt(Hz))).
In hover the accelerometer reads +g along body z.
"""

from . import vec3
from .rotation import rotation_matrix


def specific_force(q, w, v_dot, w_dot, p_BS, R_BS, gravity):
    """Noise-free accelerometer reading in the sensor frame, m/s^2.

    Parameters
    ----------
    q : 4-sequence
        Body attitude (qx, qy, qz, qw).
    w, w_dot : 3-sequences
        Body rates and angular acceleration, body frame.
    v_dot : 3-sequence
        Linear acceleration of the centre of mass, world frame.
    p_BS : 3-sequence
        Sensor position in the body frame, m.
    R_BS : 3x3 tuple
        Sensor axes in body coordinates.
    gravity : 3-sequence
        Gravity vector in the world frame, e.g. (0, 0, -9.81).
    """
    R = rotation_matrix(q)
    a_body = vec3.transpose_matvec(R, vec3.sub(v_dot, gravity))
    lever = vec3.add(vec3.cross(w_dot, p_BS), vec3.cross(w, vec3.cross(w, p_BS)))
    return vec3.transpose_matvec(R_BS, vec3.add(a_body, lever))


def angular_rate(w, R_BS):
    """Noise-free gyroscope reading in the sensor frame, rad/s."""
    return vec3.transpose_matvec(R_BS, w)


def white_noise_sigma(noise_density, sampling_rate):
    """Standard deviation of one sample of white noise of density N at rate f_s."""
    return noise_density * (0.5 * sampling_rate) ** 0.5


def bias_walk(bias, random_walk, sampling_rate, gauss):
    """The bias after one sample period; ``gauss()`` returns N(0, 1) draws."""
    step = (1.0 / sampling_rate) ** 0.5
    return tuple(b + rw * step * gauss() for b, rw in zip(bias, random_walk))


def noisy(value, bias, sigma, gauss):
    """value + bias + sigma n per axis."""
    return tuple(v + b + s * gauss() for v, b, s in zip(value, bias, sigma))
