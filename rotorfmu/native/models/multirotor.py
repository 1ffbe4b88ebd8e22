"""The native Multirotor: RK4 sub-steps, accelerations and the Model Exchange derivative.

The equations are :mod:`rotorfmu.models.multirotor`'s, evaluated on the symbols of the
twin's parameters, inputs and state. A rotor count is a loop bound in the equations, so
each function comes in one variant per count (``_3`` .. ``_8``); the aerodynamic switch
``aero`` zeroes the drag coefficients, which gives the same numbers as the equations'
own switch. The rotor speed inside a step follows ``rotor_coupling`` through
``models.motors.rotor_speed_in_step``, selected at run time.

Ground contact (``enable_ground``) branches on numbers in the equations, so its two rules
are restated here with casadi's ``if_else``: on the ground (z <= GROUND_HEIGHT) a net
downward force is cancelled (the vertical acceleration is 0 instead of negative), and
``Multirotor_level`` gives the level attitude at the vehicle's heading that the model file
applies, with z = 0, v_z >= 0, v_xy damped and w = 0, after a step that ends on the ground.
In Model Exchange the contact is an event (``GROUND_EVENT``, ``c/rf_ground.h``): the derivative's
14th element, the vertical acceleration without the normal force, tells when a landed vehicle lifts off.
"""

import casadi as ca

from ...fmu_runtime.slots import MAX_ROTORS
from ...models import motors, vec3
from ...models.integrators import rk4_step
from ...models.multirotor import GROUND_HEIGHT, MultirotorParams, rigid_body_derivative
from ...models.rotation import normalized, rotation_matrix
from ...models.scalar import atan2, cos, sin
from ..symbolic import function

IDENTIFIER = "Multirotor"
MODEL_FILE = "multirotor_model.c"
STATE_VARIABLES = ("x", "v", "q", "w")
GROUND_EVENT = True  # Model Exchange: ground contact as an event indicator (rotorfmu.native.description)
ROTOR_COUNTS = range(3, MAX_ROTORS + 1)


def params(V, n):
    """A :class:`MultirotorParams` whose attributes are the symbols of the twin's parameters (n rotors)."""
    p = object.__new__(MultirotorParams)
    aero = V("aero")

    def drag(name):
        return ca.if_else(aero != 0, V(name), 0.0)

    p.mass = V("mass")
    Ixx, Iyy, Izz, Ixy, Ixz, Iyz = (V(k) for k in ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz"))
    p.inertia = ((Ixx, Ixy, Ixz), (Ixy, Iyy, Iyz), (Ixz, Iyz, Izz))
    p.inertia_inverse = vec3.inverse(p.inertia)
    positions = V("rotor_pos")
    p.rotor_positions = tuple(tuple(positions[3 * i : 3 * i + 3]) for i in range(n))
    p.rotor_directions = tuple(V("rotor_directions")[:n])
    p.num_rotors = n
    p.k_eta, p.k_m = V("k_eta"), V("k_m")
    p.k_d, p.k_z, p.k_h, p.k_flap = (drag(k) for k in ("k_d", "k_z", "k_h", "k_flap"))
    p.c_D = tuple(drag(k) for k in ("c_Dx", "c_Dy", "c_Dz"))
    p.aero = True
    p.gravity = V("g")
    p.weight = (0.0, 0.0, -p.mass * p.gravity)
    return p


def speed_in_step(V, i, s):
    """Rotor i's speed a time s into the step, as ``rotor_coupling`` reconstructs it."""
    w0, w_dot0, tau_m = V("rotor_speeds")[i], V("rotor_speeds_dot")[i], V("tau_m")
    coupling = V("rotor_coupling")
    lag = motors.rotor_speed_in_step(motors.FIRST_ORDER_LAG, w0, w_dot0, tau_m, s)
    linear = motors.rotor_speed_in_step(motors.LINEAR, w0, w_dot0, tau_m, s)
    held = motors.rotor_speed_in_step(motors.ZERO_ORDER_HOLD, w0, w_dot0, tau_m, s)
    return ca.if_else(coupling == motors.FIRST_ORDER_LAG, lag, ca.if_else(coupling == motors.LINEAR, linear, held))


def on_ground(V, z, v_dot_z):
    """The vertical acceleration with the ground's normal force (``rigid_body_derivative``'s on_ground)."""
    pressed = ca.logic_and(V("enable_ground") != 0, ca.logic_and(z <= GROUND_HEIGHT, v_dot_z < 0))
    return ca.if_else(pressed, 0.0, v_dot_z)


def substep(V, n, speed=speed_in_step, prefix=IDENTIFIER):
    """One RK4 sub-step from s0 to s0 + dt of ``models.multirotor.step`` (q not yet renormalised).

    ``speed(V, i, s)`` is rotor i's speed a time s into the step (default: as ``rotor_coupling`` says).
    """
    p = params(V, n)
    y = ca.SX.sym("y", 13)
    s0 = ca.SX.sym("s0")
    dt = ca.SX.sym("dt")
    wind = V("wind")

    def derivative(s, state):
        speeds = [speed(V, i, s) for i in range(n)]
        x_dot, v_dot, q_dot, w_dot = rigid_body_derivative(p, state[3:6], state[6:10], state[10:13], speeds, wind)
        v_dot = (v_dot[0], v_dot[1], on_ground(V, state[2], v_dot[2]))
        return [*x_dot, *v_dot, *q_dot, *w_dot]

    y1 = rk4_step(derivative, s0, [y[i] for i in range(13)], dt)
    return function(f"{prefix}_substep_{n}", [V.symbol, y, s0, dt], [y1], ["v", "y", "s0", "dt"], ["y1"])


def finish():
    """The end of a step: the quaternion renormalised."""
    y = ca.SX.sym("y", 13)
    q = normalized([y[6], y[7], y[8], y[9]])
    return function(
        "Multirotor_finish", [y], [[*(y[i] for i in range(6)), *q, *(y[i] for i in range(10, 13))]], ["y"], ["y1"]
    )


def state_derivative(V, n):
    """(x_dot, v_dot, q_dot, w_dot) at the state and the rotor speeds (feedthrough and Model Exchange).

    A 14th element is the vertical acceleration without the ground's normal force: the
    Model Exchange event indicator of a vehicle standing on the ground (lift-off when it turns positive).
    """
    p = params(V, n)
    x_dot, v_dot, q_dot, w_dot = rigid_body_derivative(p, V("v"), V("q"), V("w"), V("rotor_speeds")[:n], V("wind"))
    free_v_dot_z = v_dot[2]
    v_dot = (v_dot[0], v_dot[1], on_ground(V, V("x")[2], v_dot[2]))
    return function(
        f"Multirotor_derivative_{n}", [V.symbol], [[*x_dot, *v_dot, *q_dot, *w_dot, free_v_dot_z]], ["v"], ["y_dot"]
    )


def level():
    """``models.multirotor.ground_contact``'s attitude: level at the heading of R = Rx Ry Rz."""
    q = ca.SX.sym("q", 4)
    R = rotation_matrix([q[i] for i in range(4)])
    heading = atan2(-R[0][1], R[0][0])
    return function("Multirotor_level", [q], [[0.0, 0.0, sin(0.5 * heading), cos(0.5 * heading)]], ["q"], ["q_level"])


def functions(V):
    """Every function the model file calls."""
    return [substep(V, n) for n in ROTOR_COUNTS] + [state_derivative(V, n) for n in ROTOR_COUNTS] + [finish(), level()]
