"""The multirotor's equations on casadi symbols, in minimal coordinates.

Nothing here restates the dynamics: the functions of :mod:`rotorfmu.models`
(``rigid_body_derivative``, ``body_wrench``, ``motor_derivative``, the rotations) are
evaluated on casadi ``SX`` symbols, and casadi differentiates the result.

Minimal coordinates
-------------------
The FMUs carry the attitude as a unit quaternion q (four numbers for three degrees of
freedom). Here it is replaced by ZYX Euler angles eta = (roll, pitch, yaw), with
R = Rz(yaw) Ry(pitch) Rx(roll), so that a linear model has no redundant state::

    s = (x, y, z, vx, vy, vz, roll, pitch, yaw, wx, wy, wz [, rotor_speed1..n])

q(eta) comes from :func:`rotorfmu.models.rotation.quaternion_from_euler_zyx`; the Euler
rates are the chain rule through the inverse map, eta_dot = d eta(q)/dq . q_dot, with
eta(q) = :func:`~rotorfmu.models.rotation.euler_zyx_from_matrix` (R(q)) and q_dot the
models' quaternion derivative. The pitch must stay away from +-90 deg.

The casadi Functions are built once per parameter set (the first call costs a few
ms) and cached: :func:`model` returns the cached :class:`SymbolicModel`.
"""

import casadi as ca
import numpy as np

from .. import parameters as vehicle_sets
from ..errors import UserError
from ..models import vec3
from ..models.motors import clipped_command, motor_derivative
from ..models.multirotor import MultirotorParams, body_wrench, rigid_body_derivative
from ..models.rotation import euler_zyx_from_matrix, quaternion_from_euler_zyx, rotation_matrix

RIGID_STATES = ("x", "y", "z", "vx", "vy", "vz", "roll", "pitch", "yaw", "wx", "wy", "wz")
"""Names of the 12 rigid-body states: world position and velocity, ZYX Euler angles, body rates."""


def rotor_state_names(n):
    """``rotor_speed1`` .. ``rotor_speedn``."""
    return tuple(f"rotor_speed{i + 1}" for i in range(n))


def rotor_command_names(n):
    """``cmd_rotor_speed1`` .. ``cmd_rotor_speedn``."""
    return tuple(f"cmd_rotor_speed{i + 1}" for i in range(n))


class Vehicle:
    """A resolved vehicle: its name, ``quad_params`` dict and :class:`MultirotorParams`.

    Parameters
    ----------
    vehicle : str or dict
        A name in :mod:`rotorfmu.vehicles` or a RotorPy ``quad_params`` dict.
    aero : bool
        Include RotorPy's aerodynamic terms (rotor drag, parasitic drag, ...).
    """

    def __init__(self, vehicle, aero=True):
        if isinstance(vehicle, Vehicle):
            vehicle = vehicle.quad_params if vehicle.name is None else vehicle.name
        if isinstance(vehicle, str):
            self.name = vehicle
            quad_params = vehicle_sets.get(vehicle)
        elif isinstance(vehicle, dict):
            self.name = None
            quad_params = vehicle
        else:
            raise UserError(
                f"vehicle must be a name ({', '.join(vehicle_sets.VEHICLES)}) "
                f"or a quad_params dict, not {type(vehicle).__name__}"
            )
        vehicle_sets.validate(quad_params)
        self.quad_params = quad_params
        self.params = MultirotorParams.from_quad_params(quad_params, aero=aero)
        self.tau_m = float(quad_params["tau_m"])
        self.rotor_speed_min = float(quad_params["rotor_speed_min"])
        self.rotor_speed_max = float(quad_params["rotor_speed_max"])
        p = self.params
        self.key = (
            p.mass,
            p.inertia,
            p.rotor_positions,
            p.rotor_directions,
            p.k_eta,
            p.k_m,
            p.k_d,
            p.k_z,
            p.k_h,
            p.k_flap,
            p.c_D,
            p.aero,
            p.gravity,
            self.tau_m,
            self.rotor_speed_min,
            self.rotor_speed_max,
        )

    @property
    def label(self):
        """The name, or ``"custom vehicle"`` for a dict."""
        return self.name or "custom vehicle"


