"""The batch's equations as casadi Functions evaluated over many vehicles in one call.

The models of :mod:`rotorfmu.models` (the FMUs' equations) evaluate on casadi symbols. Here
they are traced once per structure (rotor count, control abstraction, aerodynamics, RK4
sub-steps) with the state, the command *and every parameter* symbolic, so one Function
serves vehicles with different parameters: a call with B columns evaluates B vehicles
(casadi's own loop over the columns, in C++).

* :func:`abstraction`: a command at one of RotorPy's control abstractions -> commanded
  rotor speeds (the ControlAbstraction FMU's law).
* :func:`plant_step`: the vehicle over one step of length h, the commanded speeds held:
  clipped to the motors' range; the rotor speeds' exact first-order response; the body by
  fixed-step RK4 following that response (:func:`rotorfmu.models.multirotor.step`), the
  quaternion renormalised (the Motors and Multirotor FMUs step the same way).
* :func:`plant_derivative`: dv/dt and dw/dt at a state (the rotor speeds of the state).
* :func:`se3_commands`: the SE(3) controller's eight commands.

Per-vehicle parameter columns come from :func:`vehicle_column` and
:func:`controller_column` (numbers from a RotorPy ``quad_params`` dict).
"""

from functools import cache

import numpy as np

from ..models import motors, multirotor
from ..models.allocation import TM_to_f
from ..models.control_abstractions import VehicleControlParams, cmd_motor_speeds
from ..models.se3_control import FLAT_USED, ControllerParams, SE3Command, SE3Gains, se3_command
from ..models.trajectories import FLAT_LAYOUT

STATE_SIZE = 13  # x, v, q, w; then the rotor speeds
COMMAND_SIZES = {"cmd_thrust": 1, "cmd_moment": 3, "cmd_q": 4, "cmd_w": 3, "cmd_v": 3, "cmd_acc": 3}
# what each control abstraction reads from RotorPy's control dict, in column order
MODE_INPUTS = {
    "cmd_motor_speeds": ("cmd_motor_speeds",),
    "cmd_motor_thrusts": ("cmd_motor_thrusts",),
    "cmd_ctbm": ("cmd_thrust", "cmd_moment"),
    "cmd_ctbr": ("cmd_thrust", "cmd_w"),
    "cmd_ctatt": ("cmd_thrust", "cmd_q"),
    "cmd_vel": ("cmd_v",),
    "cmd_acc": ("cmd_acc",),
}
SE3_OUTPUTS = SE3Command._fields  # the SE(3) law's commands, in its order
FLAT_INPUTS = tuple((name, n) for name, n, _ in FLAT_LAYOUT if name in FLAT_USED)  # what the SE(3) law reads


def command_size(name, num_rotors):
    """How many values command ``name`` has for ``num_rotors`` rotors."""
    return COMMAND_SIZES.get(name, num_rotors)


def _ca():
    import casadi

    return casadi


class _Reader:
    """Consecutive slices of a symbol vector: ``take(3)`` -> a tuple of 3 symbols."""

    def __init__(self, symbol):
        self.symbol, self.at = symbol, 0

    def take(self, n):
        out = tuple(self.symbol[self.at + i] for i in range(n))
        self.at += n
        return out

    def one(self):
        return self.take(1)[0]


def vehicle_size(num_rotors):
    """The length of a vehicle's parameter column (:func:`vehicle_column`)."""
    return 1 + 9 + 4 * num_rotors + 9 + 3 + 4 * num_rotors + 4


def vehicle_column(quad_params):
    """A vehicle's parameters as one column: body, motors, the control abstraction's (numbers).

    Order: mass, inertia (3 x 3, row-wise), rotor positions (n x 3), rotor directions (n),
    k_eta, k_m, k_d, k_z, k_h, k_flap, c_Dx, c_Dy, c_Dz; tau_m, rotor_speed_min,
    rotor_speed_max; the allocation TM_to_f (n x 4), k_w, k_v, kp_att, kd_att (RotorPy's
    ``Multirotor`` defaults where the dict has none).
    """
    p = quad_params
    inertia, positions, directions = multirotor.inertia_and_rotors(p)
    allocation = TM_to_f(positions, directions, p["k_eta"], p["k_m"])
    values = [p["mass"], *np.ravel(inertia), *np.ravel(positions), *directions]
    values += [p["k_eta"], p["k_m"]] + [p.get(k, 0.0) for k in ("k_d", "k_z", "k_h", "k_flap", "c_Dx", "c_Dy", "c_Dz")]
    values += [p["tau_m"], p["rotor_speed_min"], p["rotor_speed_max"], *np.ravel(allocation)]
    values += [p.get("k_w", 1.0), p.get("k_v", 10.0), p.get("kp_att", 3000.0), p.get("kd_att", 360.0)]
    return np.array(values, dtype=float)


