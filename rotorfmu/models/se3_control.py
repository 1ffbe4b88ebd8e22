"""RotorPy 3.0.0's geometric SE(3) tracking controller, for n rotors.

The law of Lee, Leok and McClamroch (CDC 2010) as RotorPy's ``SE3Control.update``
writes it. Given the state (x, v, q, w) and the flat outputs of the reference
(x_d, xdot_d, xddot_d, yaw psi_d, yaw rate psidot_d), with R = R(q), g e3 = (0, 0, g):

    F_des = m (-K_p (x - x_d) - K_d (v - xdot_d) + xddot_d + g e3)     K_p, K_d diagonal
    u1    = F_des . R e3                                               collective thrust

    b3d = F_des / |F_des|,  c1d = (cos psi_d, sin psi_d, 0)
    b2d = (b3d x c1d) / |b3d x c1d|,  b1d = b2d x b3d,  R_d = [b1d b2d b3d]

    e_R = 1/2 vee(R_d^T R - R^T R_d),   e_w = w - (0, 0, psidot_d)
    cmd_w = -kp_att e_R - kd_att e_w                                  (rad/s^2)
    u2    = J cmd_w + w x J w                                          body moment

    f     = A (u1, u2)          rotor thrusts, A = TM_to_f (:mod:`.allocation`)
    w_c,i = sgn(f_i) sqrt(|f_i| / k_eta)

and the side outputs cmd_q = quat(R_d), cmd_v = -K_v (x - x_d) + xdot_d with
K_v = 0.1 K_p, cmd_acc = F_des / m. No integral action, no jerk or snap feed-forward.

Gains: K_p = diag(6.5, 6.5, 15), K_d = diag(4, 4, 9), and kp_att, kd_att from the
vehicle's ``quad_params`` (RotorPy 3.0.0 reads them there, default 310 and 57; GitHub
main hard-codes 544 / 46.64).

Everything but cmd_q is branch-free in the state and the reference, so
:func:`se3_command` evaluates on casadi ``SX`` as well as floats. cmd_q uses
Shepperd's branches (as scipy does) on floats and casadi ``if_else`` on symbols.
The speed map sgn(f) sqrt(|f|) has an infinite slope at f = 0; pass
``speed_map=lambda s: smooth_signed_sqrt(s, eps)`` for a smooth stand-in (at hover
f > 0, so the exact map is differentiable there).
"""

from collections import namedtuple

from . import vec3
from .allocation import TM_to_f, allocate
from .control_abstractions import (
    attitude_error,
    attitude_moment,
    desired_rotation,
    motor_speeds_from_thrusts,
    signed_sqrt,
)
from .multirotor import inertia_and_rotors
from .rotation import quaternion_from_matrix, rotation_matrix
from .scalar import real

GRAVITY = 9.81

SE3Command = namedtuple(
    "SE3Command",
    [
        "cmd_motor_speeds",
        "cmd_motor_thrusts",
        "cmd_thrust",
        "cmd_moment",
        "cmd_q",
        "cmd_w",
        "cmd_v",
        "cmd_acc",
    ],
)
SE3Command.__doc__ = """The controller's outputs, RotorPy's ``control_input`` keys (SI units).

cmd_motor_speeds, cmd_motor_thrusts : n-tuples (rad/s, N); cmd_thrust : N;
cmd_moment : 3-tuple N m (body); cmd_q : (qx, qy, qz, qw); cmd_w : 3-tuple
(RotorPy's name; it is the PD angular acceleration command, rad/s^2);
cmd_v : m/s (world); cmd_acc : m/s^2 (world).
"""


class ControllerParams:
    """The vehicle constants the controller uses: m, J, g, k_eta and the allocation."""

    def __init__(self, mass, inertia, k_eta, allocation, gravity=GRAVITY):
        self.mass = real(mass)
        self.inertia = tuple(tuple(real(v) for v in row) for row in inertia)
        self.k_eta = real(k_eta)
        self.allocation = tuple(tuple(real(v) for v in row) for row in allocation)
        self.num_rotors = len(self.allocation)
        self.gravity = real(gravity)

    @classmethod
    def from_quad_params(cls, quad_params):
        """Constants from a RotorPy ``quad_params`` dict (any number of rotors)."""
        p = quad_params
        inertia, positions, directions = inertia_and_rotors(p)
        return cls(p["mass"], inertia, p["k_eta"], TM_to_f(positions, directions, p["k_eta"], p["k_m"]))