class SymbolicModel:
    """casadi Functions of one vehicle in minimal coordinates (see the module text).

    Attributes
    ----------
    rigid : casadi.Function
        (s12, rotor_speeds, wind) -> ds12/dt.
    rigid_jacobians : casadi.Function
        (s12, rotor_speeds, wind) -> (ds12/dt, A, B, B_w), 12 states, actual rotor speeds in.
    full_jacobians : casadi.Function
        (s, cmd_rotor_speeds, wind) -> (ds/dt, A, B, B_w), 12 + n states with the motor lag.
    wrench_jacobian : casadi.Function
        (s12, rotor_speeds, wind) -> d(F_z, M_x, M_y, M_z)/d rotor_speeds, body frame.
    """

    def __init__(self, vehicle):
        p = vehicle.params
        n = p.num_rotors
        s12 = ca.SX.sym("s", 12)
        speeds = ca.SX.sym("rotor_speeds", n)
        commands = ca.SX.sym("cmd_rotor_speeds", n)
        wind = ca.SX.sym("wind", 3)

        s12_dot = rigid_derivative(p, s12, speeds, wind)
        speeds_dot = ca.vertcat(
            *[
                motor_derivative(
                    speeds[i],
                    clipped_command(commands[i], vehicle.rotor_speed_min, vehicle.rotor_speed_max),
                    vehicle.tau_m,
                )
                for i in range(n)
            ]
        )
        self.rigid = ca.Function("rigid", [s12, speeds, wind], [s12_dot])
        self.rigid_jacobians = ca.Function(
            "rigid_jacobians",
            [s12, speeds, wind],
            [s12_dot, ca.jacobian(s12_dot, s12), ca.jacobian(s12_dot, speeds), ca.jacobian(s12_dot, wind)],
        )

        s = ca.vertcat(s12, speeds)
        s_dot = ca.vertcat(s12_dot, speeds_dot)
        self.full = ca.Function("full", [s, commands, wind], [s_dot])
        self.full_jacobians = ca.Function(
            "full_jacobians",
            [s, commands, wind],
            [s_dot, ca.jacobian(s_dot, s), ca.jacobian(s_dot, commands), ca.jacobian(s_dot, wind)],
        )

        force, moment = body_wrench_at(p, s12, speeds, wind)
        wrench = ca.vertcat(force[2], *moment)
        self.wrench_jacobian = ca.Function("wrench_jacobian", [s12, speeds, wind], [ca.jacobian(wrench, speeds)])


def attitude_quaternion(roll, pitch, yaw):
    """q = (qx, qy, qz, qw) of R = Rz(yaw) Ry(pitch) Rx(roll), from the models."""
    return quaternion_from_euler_zyx(yaw, pitch, roll)


_q = ca.SX.sym("q", 4)
_yaw, _pitch, _roll = euler_zyx_from_matrix(rotation_matrix([_q[i] for i in range(4)]))
_EULER_JACOBIAN = ca.Function("euler_jacobian", [_q], [ca.jacobian(ca.vertcat(_roll, _pitch, _yaw), _q)])


def rigid_derivative(p, s12, speeds, wind):
    """ds12/dt from :func:`rotorfmu.models.multirotor.rigid_body_derivative` (casadi SX)."""
    n = p.num_rotors
    v = [s12[3 + i] for i in range(3)]
    q = attitude_quaternion(s12[6], s12[7], s12[8])
    w = [s12[9 + i] for i in range(3)]
    x_dot, v_dot, q_dot, w_dot = rigid_body_derivative(
        p, v, q, w, [speeds[i] for i in range(n)], [wind[i] for i in range(3)]
    )
    euler_dot = ca.mtimes(_EULER_JACOBIAN(ca.vertcat(*q)), ca.vertcat(*q_dot))
    return ca.vertcat(*x_dot, *v_dot, euler_dot, *w_dot)


def body_wrench_at(p, s12, speeds, wind):
    """(force, moment) in the body frame from :func:`rotorfmu.models.multirotor.body_wrench`."""
    n = p.num_rotors
    v = [s12[3 + i] for i in range(3)]
    R = rotation_matrix(attitude_quaternion(s12[6], s12[7], s12[8]))
    airspeed = vec3.transpose_matvec(R, vec3.sub(v, [wind[i] for i in range(3)]))
    w = [s12[9 + i] for i in range(3)]
    return body_wrench(p, w, [speeds[i] for i in range(n)], airspeed)


_MODELS = {}


def model(vehicle):
    """The cached :class:`SymbolicModel` of a :class:`Vehicle` (built on first use)."""
    found = _MODELS.get(vehicle.key)
    if found is None:
        found = _MODELS[vehicle.key] = SymbolicModel(vehicle)
    return found


def vector(dm):
    """A casadi column (DM) as a flat float numpy array."""
    return np.array(dm, dtype=float).ravel()


def matrix(dm):
    """A casadi matrix (DM) as a 2-D float numpy array."""
    return np.array(dm, dtype=float)
