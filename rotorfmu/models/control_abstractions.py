"""RotorPy's vehicle control abstractions: any command -> commanded motor speeds.

A RotorPy ``Multirotor`` accepts a controller's command at one of seven levels
(``control_abstraction``) and turns it into commanded rotor speeds with its own
low-level laws (RotorPy 3.0.0, ``Multirotor.get_cmd_motor_speeds``). With the state
(v, q, w) - world velocity, attitude quaternion (qx, qy, qz, qw) body to world, body
rates - and R = R(q), J the inertia, m the mass, g e3 = (0, 0, g):

    cmd_motor_speeds    w_c = cmd_motor_speeds                       (passed through)
    cmd_motor_thrusts   w_c = sgn(f) sqrt(|f| / k_eta),   f = cmd_motor_thrusts
    cmd_ctbm            T = cmd_thrust,  M = cmd_moment
    cmd_ctbr            T = cmd_thrust,  M = J (-k_w (w - cmd_w))    (no w x J w term)
    cmd_ctatt           T = cmd_thrust,  M = J (-kp_att e_R - kd_att w) + w x J w,
                        R_d = R(cmd_q)
    cmd_vel             F = m (-k_v (v - cmd_v) + g e3),   T = F . R e3,
                        R_d = R_d(F, yaw = 0),   M as in cmd_ctatt
    cmd_acc             F = m cmd_acc,  then as cmd_vel

For every mode from cmd_ctbm on, the rotor thrusts are f = A (T, M) with the
allocation A = TM_to_f (:mod:`.allocation`), and w_c = sgn(f) sqrt(|f| / k_eta).

The attitude error and the desired attitude of a force (shared with the SE(3)
controller, Lee, Leok and McClamroch 2010):

    e_R = 1/2 vee(R_d^T R - R^T R_d),   vee(S) = (-S_12, S_02, -S_01)

    b3 = F / |F|,  c1 = (cos psi, sin psi, 0),  b2 = (b3 x c1) / |b3 x c1|,
    b1 = b2 x b3,  R_d = [b1 b2 b3]

The speeds returned here are RotorPy's, unclipped: a negative thrust gives a negative
speed. The motor clips the command to [rotor_speed_min, rotor_speed_max]
(:func:`.motors.clipped_command`), which is where RotorPy clips it too.

All laws are branch-free in the state and evaluate on floats and on casadi ``SX``.
:func:`signed_sqrt` is not differentiable at f = 0 (its slope is infinite there);
:func:`smooth_signed_sqrt` is a smooth stand-in for symbolic work away from hover.
"""

import math

from . import vec3
from .allocation import TM_to_f, allocate
from .multirotor import inertia_and_rotors
from .rotation import rotation_matrix
from .scalar import cos, real, sin, sqrt

MODES = ("cmd_motor_speeds", "cmd_motor_thrusts", "cmd_ctbm", "cmd_ctbr", "cmd_ctatt", "cmd_vel", "cmd_acc")
GRAVITY = 9.81

_NUMBER = (int, float)


class VehicleControlParams:
    """What the vehicle's low-level laws need: mass, inertia, allocation and gains.

    Build it with :meth:`from_quad_params`; missing gains take RotorPy's
    ``Multirotor`` defaults (k_w = 1, k_v = 10, kp_att = 3000, kd_att = 360), which
    differ from the SE(3) controller's.
    """

    def __init__(
        self, mass, inertia, k_eta, allocation, k_w=1.0, k_v=10.0, kp_att=3000.0, kd_att=360.0, gravity=GRAVITY
    ):
        self.mass = real(mass)
        self.inertia = tuple(tuple(real(v) for v in row) for row in inertia)
        self.k_eta = real(k_eta)
        self.allocation = tuple(tuple(real(v) for v in row) for row in allocation)
        self.num_rotors = len(self.allocation)
        self.k_w = real(k_w)
        self.k_v = real(k_v)
        self.kp_att = real(kp_att)
        self.kd_att = real(kd_att)
        self.gravity = real(gravity)

    @classmethod
    def from_quad_params(cls, quad_params):
        """Parameters from a RotorPy ``quad_params`` dict."""
        p = quad_params
        inertia, positions, directions = inertia_and_rotors(p)
        return cls(
            mass=p["mass"],
            inertia=inertia,
            k_eta=p["k_eta"],
            allocation=TM_to_f(positions, directions, p["k_eta"], p["k_m"]),
            k_w=p.get("k_w", 1.0),
            k_v=p.get("k_v", 10.0),
            kp_att=p.get("kp_att", 3000.0),
            kd_att=p.get("kd_att", 360.0),
        )


# ---------------------------------------------------------------------------------
# Pieces shared with the SE(3) controller
# ---------------------------------------------------------------------------------


def signed_sqrt(x):
    """sgn(x) sqrt(|x|): RotorPy's thrust-to-speed map (floats or casadi)."""
    if isinstance(x, _NUMBER):
        return math.copysign(math.sqrt(abs(x)), x)
    import casadi

    return casadi.sign(x) * casadi.sqrt(casadi.fabs(x))


def smooth_signed_sqrt(x, eps):
    """x / (x^2 + eps^2)^(1/4): smooth, odd, and sgn(x) sqrt(|x|) for |x| >> eps.

    The relative difference to :func:`signed_sqrt` is below (eps/x)^2 / 4.
    """
    return x / sqrt(sqrt(x * x + eps * eps))


def motor_speeds_from_thrusts(thrusts, k_eta, speed_map=signed_sqrt):
    """w_i = sgn(f_i) sqrt(|f_i| / k_eta), RotorPy's ``sign(f/k) sqrt(|f/k|)``."""
    return tuple(speed_map(f / k_eta) for f in thrusts)


