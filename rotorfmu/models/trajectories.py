"""Reference trajectories as flat outputs: RotorPy's hover, circle, Lissajous, step.

A quadrotor is differentially flat in (x, psi): position and yaw with their
derivatives determine the whole state and input. Every trajectory here returns a
:class:`FlatOutput` of

    x, x_dot, x_ddot, x_dddot, x_ddddot    position (m) and its first four derivatives
    yaw, yaw_dot, yaw_ddot                 psi (rad) and two derivatives

for a time t (s). The laws are RotorPy 3.0.0's, except that the yaw second
derivatives are the true d^2 psi / dt^2 and the circle's vertical jerk has the right
sign (RotorPy's are wrong, see below).

Hover (``HoverTraj``)
    x = x0, all derivatives 0, psi = 0.

3-D circle (``ThreeDCircularTraj``), w_k = 2 pi f_k per axis:

    x = (c_x + r_x cos w_x t,  c_y + r_y sin w_y t,  c_z + r_z sin w_z t)

    and its analytic derivatives. (RotorPy's jerk has the wrong sign on z: it returns
    +r_z w_z^3 cos w_z t; d^3/dt^3 of r_z sin w_z t is -r_z w_z^3 cos w_z t. The SE(3)
    controller does not use the jerk.) With ``yaw_bool``:
    psi = 0.4 pi sin 2.5 t,  psi' = pi cos 2.5 t,  psi'' = -2.5 pi sin 2.5 t.
    (RotorPy returns +2.5 pi sin 2.5 t for psi'': the sign is wrong.)

2-D Lissajous (``TwoDLissajous``) at height h:

    x = (x_off + A sin(a t + delta),  y_off + B sin(b t),  h)

    With ``yaw_bool``: psi = pi/4 sin pi t, psi' = pi^2/4 cos pi t,
    psi'' = -pi^3/4 sin pi t. (RotorPy returns pi^3/4 cos pi t for psi''.)

Constant speed (``ConstantSpeed``), along axis e_k from p1:

    x = p1 + s t e_k, x_dot = s e_k       for t <= T = dist / s
    x = p2 = p1 + s T e_k, x_dot = 0      after (a velocity step; RotorPy's
                                          ``repeat`` flag has no effect there either)

Every ``evaluate`` takes a float or a casadi symbol for t (constant speed's branch
on t is :func:`.scalar.where`); the constructors take floats.
"""

import math
from collections import namedtuple

from .scalar import atan2, cos, sin, where

PI = 3.141592653589793

FLAT_LAYOUT = (
    ("x", 3, "m"),
    ("x_dot", 3, "m/s"),
    ("x_ddot", 3, "m/s2"),
    ("x_dddot", 3, "m/s3"),
    ("x_ddddot", 3, "m/s4"),
    ("yaw", 1, "rad"),
    ("yaw_dot", 1, "rad/s"),
    ("yaw_ddot", 1, "rad/s2"),
)
"""The flat outputs: (name, size, unit) in order; size 1 is a scalar. Every other layout derives from it."""

FlatOutput = namedtuple("FlatOutput", [name for name, _, _ in FLAT_LAYOUT])
FlatOutput.__doc__ = """Flat outputs at one time (:data:`FLAT_LAYOUT`): 3-tuples x .. x_ddddot, yaw, yaw_dot, yaw_ddot.

``as_dict()`` gives RotorPy's ``flat_output`` keys.
"""
FlatOutput.as_dict = lambda self: self._asdict()

_ZERO = (0.0, 0.0, 0.0)


def _vec(a):
    return tuple(float(c) for c in a)


class Hover:
    """Hold position x0 with zero yaw (RotorPy's ``HoverTraj``).

    Parameters
    ----------
    x0 : 3-sequence, optional
        The position to hold, m.
    """

    def __init__(self, x0=_ZERO):
        self.x0 = _vec(x0)

    def evaluate(self, t):
        """Flat outputs at time t (constant)."""
        return FlatOutput(self.x0, _ZERO, _ZERO, _ZERO, _ZERO, 0.0, 0.0, 0.0)


