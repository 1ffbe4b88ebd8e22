"""Newton-Euler rigid body of a multirotor with RotorPy's lumped aerodynamics.

Any number n >= 3 of co-planar rotors, at positions r_i in the body frame, spinning in
directions d_i = +1 or -1, all thrusting along body z. World z points up.

Wrench (body frame), with the body airspeed v_B = R^T (v - wind) and the airspeed at
rotor i's hub v_i = v_B + w x r_i:

    thrust      T_i = (0, 0, k_eta w_i^2 + k_h (v_ix^2 + v_iy^2))
    rotor drag  H_i = -w_i diag(k_d, k_d, k_z) v_i                  (the H-force)
    parasitic   D   = -|v_B| diag(c_Dx, c_Dy, c_Dz) v_B
    flapping    M_flap,i = -k_flap w_i (v_i x e3)
    yaw         M_yaw,i  = d_i k_m w_i^2 e3

    F_B = sum_i (T_i + H_i) + D
    M_B = sum_i r_i x (T_i + H_i) + sum_i (M_yaw,i + M_flap,i)

With ``aero`` off only k_eta w_i^2, its moment r_i x T_i and M_yaw remain.

Motion (the state is x, v in the world frame, q body to world, w body rates):

    dx/dt = v
    dv/dt = (m g_W + R F_B) / m,        g_W = (0, 0, -g)
    dq/dt = 1/2 G(q)^T w
    dw/dt = J^-1 (M_B - w x J w)        J the full inertia tensor

Ground contact (RotorPy's, optional): on the ground (z <= 0.001 m) a normal force
cancels a net downward force; after each step a vehicle on the ground is put on it
(z = 0, no downward speed), its horizontal velocity is damped by (1 - beta), its body
rates are zeroed and its attitude is flattened to its heading.
"""

from . import vec3
from .integrators import rk4
from .motors import rotor_speed_in_step
from .rotation import normalized, quaternion_derivative, rotation_matrix
from .scalar import atan2, cos, norm3, real, sin

GRAVITY = 9.81
GROUND_HEIGHT = 0.001  # m: at or below it the vehicle is on the ground


class MultirotorParams:
    """The physical constants of one multirotor, in SI units.

    Build it with :meth:`from_quad_params` from a RotorPy ``quad_params`` dict (or one
    of :mod:`rotorfmu.vehicles`). The attributes are plain floats and tuples (casadi symbols for a
    batch traced with symbolic parameters, :mod:`rotorfmu.batch.equations`).
    """

    def __init__(
        self,
        mass,
        inertia,
        rotor_positions,
        rotor_directions,
        k_eta,
        k_m,
        k_d=0.0,
        k_z=0.0,
        k_h=0.0,
        k_flap=0.0,
        c_D=(0.0, 0.0, 0.0),
        aero=True,
        gravity=GRAVITY,
    ):
        self.mass = real(mass)
        self.inertia = tuple(tuple(real(v) for v in row) for row in inertia)
        self.inertia_inverse = vec3.inverse(self.inertia)
        self.rotor_positions = tuple(tuple(real(v) for v in r) for r in rotor_positions)
        self.rotor_directions = tuple(real(d) for d in rotor_directions)
        self.num_rotors = len(self.rotor_positions)
        self.k_eta = real(k_eta)
        self.k_m = real(k_m)
        self.k_d = real(k_d)
        self.k_z = real(k_z)
        self.k_h = real(k_h)
        self.k_flap = real(k_flap)
        self.c_D = tuple(real(c) for c in c_D)
        self.aero = bool(aero)
        self.gravity = real(gravity)
        self.weight = (0.0, 0.0, -self.mass * self.gravity)

    @classmethod
    def from_quad_params(cls, quad_params, aero=True):
        """Parameters from a dict with RotorPy's ``quad_params`` keys.

        Missing aerodynamic coefficients default to 0, as in RotorPy.
        """
        p = quad_params
        inertia, positions, directions = inertia_and_rotors(p)
        return cls(
            mass=p["mass"],
            inertia=inertia,
            rotor_positions=positions,
            rotor_directions=directions,
            k_eta=p["k_eta"],
            k_m=p["k_m"],
            k_d=p.get("k_d", 0.0),
            k_z=p.get("k_z", 0.0),
            k_h=p.get("k_h", 0.0),
            k_flap=p.get("k_flap", 0.0),
            c_D=(p.get("c_Dx", 0.0), p.get("c_Dy", 0.0), p.get("c_Dz", 0.0)),
            aero=aero,
        )


def inertia_and_rotors(p):
    """(inertia, rotor positions, rotor directions) of a RotorPy ``quad_params`` dict, as tuples and floats."""
    inertia = (
        (p["Ixx"], p.get("Ixy", 0.0), p.get("Ixz", 0.0)),
        (p.get("Ixy", 0.0), p["Iyy"], p.get("Iyz", 0.0)),
        (p.get("Ixz", 0.0), p.get("Iyz", 0.0), p["Izz"]),
    )
    rotor_pos = p["rotor_pos"]
    positions = [rotor_pos[key] for key in rotor_pos] if isinstance(rotor_pos, dict) else rotor_pos
    positions = [tuple(float(c) for c in r) for r in positions]
    directions = [float(d) for d in p["rotor_directions"]]
    return inertia, positions, directions