class SE3Gains:
    """Gains of the SE(3) law.

    Parameters
    ----------
    kp_pos, kd_pos : 3-sequences
        Position and velocity gains (1/s^2, 1/s), RotorPy's (6.5, 6.5, 15), (4, 4, 9).
    kp_att, kd_att : float
        Attitude gains (1/s^2, 1/s), multiplied by J inside the law.
    kp_vel : 3-sequence, optional
        Gain of the cmd_v output, default 0.1 kp_pos.
    """

    def __init__(self, kp_pos=(6.5, 6.5, 15.0), kd_pos=(4.0, 4.0, 9.0), kp_att=310.0, kd_att=57.0, kp_vel=None):
        self.kp_pos = tuple(real(k) for k in kp_pos)
        self.kd_pos = tuple(real(k) for k in kd_pos)
        self.kp_att = real(kp_att)
        self.kd_att = real(kd_att)
        self.kp_vel = tuple(0.1 * k for k in self.kp_pos) if kp_vel is None else tuple(real(k) for k in kp_vel)

    @classmethod
    def from_quad_params(cls, quad_params):
        """RotorPy 3.0.0's gains: kp_att, kd_att from the dict, default 310 and 57."""
        return cls(kp_att=quad_params.get("kp_att", 310.0), kd_att=quad_params.get("kd_att", 57.0))


FLAT_USED = ("x", "x_dot", "x_ddot", "yaw", "yaw_dot")
"""The flat outputs the law reads (of :data:`rotorfmu.models.trajectories.FLAT_LAYOUT`)."""


def _flat(flat, name):
    return flat[name] if isinstance(flat, dict) else getattr(flat, name)


def se3_command(params, gains, x, v, q, w, flat, speed_map=signed_sqrt):
    """The SE(3) controller's command for one state and one reference.

    Parameters
    ----------
    params : ControllerParams
    gains : SE3Gains
    x, v : 3-sequences
        World position (m) and velocity (m/s).
    q : 4-sequence
        Attitude quaternion (qx, qy, qz, qw), body to world (need not be unit).
    w : 3-sequence
        Body rates, rad/s.
    flat : mapping or FlatOutput
        The reference: ``x``, ``x_dot``, ``x_ddot``, ``yaw``, ``yaw_dot`` are used.
    speed_map : callable, optional
        Maps f_i / k_eta to a speed; default sgn sqrt, RotorPy's.

    Returns
    -------
    SE3Command
    """
    x_d, v_d, a_d = _flat(flat, "x"), _flat(flat, "x_dot"), _flat(flat, "x_ddot")
    yaw_d, yaw_rate_d = _flat(flat, "yaw"), _flat(flat, "yaw_dot")
    m, g = params.mass, params.gravity

    pos_err = vec3.sub(x, x_d)
    vel_err = vec3.sub(v, v_d)
    F_des = tuple(
        m * (-gains.kp_pos[i] * pos_err[i] - gains.kd_pos[i] * vel_err[i] + a_d[i] + (g if i == 2 else 0.0))
        for i in range(3)
    )
    R = rotation_matrix(q)
    u1 = F_des[0] * R[0][2] + F_des[1] * R[1][2] + F_des[2] * R[2][2]

    R_d = desired_rotation(F_des, yaw_d)
    e_R = attitude_error(R_d, R)
    u2, cmd_w = attitude_moment(params.inertia, e_R, w, gains.kp_att, gains.kd_att, (0.0, 0.0, yaw_rate_d))

    thrusts = allocate(params.allocation, u1, u2)
    speeds = motor_speeds_from_thrusts(thrusts, params.k_eta, speed_map)
    cmd_v = tuple(-gains.kp_vel[i] * pos_err[i] + v_d[i] for i in range(3))
    cmd_acc = tuple(f / m for f in F_des)
    return SE3Command(speeds, thrusts, u1, u2, quaternion_from_matrix(R_d), cmd_w, cmd_v, cmd_acc)
