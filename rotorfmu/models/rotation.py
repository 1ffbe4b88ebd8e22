"""Attitude: unit quaternions ``q = (qx, qy, qz, qw)``, scalar last, body to world.

The rotation matrix R(q) maps body-frame vectors to the world frame. It is built from
q / |q|, so a quaternion that has drifted off the unit sphere inside an integration
step still gives a proper rotation (as scipy's ``Rotation.from_quat`` does).
"""

from .scalar import atan2, clip, cos, sin, sqrt


def rotation_matrix(q):
    """R(q) for a quaternion (qx, qy, qz, qw), normalised first."""
    x, y, z, w = q
    s = 2.0 / (x * x + y * y + z * z + w * w)
    return (
        (1.0 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)),
        (s * (x * y + z * w), 1.0 - s * (x * x + z * z), s * (y * z - x * w)),
        (s * (x * z - y * w), s * (y * z + x * w), 1.0 - s * (x * x + y * y)),
    )


def quaternion_derivative(q, w):
    """dq/dt = 1/2 G(q)^T w for body rates w (Graf, "Quaternions and dynamics").

    No norm-keeping term: the integrator renormalises after each step.
    """
    qx, qy, qz, qw = q
    wx, wy, wz = w
    return (
        0.5 * (qw * wx - qz * wy + qy * wz),
        0.5 * (qz * wx + qw * wy - qx * wz),
        0.5 * (-qy * wx + qx * wy + qw * wz),
        0.5 * (-qx * wx - qy * wy - qz * wz),
    )


def normalized(q):
    """q / |q|."""
    n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return (q[0] / n, q[1] / n, q[2] / n, q[3] / n)


def _shepperd(m, k):
    """The quaternion of R computed from its largest squared component: k = 0, 1, 2 (qx, qy, qz) or 3 (qw)."""
    if k == 3:
        qw = 0.5 * sqrt(1.0 + m[0][0] + m[1][1] + m[2][2])
        f = 0.25 / qw
        return ((m[2][1] - m[1][2]) * f, (m[0][2] - m[2][0]) * f, (m[1][0] - m[0][1]) * f, qw)
    if k == 0:
        qx = 0.5 * sqrt(1.0 + m[0][0] - m[1][1] - m[2][2])
        f = 0.25 / qx
        return (qx, (m[0][1] + m[1][0]) * f, (m[0][2] + m[2][0]) * f, (m[2][1] - m[1][2]) * f)
    if k == 1:
        qy = 0.5 * sqrt(1.0 - m[0][0] + m[1][1] - m[2][2])
        f = 0.25 / qy
        return ((m[0][1] + m[1][0]) * f, qy, (m[1][2] + m[2][1]) * f, (m[0][2] - m[2][0]) * f)
    qz = 0.5 * sqrt(1.0 - m[0][0] - m[1][1] + m[2][2])
    f = 0.25 / qz
    return ((m[0][2] + m[2][0]) * f, (m[1][2] + m[2][1]) * f, qz, (m[1][0] - m[0][1]) * f)


def quaternion_from_matrix(m):
    """The unit quaternion (qx, qy, qz, qw) with qw >= 0 of a rotation matrix.

    Shepperd's method: the formula built on the largest of the four squared components
    (from the trace and the diagonal) is the accurate one. On floats only that branch is
    evaluated; on casadi symbols all four are, and ``casadi.if_else`` picks one.
    """
    trace = m[0][0] + m[1][1] + m[2][2]
    if isinstance(trace, (int, float)):
        candidates = (m[0][0], m[1][1], m[2][2], trace)
        q = _shepperd(m, max(range(4), key=lambda i: candidates[i]))
        return q if q[3] >= 0 else tuple(-c for c in q)
    import casadi as ca

    use_trace = ca.logic_and(ca.logic_and(trace >= m[0][0], trace >= m[1][1]), trace >= m[2][2])
    use_x = ca.logic_and(m[0][0] >= m[1][1], m[0][0] >= m[2][2])
    use_y = m[1][1] >= m[2][2]
    branches = [_shepperd(m, k) for k in range(4)]
    q = [
        ca.if_else(
            use_trace,
            branches[3][i],
            ca.if_else(use_x, branches[0][i], ca.if_else(use_y, branches[1][i], branches[2][i])),
        )
        for i in range(4)
    ]
    sign = ca.if_else(q[3] < 0, -1.0, 1.0)
    return tuple(sign * c for c in q)


def quaternion_from_euler_zyx(yaw, pitch, roll):
    """Quaternion of R = Rz(yaw) Ry(pitch) Rx(roll) (aerospace yaw-pitch-roll)."""
    cy, sy = cos(0.5 * yaw), sin(0.5 * yaw)
    cp, sp = cos(0.5 * pitch), sin(0.5 * pitch)
    cr, sr = cos(0.5 * roll), sin(0.5 * roll)
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


def euler_zyx_from_matrix(m):
    """(yaw, pitch, roll) of R = Rz(yaw) Ry(pitch) Rx(roll), pitch in [-pi/2, pi/2]."""
    yaw = atan2(m[1][0], m[0][0])
    pitch = -_asin(clip(m[2][0], -1.0, 1.0))
    roll = atan2(m[2][1], m[2][2])
    return yaw, pitch, roll


def _asin(x):
    return atan2(x, sqrt(1.0 - x * x))
