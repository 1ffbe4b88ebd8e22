"""Multirotor FMU: the Newton-Euler rigid body with RotorPy's aerodynamic wrench.

Inputs are the rotor speeds and their time derivatives at the communication point
(from the Motors FMU) and the wind; inside a doStep the rotor speeds follow
``rotor_coupling`` and the body is integrated with ``substeps`` RK4 steps
(``rotorfmu_models.multirotor.step``). Outputs are the state and, as direct
feedthrough, the accelerations v_dot (world) and w_dot (body) at the current state and
inputs. Defaults: the Crazyflie of RotorPy 3.0.0, hovering. See fmus/README.md.
"""

import math

from rotorfmu_fmu_runtime import INPUT, OUTPUT, PARAMETER, TableSlave, boolean, integer, matrix, real, vector
from rotorfmu_fmu_runtime.slots import MAX_ROTORS, check_rotor_slots
from rotorfmu_models import checks, motors
from rotorfmu_models.multirotor import GRAVITY, MultirotorParams, rigid_body_derivative, step

# Crazyflie 2.x (rotorfmu.vehicles.crazyflie, RotorPy 3.0.0); tests compare them.
MASS = 0.03
K_ETA = 2.3e-08
ARM = 0.043
SQRT_HALF = 0.70710678118
QUAD_X = [(ARM * SQRT_HALF, ARM * SQRT_HALF, 0.0), (ARM * SQRT_HALF, -ARM * SQRT_HALF, 0.0),
          (-ARM * SQRT_HALF, -ARM * SQRT_HALF, 0.0), (-ARM * SQRT_HALF, ARM * SQRT_HALF, 0.0)]
HOVER = math.sqrt(MASS * GRAVITY / (4 * K_ETA))
EMPTY = MAX_ROTORS - 4

SPEEDS = ("rotor_speeds", "rotor_speeds_dot", "wind")
COEFFICIENTS = ("c_Dx", "c_Dy", "c_Dz", "k_d", "k_z", "k_h", "k_flap")


