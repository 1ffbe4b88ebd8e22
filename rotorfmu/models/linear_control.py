"""A linear controller about an operating point, on the state of :mod:`rotorfmu.linear`.

The state s is position, velocity, ZYX Euler angles (roll, pitch, yaw) of
R(q) = Rz(yaw) Ry(pitch) Rx(roll), body rates and, with ``12 + n`` states, the rotor
speeds. About the reference s0 + t s0_dot the error is

    e = s - s0 - t s0_dot,      e_yaw wrapped to [-pi, pi)

and the law, with controller state xc (LQI integrals, an LQG estimate; none for a gain),

    u        = u0 - K e - Kc xc
    xc[k+1]  = Ad xc[k] + Bd e[k]

Sums run left to right from 0, as Python's ``sum``: on floats (the LinearController
FMU) and on casadi symbols (its native twin) the operations are the same.
"""

import math

from .rotation import euler_zyx_from_matrix, rotation_matrix
from .scalar import floor_mod

MAX_STATES = 16  # the most states and controller states the LinearController FMU holds
RIGID = 12  # x, v, (roll, pitch, yaw), w
YAW = 8  # the index of the yaw in s
TWO_PI = 2.0 * math.pi


def minimal_state(x, v, q, w, rotor_speeds=()):
    """s = (x, v, roll, pitch, yaw, w, rotor speeds) from a quaternion (qx, qy, qz, qw), as a list."""
    yaw, pitch, roll = euler_zyx_from_matrix(rotation_matrix(q))
    return [*x, *v, roll, pitch, yaw, *w, *rotor_speeds]


def wrapped(angle):
    """``angle`` in [-pi, pi)."""
    return floor_mod(angle + math.pi, TWO_PI) - math.pi


def state_error(s, s0, s0_dot, t):
    """e = s - s0 - t s0_dot with the yaw difference wrapped (entry :data:`YAW`)."""
    error = [a - b - t * c for a, b, c in zip(s, s0, s0_dot)]
    error[YAW] = wrapped(error[YAW])
    return error


def dot(row, column):
    """The sum of the products, left to right from 0."""
    return sum(a * b for a, b in zip(row, column))


def command(u0, K, Kc, error, xc):
    """u = u0 - K e - Kc xc, one entry per row of K (rows as sequences)."""
    return [u - dot(row, error) - dot(row_c, xc) for u, row, row_c in zip(u0, K, Kc)]


def advanced(Ad, Bd, xc, error):
    """xc one step on: Ad xc + Bd e, one entry per row of Ad."""
    return [dot(row_a, xc) + dot(row_b, error) for row_a, row_b in zip(Ad, Bd)]