class Circle3D:
    """A closed curve with one sinusoid per axis (RotorPy's ``ThreeDCircularTraj``).

    Parameters
    ----------
    center : 3-sequence
        c, m.
    radius : 3-sequence
        r per axis, m.
    freq : 3-sequence
        f per axis, Hz (w = 2 pi f).
    yaw_bool : bool
        Command psi = 0.4 pi sin 2.5 t instead of psi = 0.
    """

    def __init__(self, center=_ZERO, radius=(1.0, 1.0, 1.0), freq=(0.2, 0.2, 0.2), yaw_bool=False):
        self.center = _vec(center)
        self.radius = _vec(radius)
        self.freq = _vec(freq)
        self.omega = tuple(2 * PI * f for f in self.freq)
        self.yaw_bool = bool(yaw_bool)

    def evaluate(self, t):
        """Flat outputs at time t (float or casadi symbol)."""
        (cx, cy, cz), (rx, ry, rz), (wx, wy, wz) = self.center, self.radius, self.omega
        cosx, sinx = cos(wx * t), sin(wx * t)
        cosy, siny = cos(wy * t), sin(wy * t)
        cosz, sinz = cos(wz * t), sin(wz * t)
        x = (cx + rx * cosx, cy + ry * siny, cz + rz * sinz)
        x_dot = (-rx * wx * sinx, ry * wy * cosy, rz * wz * cosz)
        x_ddot = (-rx * wx**2 * cosx, -ry * wy**2 * siny, -rz * wz**2 * sinz)
        x_dddot = (rx * wx**3 * sinx, -ry * wy**3 * cosy, -rz * wz**3 * cosz)
        x_ddddot = (rx * wx**4 * cosx, ry * wy**4 * siny, rz * wz**4 * sinz)
        if self.yaw_bool:
            amplitude, rate = 0.8 * PI / 2, 2.5
            s, c = sin(rate * t), cos(rate * t)
            yaw, yaw_dot, yaw_ddot = amplitude * s, amplitude * rate * c, -amplitude * rate**2 * s
        else:
            yaw = yaw_dot = yaw_ddot = 0.0
        return FlatOutput(x, x_dot, x_ddot, x_dddot, x_ddddot, yaw, yaw_dot, yaw_ddot)


class Lissajous2D:
    """A planar Lissajous curve at a fixed height (RotorPy's ``TwoDLissajous``).

    Parameters
    ----------
    A, B : float
        Amplitudes on x and y, m.
    a, b : float
        Angular frequencies on x and y, rad/s.
    delta : float
        Phase of x, rad.
    x_offset, y_offset, height : float
        Centre and height, m.
    yaw_bool : bool
        Command psi = pi/4 sin pi t instead of psi = 0.
    """

    def __init__(self, A=1.0, B=1.0, a=1.0, b=1.0, delta=0.0, x_offset=0.0, y_offset=0.0, height=0.0, yaw_bool=False):
        self.A, self.B, self.a, self.b = float(A), float(B), float(a), float(b)
        self.delta = float(delta)
        self.x_offset, self.y_offset, self.height = float(x_offset), float(y_offset), float(height)
        self.yaw_bool = bool(yaw_bool)

    def evaluate(self, t):
        """Flat outputs at time t (float or casadi symbol)."""
        A, B, a, b = self.A, self.B, self.a, self.b
        sx, cx = sin(a * t + self.delta), cos(a * t + self.delta)
        sy, cy = sin(b * t), cos(b * t)
        x = (self.x_offset + A * sx, self.y_offset + B * sy, self.height)
        x_dot = (a * A * cx, b * B * cy, 0.0)
        x_ddot = (-(a**2) * A * sx, -(b**2) * B * sy, 0.0)
        x_dddot = (-(a**3) * A * cx, -(b**3) * B * cy, 0.0)
        x_ddddot = (a**4 * A * sx, b**4 * B * sy, 0.0)
        if self.yaw_bool:
            s, c = sin(PI * t), cos(PI * t)
            yaw, yaw_dot, yaw_ddot = PI / 4 * s, PI * PI / 4 * c, -PI * PI * PI / 4 * s
        else:
            yaw = yaw_dot = yaw_ddot = 0.0
        return FlatOutput(x, x_dot, x_ddot, x_dddot, x_ddddot, yaw, yaw_dot, yaw_ddot)