def body_wrench(p, body_rates, rotor_speeds, body_airspeed):
    """Total force and moment on the body, both in the body frame.

    Parameters
    ----------
    p : MultirotorParams
    body_rates : 3-sequence
        Angular velocity w in the body frame, rad/s.
    rotor_speeds : sequence of p.num_rotors
        Rotor speeds w_i, rad/s.
    body_airspeed : 3-sequence
        v_B = R^T (v - wind), m/s.

    Returns
    -------
    force, moment : tuple of 3
    """
    force = (0.0, 0.0, 0.0)
    moment = (0.0, 0.0, 0.0)
    for r, d, omega in zip(p.rotor_positions, p.rotor_directions, rotor_speeds):
        thrust = p.k_eta * omega * omega
        if p.aero:
            v = vec3.add(body_airspeed, vec3.cross(body_rates, r))
            thrust = thrust + p.k_h * (v[0] * v[0] + v[1] * v[1])
            rotor_force = (-omega * p.k_d * v[0], -omega * p.k_d * v[1], thrust - omega * p.k_z * v[2])
            flapping = (-p.k_flap * omega * v[1], p.k_flap * omega * v[0], 0.0)
        else:
            rotor_force = (0.0, 0.0, thrust)
            flapping = (0.0, 0.0, 0.0)
        yaw = (0.0, 0.0, d * p.k_m * omega * omega)
        force = vec3.add(force, rotor_force)
        moment = vec3.add(moment, vec3.add(vec3.cross(r, rotor_force), vec3.add(yaw, flapping)))
    if p.aero:
        speed = norm3(*body_airspeed)
        drag = tuple(-speed * c * va for c, va in zip(p.c_D, body_airspeed))
        force = vec3.add(force, drag)
    return force, moment


def rigid_body_derivative(p, v, q, w, rotor_speeds, wind, on_ground=False):
    """Time derivative of the rigid-body state (x, v, q, w).

    Parameters
    ----------
    p : MultirotorParams
    v : 3-sequence
        World velocity, m/s.
    q : 4-sequence
        Attitude quaternion (qx, qy, qz, qw), body to world.
    w : 3-sequence
        Body rates, rad/s.
    rotor_speeds : sequence
        Actual rotor speeds, rad/s.
    wind : 3-sequence
        World wind velocity, m/s.
    on_ground : bool
        Whether the vehicle stands on the ground: a normal force then cancels a net
        downward force (floats only).

    Returns
    -------
    x_dot, v_dot, q_dot, w_dot : tuples of 3, 3, 4, 3
    """
    R = rotation_matrix(q)
    body_airspeed = vec3.transpose_matvec(R, vec3.sub(v, wind))
    force_body, moment_body = body_wrench(p, w, rotor_speeds, body_airspeed)
    force_world = vec3.add(p.weight, vec3.matvec(R, force_body))
    if on_ground and force_world[2] < 0:
        force_world = (force_world[0], force_world[1], 0.0)
    v_dot = tuple(f / p.mass for f in force_world)
    gyroscopic = vec3.cross(w, vec3.matvec(p.inertia, w))
    w_dot = vec3.matvec(p.inertia_inverse, vec3.sub(moment_body, gyroscopic))
    return tuple(v), v_dot, quaternion_derivative(q, w), w_dot


def hover_rotor_speed(p):
    """The rotor speed that holds the vehicle in still air: sqrt(m g / (n k_eta)), rad/s."""
    return (p.mass * p.gravity / (p.num_rotors * p.k_eta)) ** 0.5


def step(p, x, v, q, w, rotor_speeds, rotor_speeds_dot, wind, h, tau_m, coupling, substeps=1, ground_friction=None):
    """Advance the rigid body by h with fixed-step RK4; the quaternion is renormalised.

    The rotor speeds inside the step follow ``coupling`` (see :mod:`.motors`) from
    their values and derivatives at the step's start; the wind is held. With
    ``ground_friction`` (beta) given, the ground contact of the module text applies.

    Returns
    -------
    x, v, q, w : tuples of 3, 3, 4, 3
    """
    n = p.num_rotors
    ground = ground_friction is not None

    def derivative(s, y):
        speeds = [rotor_speed_in_step(coupling, rotor_speeds[i], rotor_speeds_dot[i], tau_m, s) for i in range(n)]
        on_ground = ground and y[2] <= GROUND_HEIGHT
        x_dot, v_dot, q_dot, w_dot = rigid_body_derivative(p, y[3:6], y[6:10], y[10:13], speeds, wind, on_ground)
        return [*x_dot, *v_dot, *q_dot, *w_dot]

    y = rk4(derivative, 0.0, [*x, *v, *q, *w], h, substeps)
    x, v, q, w = tuple(y[0:3]), tuple(y[3:6]), normalized(y[6:10]), tuple(y[10:13])
    if ground and x[2] <= GROUND_HEIGHT:
        x, v, q, w = ground_contact(x, v, q, ground_friction)
    return x, v, q, w


def ground_contact(x, v, q, beta):
    """A vehicle on the ground after a step: z = 0, v_z >= 0, v_xy damped by (1 - beta), w = 0, level at its heading.

    The heading is the last angle of R = Rx(a) Ry(b) Rz(c), as RotorPy takes it.
    """
    R = rotation_matrix(q)
    heading = atan2(-R[0][1], R[0][0])
    level = (0.0, 0.0, sin(0.5 * heading), cos(0.5 * heading))
    return ((x[0], x[1], 0.0), ((1.0 - beta) * v[0], (1.0 - beta) * v[1], max(v[2], 0.0)), level, (0.0, 0.0, 0.0))
