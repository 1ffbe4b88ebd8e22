"""RotorPy's SE(3) controller on the linear model: its gain, its closed loop, its margins.

The controller is :func:`rotorfmu.models.se3_control.se3_command` (RotorPy's
``SE3Control`` in scalar form), evaluated on casadi symbols like the plant. At hover
it is, to first order, a state feedback in wrench coordinates:

    (T, M) = (T0, M0) - K_se3 (s - s0),   K_se3 = -d(cmd_thrust, cmd_moment)/ds

and the rotor commands follow from the controller's own allocation and square root,
w_c = sgn(f) sqrt(|f| / k_eta), f = TM_to_f (T, M). So the closed loop is the plant
with those wrench inputs (:func:`se3_plant`) under u = -K_se3 x, and every tool of
:mod:`.analysis` applies: :func:`~.analysis.loop_at_input` breaks it at ``"My"`` to
find the attitude loop's margins, :func:`~.analysis.discretize` adds the controller's
sample-and-hold.

The reference is the operating point itself (position, zero velocity and
acceleration, its yaw). Without drag feed-forward or integral action the SE(3) law is
in equilibrium only at zero airspeed, so the operating point must be a hover in still air.
"""

import casadi as ca
import control
import numpy as np

from ..models.allocation import allocate
from ..models.control_abstractions import motor_speeds_from_thrusts
from ..models.se3_control import ControllerParams, SE3Gains, se3_command
from .analysis import StateFeedback, closed_loop
from .linearize import WRENCH_INPUTS, jacobians
from .symbolic import RIGID_STATES, Vehicle, attitude_quaternion, matrix, rotor_state_names, vector


class _SE3Functions:
    def __init__(self, vehicle, gains):
        qp = vehicle.quad_params
        params = ControllerParams.from_quad_params(qp)
        n = vehicle.params.num_rotors
        s = ca.SX.sym("s", 12)
        reference = ca.SX.sym("reference", 4)  # x_d (3), yaw_d
        x = [s[i] for i in range(3)]
        v = [s[3 + i] for i in range(3)]
        w = [s[9 + i] for i in range(3)]
        q = attitude_quaternion(s[6], s[7], s[8])
        flat = {
            "x": [reference[i] for i in range(3)],
            "x_dot": (0.0, 0.0, 0.0),
            "x_ddot": (0.0, 0.0, 0.0),
            "yaw": reference[3],
            "yaw_dot": 0.0,
        }
        command = se3_command(params, gains, x, v, q, w, flat)
        wrench = ca.vertcat(command.cmd_thrust, *command.cmd_moment)
        self.wrench = ca.Function("se3_wrench", [s, reference], [wrench, ca.jacobian(wrench, s)])
        tm = ca.SX.sym("tm", 4)
        speeds = ca.vertcat(
            *motor_speeds_from_thrusts(allocate(params.allocation, tm[0], (tm[1], tm[2], tm[3])), params.k_eta)
        )
        self.speeds = ca.Function("se3_speeds", [tm], [speeds, ca.jacobian(speeds, tm)])
        self.n = n


_CACHE = {}


def _functions(vehicle, gains):
    key = (vehicle.key, gains.kp_pos, gains.kd_pos, gains.kp_att, gains.kd_att)
    found = _CACHE.get(key)
    if found is None:
        found = _CACHE[key] = _SE3Functions(vehicle, gains)
    return found


def _check_hover(op):
    if np.any(np.abs(op.v) > 1e-12) or np.any(np.abs(op.airspeed) > 1e-12):
        raise ValueError(
            "the SE(3) law (no drag feed-forward, no integral action) is in "
            "equilibrium only at a hover in still air; trim with zero velocity and wind"
        )


def se3_plant(vehicle, op, motors=True, gains=None):
    """The plant with the SE(3) controller's wrench commands (thrust, Mx, My, Mz) as inputs.

    The commands reach the rotors through the controller's allocation and square root
    (not the linearised aerodynamic allocation of :func:`~rotorfmu.linear.linearize`).

    Returns
    -------
    control.StateSpace
    """
    veh = Vehicle(vehicle)
    _check_hover(op)
    gains = SE3Gains.from_quad_params(veh.quad_params) if gains is None else gains
    f = _functions(veh, gains)
    reference = np.concatenate([op.x, [op.yaw]])
    wrench0, _ = f.wrench(op.state(motors=False), reference)
    speeds0, to_speeds = f.speeds(wrench0)
    if not np.allclose(vector(speeds0), op.rotor_speeds, rtol=1e-9):
        raise ValueError("the SE(3) command at the operating point is not its rotor speeds")
    J = jacobians(veh.quad_params, op, motors=motors)
    states = RIGID_STATES + (rotor_state_names(f.n) if motors else ())
    return control.ss(
        J.A,
        J.B @ matrix(to_speeds),
        np.eye(len(states)),
        np.zeros((len(states), 4)),
        states=list(states),
        inputs=list(WRENCH_INPUTS),
        outputs=list(states),
        name=f"{op.vehicle or 'vehicle'} SE3 plant",
    )


def se3_gain(vehicle, op, motors=True, gains=None):
    """K_se3 = -d(cmd_thrust, cmd_moment)/ds at the operating point (4 x states).

    Examples
    --------
    >>> from rotorfmu.linear import trim
    >>> from rotorfmu.linear.se3_closed_loop import se3_gain
    >>> K = se3_gain("crazyflie", trim("crazyflie"))
    >>> round(float(K[0, 2]), 4)      # d thrust / dz = m kp_z = 0.03 * 15
    0.45
    """
    veh = Vehicle(vehicle)
    _check_hover(op)
    gains = SE3Gains.from_quad_params(veh.quad_params) if gains is None else gains
    f = _functions(veh, gains)
    _, dwrench = f.wrench(op.state(motors=False), np.concatenate([op.x, [op.yaw]]))
    K = -matrix(dwrench)
    if motors:
        K = np.hstack([K, np.zeros((4, f.n))])
    return K


def se3_closed_loop(vehicle, op, motors=True, gains=None, dt=None):
    """RotorPy's SE(3) controller closed around the linear plant.

    Parameters
    ----------
    vehicle : str or dict
    op : OperatingPoint
        A hover in still air (``trim(vehicle)``).
    motors : bool, optional
        Include the motor lag (default True).
    gains : rotorfmu.models.se3_control.SE3Gains, optional
        Default: RotorPy 3.0.0's, with kp_att, kd_att from the vehicle.
    dt : float, optional
        Controller period: the plant is sampled with a zero-order hold.

    Returns
    -------
    plant : control.StateSpace
        :func:`se3_plant` (discrete if ``dt``).
    design : rotorfmu.linear.analysis.StateFeedback
        ``K`` = :func:`se3_gain`, the closed loop and its poles.

    Examples
    --------
    >>> from rotorfmu.linear import trim
    >>> from rotorfmu.linear.analysis import loop_at_input, margins
    >>> from rotorfmu.linear.se3_closed_loop import se3_closed_loop
    >>> plant, design = se3_closed_loop("crazyflie", trim("crazyflie"))
    >>> round(margins(loop_at_input(plant, design.K, "My")).phase_margin, 1)
    16.6
    """
    from .analysis import discretize

    plant = se3_plant(vehicle, op, motors=motors, gains=gains)
    if dt is not None:
        plant = discretize(plant, dt)
    K = se3_gain(vehicle, op, motors=motors, gains=gains)
    cl = closed_loop(plant, K)
    return plant, StateFeedback(K=K, closed_loop=cl, poles=np.linalg.eigvals(cl.A))