class ConstantSpeed:
    """Move at constant speed along one axis for a distance, then stop (floats).

    Parameters
    ----------
    init_pos : 3-sequence
        Start p1, m.
    dist : float
        Distance, m.
    speed : float
        Speed s, m/s.
    axis : int
        0, 1 or 2 for x, y, z.
    """

    def __init__(self, init_pos, dist=1.0, speed=1.0, axis=0):
        if axis not in (0, 1, 2):
            raise ValueError(f"axis = {axis!r} violates axis in (0, 1, 2)")
        self.p1 = _vec(init_pos)
        self.dist, self.speed, self.axis = float(dist), float(speed), int(axis)
        self.t_width = self.dist / self.speed
        e = [0.0, 0.0, 0.0]
        e[self.axis] = 1.0
        self.velocity = tuple(self.speed * c for c in e)
        self.p2 = tuple(p + self.speed * self.t_width * c for p, c in zip(self.p1, e))

    def evaluate(self, t):
        """Flat outputs at time t (float or casadi symbol)."""
        moving = t <= self.t_width
        x = tuple(where(moving, p + v * t, q) for p, v, q in zip(self.p1, self.velocity, self.p2))
        x_dot = tuple(where(moving, v, 0.0) for v in self.velocity)
        return FlatOutput(x, x_dot, _ZERO, _ZERO, _ZERO, 0.0, 0.0, 0.0)


def travel_heading(flat):
    """(psi, psi_dot, psi_ddot) of the direction of horizontal travel, exact; needs x_dot^2 + y_dot^2 > 0.

    Floats or casadi symbols (see :class:`ForwardYaw` for the equations).
    """
    vx, vy = flat.x_dot[0], flat.x_dot[1]
    ax, ay, jx, jy = flat.x_ddot[0], flat.x_ddot[1], flat.x_dddot[0], flat.x_dddot[1]
    s2 = vx * vx + vy * vy
    yaw_dot = (vx * ay - vy * ax) / s2
    yaw_ddot = (vx * jy - vy * jx) / s2 - 2.0 * yaw_dot * (vx * ax + vy * ay) / s2
    return atan2(vy, vx), yaw_dot, yaw_ddot


class ForwardYaw:
    """Face the direction of travel: psi = atan2(y_dot, x_dot) (RotorPy's ``yaw_traj='forward'``).

    Below ``speed_threshold`` (m/s) of horizontal speed the last heading is held. The
    derivatives come one of two ways:

    - ``exact=False`` (RotorPy 3.0.0's): psi_dot is the backward difference of psi between
      two calls, wrapped to (-pi, pi], 0 at the first call; psi_ddot = 0.
    - ``exact=True``: with s^2 = x_dot^2 + y_dot^2,

          psi_dot  = (x_dot y_ddot - y_dot x_ddot) / s^2
          psi_ddot = (x_dot y_dddot - y_dot x_dddot) / s^2 - 2 psi_dot (x_dot x_ddot + y_dot y_ddot) / s^2

      and 0 while the heading is held.

    The held heading and the previous call are the object's state (floats only).
    """

    def __init__(self, speed_threshold=1e-2, exact=False):
        self.speed_threshold = float(speed_threshold)
        self.exact = bool(exact)
        self.heading = 0.0
        self.previous = None  # (t, psi) of the last call, for the backward difference

    def apply(self, flat, t):
        """``flat`` (a :class:`FlatOutput` at time t) with its yaw and yaw derivatives replaced."""
        vx, vy = flat.x_dot[0], flat.x_dot[1]
        s2 = vx * vx + vy * vy
        moving = s2 > self.speed_threshold * self.speed_threshold
        rates = (0.0, 0.0)
        if moving:
            self.heading, *rates = travel_heading(flat)
        if self.exact:
            yaw_dot, yaw_ddot = rates
        else:
            yaw_dot, yaw_ddot = 0.0, 0.0
            if self.previous is not None and t > self.previous[0]:
                turn = (self.heading - self.previous[1] + math.pi) % (2.0 * math.pi) - math.pi
                yaw_dot = turn / (t - self.previous[0])
            self.previous = (t, self.heading)
        return flat._replace(yaw=self.heading, yaw_dot=yaw_dot, yaw_ddot=yaw_ddot)
