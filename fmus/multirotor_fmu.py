"""Multirotor FMU: the Newton-Euler rigid body with RotorPy's aerodynamic wrench.

Inputs are the rotor speeds and their time derivatives at the communication point
(from the Motors FMU) and the wind; inside a doStep the rotor speeds follow
``rotor_coupling`` and the body is integrated with ``substeps`` RK4 steps
(``rotorfmu_models.multirotor.step``). Outputs are the state and, as direct
feedthrough, the accelerations v_dot (world) and w_dot (body) at the current state and
inputs. Defaults: the Crazyflie of RotorPy 3.0.0, hovering. See fmus/README.md.
"""

import math

from rotorfmu_fmu_runtime import INPUT, OUTPUT, PARAMETER, TableSlave, boolean, integer, real, vector
from rotorfmu_fmu_runtime.slots import MAX_ROTORS
from rotorfmu_fmu_runtime.vehicle import (
    check_drag,
    check_vehicle,
    drag_variables,
    hover_speed,
    multirotor_params,
    vehicle_variables,
)
from rotorfmu_models import checks, motors
from rotorfmu_models.multirotor import GROUND_HEIGHT, rigid_body_derivative, step

# Crazyflie 2.x (rotorfmu.vehicles.crazyflie, RotorPy 3.0.0), hovering; tests compare them.
HOVER = hover_speed()
EMPTY = MAX_ROTORS - 4


class Multirotor(TableSlave):
    """Rigid body of a multirotor with up to 8 rotors."""

    description = (
        "Multirotor rigid body with RotorPy 3.0.0's aerodynamic wrench (rotor drag, "
        "induced thrust, blade flapping, parasitic drag); RK4 with a reconstructed "
        "in-step rotor speed"
    )

    VARIABLES = [
        *vehicle_variables(),
        *drag_variables(),
        real("tau_m", PARAMETER, "motor time constant (for rotor_coupling 2)", "s", start=0.072, above=0.0),
        real(
            "rotor_speed_min", PARAMETER, "lowest rotor speed (checked here; Motors clips)", "rad/s", start=0.0, min=0.0
        ),
        real("rotor_speed_max", PARAMETER, "highest rotor speed (checked here; Motors clips)", "rad/s", start=2500.0),
        boolean("aero", PARAMETER, "aerodynamic wrench on (rotor drag, flapping, parasitic drag)", start=True),
        integer("substeps", PARAMETER, "RK4 sub-steps per doStep", start=1, min=1, max=10000),
        integer(
            "rotor_coupling",
            PARAMETER,
            "rotor speed inside a step: 0 zero-order hold, 1 linear, 2 first-order lag",
            start=motors.FIRST_ORDER_LAG,
            min=0,
            max=2,
        ),
        *vector(real, "x0", 3, PARAMETER, "initial position, world", "m", start=0.0),
        *vector(real, "v0", 3, PARAMETER, "initial velocity, world", "m/s", start=0.0),
        *vector(
            real,
            "q0",
            4,
            PARAMETER,
            "initial attitude quaternion (qx, qy, qz, qw), body to world",
            "1",
            start=[0.0, 0.0, 0.0, 1.0],
        ),
        *vector(real, "w0", 3, PARAMETER, "initial body rates", "rad/s", start=0.0),
        *vector(real, "rotor_speeds", MAX_ROTORS, INPUT, "rotor speed", "rad/s", start=[HOVER] * 4 + [0.0] * EMPTY),
        *vector(real, "rotor_speeds_dot", MAX_ROTORS, INPUT, "rotor acceleration", "rad/s2", start=0.0),
        *vector(real, "wind", 3, INPUT, "wind velocity, world", "m/s", start=0.0),
        *vector(real, "x", 3, OUTPUT, "position, world", "m"),
        *vector(real, "v", 3, OUTPUT, "velocity, world", "m/s"),
        *vector(
            real, "q", 4, OUTPUT, "attitude quaternion (qx, qy, qz, qw), body to world", "1", start=[0.0, 0.0, 0.0, 1.0]
        ),
        *vector(real, "w", 3, OUTPUT, "body rates", "rad/s"),
        *vector(real, "v_dot", 3, OUTPUT, "acceleration, world", "m/s2", depends=("rotor_speeds", "wind")),
        *vector(real, "w_dot", 3, OUTPUT, "angular acceleration, body", "rad/s2", depends=("rotor_speeds", "wind")),
        # added after the first release of the table, at its end so that no value reference moves
        boolean("enable_ground", PARAMETER, "ground contact at z <= 0.001 m (RotorPy's model)", start=False),
        real(
            "ground_friction_beta",
            PARAMETER,
            "horizontal velocity damping per step on the ground",
            "1",
            start=0.3,
            min=0.0,
            max=1.0,
        ),
    ]

    def check_parameters(self):
        v = self.value
        check_vehicle(v)
        check_drag(v)
        checks.speed_range(v("rotor_speed_min"), v("rotor_speed_max"))
        self.check_each(checks.finite, "x0", "v0", "q0", "w0")
        if sum(c * c for c in v("q0")) == 0:
            raise checks.ParameterError("q0", v("q0"), "q0 is a nonzero quaternion")

    def prepare(self):
        self.params = multirotor_params(self.value, aero=self.value("aero"))
        self.n = self.params.num_rotors
        self.tau_m = self.value("tau_m")
        self.coupling = self.value("rotor_coupling")
        self.substeps = self.value("substeps")
        self.ground_friction = self.value("ground_friction_beta") if self.value("enable_ground") else None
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
        x, v, q, w = step(
            self.params,
            values[self.s_x],
            values[self.s_v],
            values[self.s_q],
            values[self.s_w],
            values[self.s_speeds],
            values[self.s_speeds_dot],
            values[self.s_wind],
            h,
            self.tau_m,
            self.coupling,
            self.substeps,
            self.ground_friction,
        )
        values[self.s_x] = x
        values[self.s_v] = v
        values[self.s_q] = q
        values[self.s_w] = w

    def update_outputs(self):
        values = self.values
        on_ground = self.ground_friction is not None and values[self.s_x][2] <= GROUND_HEIGHT
        _, v_dot, _, w_dot = rigid_body_derivative(
            self.params,
            values[self.s_v],
            values[self.s_q],
            values[self.s_w],
            values[self.s_speeds],
            values[self.s_wind],
            on_ground,
        )
        values[self.s_v_dot] = v_dot
        values[self.s_w_dot] = w_dot