def desired_rotation(force, yaw=None):
    """R_d = [b1 b2 b3] with b3 along the force and b1 towards the yaw heading.

    ``yaw=None`` means c1 = (1, 0, 0) exactly (RotorPy's cmd_vel and cmd_acc).
    """
    b3 = vec3.scale(1.0 / sqrt(vec3.dot(force, force)), force)
    c1 = (1.0, 0.0, 0.0) if yaw is None else (cos(yaw), sin(yaw), 0.0)
    b2 = vec3.cross(b3, c1)
    b2 = vec3.scale(1.0 / sqrt(vec3.dot(b2, b2)), b2)
    b1 = vec3.cross(b2, b3)
    return (
        (b1[0], b2[0], b3[0]),
        (b1[1], b2[1], b3[1]),
        (b1[2], b2[2], b3[2]),
    )


def attitude_error(R_d, R):
    """e_R = 1/2 vee(R_d^T R - R^T R_d), with RotorPy's vee (-S_12, S_02, -S_01)."""
    A = vec3.matmul(vec3.transpose(R_d), R)
    # S = (A - A^T)/2 is skew; RotorPy reads its (1,2), (0,2), (0,1) entries.
    return (
        -0.5 * (A[1][2] - A[2][1]),
        0.5 * (A[0][2] - A[2][0]),
        -0.5 * (A[0][1] - A[1][0]),
    )


def attitude_moment(inertia, e_R, w, kp_att, kd_att, w_des=vec3.ZERO):
    """M = J (-kp_att e_R - kd_att (w - w_des)) + w x J w, and the rate command.

    Returns
    -------
    moment, cmd_w : tuples of 3
        cmd_w = -kp_att e_R - kd_att (w - w_des) is the angular acceleration asked for.
    """
    e_w = vec3.sub(w, w_des)
    cmd_w = tuple(-kp_att * a - kd_att * b for a, b in zip(e_R, e_w))
    moment = vec3.add(vec3.matvec(inertia, cmd_w), vec3.cross(w, vec3.matvec(inertia, w)))
    return moment, cmd_w


# ---------------------------------------------------------------------------------
# The seven abstractions
# ---------------------------------------------------------------------------------


def thrust_and_moment(mode, params, v, q, w, control):
    """Collective thrust T (N) and body moment M (N m) for a wrench-level mode.

    Parameters
    ----------
    mode : str
        One of ``cmd_ctbm``, ``cmd_ctbr``, ``cmd_ctatt``, ``cmd_vel``, ``cmd_acc``.
    params : VehicleControlParams
    v, q, w : sequences of 3, 4, 3
        World velocity, attitude quaternion (qx, qy, qz, qw), body rates.
    control : mapping
        The command, with RotorPy's keys (``cmd_thrust``, ``cmd_moment``, ``cmd_w``,
        ``cmd_q``, ``cmd_v``, ``cmd_acc``) as the mode needs.

    Returns
    -------
    thrust, moment : scalar and tuple of 3
    """
    J = params.inertia
    if mode == "cmd_ctbm":
        return control["cmd_thrust"], tuple(control["cmd_moment"])
    if mode == "cmd_ctbr":
        wdot = tuple(-params.k_w * (a - b) for a, b in zip(w, control["cmd_w"]))
        return control["cmd_thrust"], vec3.matvec(J, wdot)
    R = rotation_matrix(q)
    if mode == "cmd_ctatt":
        thrust = control["cmd_thrust"]
        R_d = rotation_matrix(tuple(control["cmd_q"]))
    elif mode in ("cmd_vel", "cmd_acc"):
        if mode == "cmd_vel":
            a_cmd = tuple(-params.k_v * (a - b) for a, b in zip(v, control["cmd_v"]))
            force = vec3.scale(params.mass, vec3.add(a_cmd, (0.0, 0.0, params.gravity)))
        else:
            force = vec3.scale(params.mass, tuple(control["cmd_acc"]))
        thrust = vec3.dot(force, (R[0][2], R[1][2], R[2][2]))
        R_d = desired_rotation(force)
    else:
        raise ValueError(f"unknown control abstraction {mode!r}; known: {', '.join(MODES)}")
    moment, _ = attitude_moment(J, attitude_error(R_d, R), w, params.kp_att, params.kd_att)
    return thrust, moment


def cmd_motor_speeds(mode, params, v, q, w, control, speed_map=signed_sqrt):
    """Commanded rotor speeds (rad/s, unclipped) for a command at any abstraction.

    Equals RotorPy 3.0.0's ``Multirotor.get_cmd_motor_speeds`` (see the module text).

    Parameters
    ----------
    mode : str
        One of :data:`MODES`.
    params : VehicleControlParams
    v, q, w : sequences of 3, 4, 3
        World velocity (m/s), attitude quaternion (qx, qy, qz, qw), body rates (rad/s).
    control : mapping
        The command with RotorPy's keys.
    speed_map : callable, optional
        Thrust/k_eta -> speed; :func:`signed_sqrt` (RotorPy) or a smooth stand-in.

    Returns
    -------
    tuple of n floats (or symbols)
    """
    if mode == "cmd_motor_speeds":
        return tuple(control["cmd_motor_speeds"])
    if mode == "cmd_motor_thrusts":
        return motor_speeds_from_thrusts(control["cmd_motor_thrusts"], params.k_eta, speed_map)
    thrust, moment = thrust_and_moment(mode, params, v, q, w, control)
    return motor_speeds_from_thrusts(allocate(params.allocation, thrust, moment), params.k_eta, speed_map)