class Multirotor(TableSlave):
    """Rigid body of a multirotor with up to 8 rotors."""

    description = ("Multirotor rigid body with RotorPy 3.0.0's aerodynamic wrench (rotor drag, "
                   "induced thrust, blade flapping, parasitic drag); RK4 with a reconstructed "
                   "in-step rotor speed")

    VARIABLES = [
        real("mass", PARAMETER, "vehicle mass", "kg", start=MASS),
        real("Ixx", PARAMETER, "moment of inertia about body x", "kg.m2", start=1.43e-5),
        real("Iyy", PARAMETER, "moment of inertia about body y", "kg.m2", start=1.43e-5),
        real("Izz", PARAMETER, "moment of inertia about body z", "kg.m2", start=2.89e-5),
        real("Ixy", PARAMETER, "product of inertia xy", "kg.m2", start=0.0),
        real("Ixz", PARAMETER, "product of inertia xz", "kg.m2", start=0.0),
        real("Iyz", PARAMETER, "product of inertia yz", "kg.m2", start=0.0),
        real("c_Dx", PARAMETER, "parasitic drag coefficient, body x", "N.s2/m2", start=0.0),
        real("c_Dy", PARAMETER, "parasitic drag coefficient, body y", "N.s2/m2", start=0.0),
        real("c_Dz", PARAMETER, "parasitic drag coefficient, body z", "N.s2/m2", start=0.0),
        real("k_eta", PARAMETER, "thrust coefficient", "N.s2/rad2", start=K_ETA),
        real("k_m", PARAMETER, "yaw moment coefficient", "N.m.s2/rad2", start=7.8e-10),
        real("k_d", PARAMETER, "rotor drag coefficient, in-plane", "N.s2/(m.rad)", start=10.2506e-07),
        real("k_z", PARAMETER, "rotor drag coefficient, axial", "N.s2/(m.rad)", start=7.553e-07),
        real("k_h", PARAMETER, "induced inflow (translational lift) coefficient", "N.s2/m2", start=0.0),
        real("k_flap", PARAMETER, "blade flapping moment coefficient", "N.s2/rad", start=0.0),
        real("tau_m", PARAMETER, "motor time constant (for rotor_coupling 2)", "s", start=0.072),
        real("rotor_speed_min", PARAMETER, "lowest rotor speed (checked here; Motors clips)", "rad/s", start=0.0),
        real("rotor_speed_max", PARAMETER, "highest rotor speed (checked here; Motors clips)", "rad/s",
             start=2500.0),
        real("g", PARAMETER, "gravitational acceleration", "m/s2", start=GRAVITY),
        integer("num_rotors", PARAMETER, "number of rotors used (slots 1..num_rotors)", start=4),
        *matrix(real, "rotor_pos", MAX_ROTORS, 3, PARAMETER, "rotor hub position in the body frame", "m",
                start=QUAD_X + [(0.0, 0.0, 0.0)] * EMPTY),
        *vector(integer, "rotor_directions", MAX_ROTORS, PARAMETER,
                "rotor spin direction (+1 or -1; 0 for an unused slot)", start=[1, -1, 1, -1] + [0] * EMPTY),
        boolean("aero", PARAMETER, "aerodynamic wrench on (rotor drag, flapping, parasitic drag)", start=True),
        integer("substeps", PARAMETER, "RK4 sub-steps per doStep", start=1),
        integer("rotor_coupling", PARAMETER,
                "rotor speed inside a step: 0 zero-order hold, 1 linear, 2 first-order lag",
                start=motors.FIRST_ORDER_LAG),
        *vector(real, "x0", 3, PARAMETER, "initial position, world", "m", start=0.0),
        *vector(real, "v0", 3, PARAMETER, "initial velocity, world", "m/s", start=0.0),
        *vector(real, "q0", 4, PARAMETER, "initial attitude quaternion (qx, qy, qz, qw), body to world", "1",
                start=[0.0, 0.0, 0.0, 1.0]),
        *vector(real, "w0", 3, PARAMETER, "initial body rates", "rad/s", start=0.0),
        *vector(real, "rotor_speeds", MAX_ROTORS, INPUT, "rotor speed", "rad/s",
                start=[HOVER] * 4 + [0.0] * EMPTY),
        *vector(real, "rotor_speeds_dot", MAX_ROTORS, INPUT, "rotor acceleration", "rad/s2", start=0.0),
        *vector(real, "wind", 3, INPUT, "wind velocity, world", "m/s", start=0.0),
        *vector(real, "x", 3, OUTPUT, "position, world", "m"),
        *vector(real, "v", 3, OUTPUT, "velocity, world", "m/s"),
        *vector(real, "q", 4, OUTPUT, "attitude quaternion (qx, qy, qz, qw), body to world", "1",
                start=[0.0, 0.0, 0.0, 1.0]),
        *vector(real, "w", 3, OUTPUT, "body rates", "rad/s"),
        *vector(real, "v_dot", 3, OUTPUT, "acceleration, world", "m/s2", depends=("rotor_speeds", "wind")),
        *vector(real, "w_dot", 3, OUTPUT, "angular acceleration, body", "rad/s2",
                depends=("rotor_speeds", "wind")),
    ]

    def _quad_params(self):
        p = {name: self.value(name) for name in ("mass", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz",
                                                  "k_eta", "k_m", "tau_m", "rotor_speed_min",
                                                  "rotor_speed_max", *COEFFICIENTS)}
        n = self.value("num_rotors")
        positions = self.value("rotor_pos")
        p["rotor_pos"] = [tuple(positions[3 * i:3 * i + 3]) for i in range(n)]
        p["rotor_directions"] = self.value("rotor_directions")[:n]
        p["num_rotors"] = n
        return p

    def check_parameters(self):
        n = checks.integer_between("num_rotors", self.value("num_rotors"), 3, MAX_ROTORS)
        positions = self.value("rotor_pos")
        check_rotor_slots(n, [positions[3 * i:3 * i + 3] for i in range(MAX_ROTORS)],
                          self.value("rotor_directions"))
        checks.multirotor(self._quad_params())
        checks.positive("g", self.value("g"))
        checks.integer_between("substeps", self.value("substeps"), 1, 10000)
        checks.integer_between("rotor_coupling", self.value("rotor_coupling"), 0, 2)
        for name in ("x0", "v0", "q0", "w0"):
            for i, c in enumerate(self.value(name), start=1):
                checks.finite(f"{name}[{i}]", c)
        if sum(c * c for c in self.value("q0")) == 0:
            raise checks.ParameterError("q0", self.value("q0"), "q0 is a nonzero quaternion")

    def prepare(self):
        v = self.value
        n = v("num_rotors")
        positions = v("rotor_pos")
        self.params = MultirotorParams(
            mass=v("mass"),
            inertia=((v("Ixx"), v("Ixy"), v("Ixz")), (v("Ixy"), v("Iyy"), v("Iyz")), (v("Ixz"), v("Iyz"), v("Izz"))),
            rotor_positions=[positions[3 * i:3 * i + 3] for i in range(n)],
            rotor_directions=v("rotor_directions")[:n],
            k_eta=v("k_eta"), k_m=v("k_m"), k_d=v("k_d"), k_z=v("k_z"), k_h=v("k_h"), k_flap=v("k_flap"),
            c_D=(v("c_Dx"), v("c_Dy"), v("c_Dz")), aero=v("aero"), gravity=v("g"))
        self.n = self.params.num_rotors
        self.tau_m = self.value("tau_m")
        self.coupling = self.value("rotor_coupling")
        self.substeps = self.value("substeps")
        s = self.slots
        self.s_x, self.s_v, self.s_q, self.s_w = s["x"], s["v"], s["q"], s["w"]
        self.s_v_dot, self.s_w_dot = s["v_dot"], s["w_dot"]
        first = s["rotor_speeds"].start
        self.s_speeds = slice(first, first + self.n)
        first = s["rotor_speeds_dot"].start
        self.s_speeds_dot = slice(first, first + self.n)
        self.s_wind = s["wind"]

    def start(self):
        values = self.values
        q0 = self.value("q0")
        norm = math.sqrt(sum(c * c for c in q0))
        values[self.s_x] = self.value("x0")
        values[self.s_v] = self.value("v0")
        values[self.s_q] = [c / norm for c in q0]
        values[self.s_w] = self.value("w0")

    def step(self, t, h):
        values = self.values
        x, v, q, w = step(self.params, values[self.s_x], values[self.s_v], values[self.s_q], values[self.s_w],
                          values[self.s_speeds], values[self.s_speeds_dot], values[self.s_wind],
                          h, self.tau_m, self.coupling, self.substeps)
        values[self.s_x] = x
        values[self.s_v] = v
        values[self.s_q] = q
        values[self.s_w] = w

    def update_outputs(self):
        values = self.values
        _, v_dot, _, w_dot = rigid_body_derivative(self.params, values[self.s_v], values[self.s_q],
                                                   values[self.s_w], values[self.s_speeds], values[self.s_wind])
        values[self.s_v_dot] = v_dot
        values[self.s_w_dot] = w_dot

