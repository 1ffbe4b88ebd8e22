"""Motion capture: noisy position, velocity, attitude and body rates.

With n ~ N(0, 1) per axis and sigma = density sqrt(f_s / 2) (as the IMU):

    x_m = x + sigma_x n
    v_m = v + sigma_v n        (+ an occasional spike with artifacts on)
    w_m = w + sigma_w n        (+ an occasional spike with artifacts on)
    q_m = q (x) dq,  dq the rotation by the small angle vector sigma_att n

Artifacts (off by default, RotorPy's values): with probability p_v per sample a
velocity spike uniform in [-5, 5] m/s per axis, and with p_w a rate spike uniform in
[-1, 1] rad/s.
"""

from .scalar import cos, sin, sqrt


def quaternion_multiply(a, b):
    """Hamilton product a (x) b of quaternions (x, y, z, w)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def rotation_vector_quaternion(phi):
    """Unit quaternion of the rotation by angle |phi| about phi / |phi| (floats)."""
    angle = sqrt(phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2])
    if angle < 1e-12:
        return (0.5 * phi[0], 0.5 * phi[1], 0.5 * phi[2], 1.0)
    s = sin(0.5 * angle) / angle
    return (s * phi[0], s * phi[1], s * phi[2], cos(0.5 * angle))


def perturb_attitude(q, sigma, gauss):
    """q rotated by a small random body-frame rotation of std ``sigma`` rad per axis."""
    phi = tuple(s * gauss() for s in sigma)
    result = quaternion_multiply(q, rotation_vector_quaternion(phi))
    return result if result[3] >= 0 else tuple(-c for c in result)


def spike(probability, magnitude, uniform):
    """A 3-vector spike: zero, or with ``probability`` uniform in [-magnitude, magnitude].

    ``uniform()`` returns draws from U(0, 1).
    """
    if uniform() >= probability:
        return (0.0, 0.0, 0.0)
    return tuple(magnitude * (2.0 * uniform() - 1.0) for _ in range(3))