def _vehicle_params(P, n, aero):
    r = _Reader(P)
    mass, inertia = r.one(), r.take(9)
    inertia = (inertia[0:3], inertia[3:6], inertia[6:9])
    positions = [r.take(3) for _ in range(n)]
    directions = r.take(n)
    k_eta, k_m, k_d, k_z, k_h, k_flap = r.take(6)
    body = multirotor.MultirotorParams(
        mass, inertia, positions, directions, k_eta, k_m, k_d, k_z, k_h, k_flap, r.take(3), aero=aero
    )
    tau_m, speed_min, speed_max = r.take(3)
    allocation = [r.take(4) for _ in range(n)]
    k_w, k_v, kp_att, kd_att = r.take(4)
    control = VehicleControlParams(mass, inertia, k_eta, allocation, k_w, k_v, kp_att, kd_att)
    return body, control, (tau_m, speed_min, speed_max)


def _command(mode, n, C):
    r = _Reader(C)
    out = {}
    for name in MODE_INPUTS[mode]:
        size = command_size(name, n)
        out[name] = r.one() if name == "cmd_thrust" else r.take(size)
    return out


def mode_width(mode, num_rotors):
    """How many command values abstraction ``mode`` reads."""
    return sum(command_size(name, num_rotors) for name in MODE_INPUTS[mode])


@cache
def abstraction(mode, num_rotors):
    """``abstraction(s, command, P) -> cmd_motor_speeds``: the vehicle's control abstraction (unclipped).

    ``s`` is x, v, q, w (13); ``command`` the ``mode`` command (:data:`MODE_INPUTS` order);
    ``P`` :func:`vehicle_column`.
    """
    ca = _ca()
    n = num_rotors
    s, C, P = ca.SX.sym("s", STATE_SIZE), ca.SX.sym("command", mode_width(mode, n)), ca.SX.sym("P", vehicle_size(n))
    _, control, _ = _vehicle_params(P, n, True)
    r = _Reader(s)
    _, v, q, w = r.take(3), r.take(3), r.take(4), r.take(3)
    speeds = cmd_motor_speeds(mode, control, v, q, w, _command(mode, n, C))
    return ca.Function("abstraction", [s, C, P], [ca.vertcat(*speeds)])


@cache
def plant_step(num_rotors, aero, substeps):
    """``step(s, cmd_motor_speeds, wind, P, h) -> s'``: one vehicle over a step of h s, the command held.

    ``s`` is x, v, q, w, rotor speeds (13 + n); ``P`` :func:`vehicle_column`. The command
    is clipped to the motors' range; the rotor speeds returned are the motors' noiseless
    response (the caller adds the motor noise and clips).
    """
    ca = _ca()
    n = num_rotors
    s, C = ca.SX.sym("s", STATE_SIZE + n), ca.SX.sym("cmd_motor_speeds", n)
    wind, P, h = ca.SX.sym("wind", 3), ca.SX.sym("P", vehicle_size(n)), ca.SX.sym("h")
    body, _, (tau_m, speed_min, speed_max) = _vehicle_params(P, n, aero)
    r = _Reader(s)
    x, v, q, w, speeds = r.take(3), r.take(3), r.take(4), r.take(3), r.take(n)
    target = [motors.clipped_command(C[i], speed_min, speed_max) for i in range(n)]
    speeds_dot = [motors.motor_derivative(o, c, tau_m) for o, c in zip(speeds, target)]
    wind_t = tuple(wind[i] for i in range(3))
    x, v, q, w = multirotor.step(
        body, x, v, q, w, speeds, speeds_dot, wind_t, h, tau_m, motors.FIRST_ORDER_LAG, substeps
    )
    new_speeds = [motors.motor_step(o, c, tau_m, h) for o, c in zip(speeds, target)]
    return ca.Function("plant_step", [s, C, wind, P, h], [ca.vertcat(*x, *v, *q, *w, *new_speeds)])


@cache
def plant_derivative(num_rotors, aero):
    """``derivative(s, wind, P) -> (v_dot, w_dot)`` at a state (its rotor speeds)."""
    ca = _ca()
    n = num_rotors
    s, wind, P = ca.SX.sym("s", STATE_SIZE + n), ca.SX.sym("wind", 3), ca.SX.sym("P", vehicle_size(n))
    body, _, _ = _vehicle_params(P, n, aero)
    r = _Reader(s)
    _, v, q, w, speeds = r.take(3), r.take(3), r.take(4), r.take(3), r.take(n)
    _, v_dot, _, w_dot = multirotor.rigid_body_derivative(body, v, q, w, speeds, tuple(wind[i] for i in range(3)))
    return ca.Function("plant_derivative", [s, wind, P], [ca.vertcat(*v_dot), ca.vertcat(*w_dot)])


def controller_size(num_rotors):
    """The length of a controller's column (:func:`controller_column`)."""
    return 3 + 3 + 1 + 1 + 3 + 1 + 9 + 1 + 4 * num_rotors


def controller_column(quad_params, kp_pos, kd_pos, kp_att, kd_att):
    """The SE(3) controller's gains and the vehicle constants it believes in, as one column.

    Order: kp_pos (3), kd_pos (3), kp_att, kd_att, kp_vel = 0.1 kp_pos (3); mass,
    inertia (3 x 3), k_eta, the allocation TM_to_f (n x 4).
    """
    p = quad_params
    inertia, positions, directions = multirotor.inertia_and_rotors(p)
    allocation = TM_to_f(positions, directions, p["k_eta"], p["k_m"])
    kp_pos = np.asarray(kp_pos, dtype=float)
    values = [*kp_pos, *kd_pos, kp_att, kd_att, *(0.1 * kp_pos), p["mass"], *np.ravel(inertia), p["k_eta"]]
    return np.array(values + list(np.ravel(allocation)), dtype=float)


@cache
def se3_commands(num_rotors):
    """``se3(s, flat, K) -> (cmd_motor_speeds, ..., cmd_acc)``: :data:`SE3_OUTPUTS`, one column each.

    ``s`` is x, v, q, w (13); ``flat`` :data:`FLAT_INPUTS` (x, x_dot, x_ddot, yaw, yaw_dot); ``K``
    :func:`controller_column`.
    """
    ca = _ca()
    n = num_rotors
    width = sum(size for _, size in FLAT_INPUTS)
    s, F, K = ca.SX.sym("s", STATE_SIZE), ca.SX.sym("flat", width), ca.SX.sym("K", controller_size(n))
    r = _Reader(K)
    kp_pos, kd_pos, kp_att, kd_att, kp_vel = r.take(3), r.take(3), r.one(), r.one(), r.take(3)
    mass, inertia, k_eta = r.one(), r.take(9), r.one()
    allocation = [r.take(4) for _ in range(n)]
    params = ControllerParams(mass, (inertia[0:3], inertia[3:6], inertia[6:9]), k_eta, allocation)
    gains = SE3Gains(kp_pos, kd_pos, kp_att, kd_att, kp_vel)
    r = _Reader(s)
    x, v, q, w = r.take(3), r.take(3), r.take(4), r.take(3)
    f = _Reader(F)
    flat = {name: f.one() if size == 1 else f.take(size) for name, size in FLAT_INPUTS}
    command = se3_command(params, gains, x, v, q, w, flat)
    outputs = [ca.vertcat(*np.atleast_1d(np.array(value, dtype=object)).tolist()) for value in command]
    return ca.Function("se3_commands", [s, F, K], outputs)


@cache
def compiled(name, *key):
    """The :class:`~rotorfmu.batch.compiled.Compiled` Function ``name`` (``"plant_step"``, ...) of ``key``."""
    from .compiled import Compiled

    return Compiled(globals()[name](*key))
