"""Aerosonde FMU: a fixed-wing aircraft after Beard & McLain, chapters 3-4 (rotorfmu_models.fixed_wing).

Inputs are the control surfaces (elevator, aileron, rudder, rad) and the throttle (0..1),
each within its declared bounds (a value beyond them fails the step, naming the bound),
the wind in the Wind FMU's world frame (x north, y west, z up) and a gust in the body
frame (as the book adds its Dryden gusts), which enter through the airspeed. The state
is the book's: position NED, body velocity (u, v, w), the attitude quaternion body -> NED
and the body rates (p, q, r), integrated by ``substeps`` RK4 steps per doStep with the
inputs held. Outputs: the state, the air data (Va, alpha, beta), the altitude, the Euler
angles, the course, the ground speed and the specific force (what accelerometers read).
The air data and the specific force are the state's in the wind, gust and controls the
last step was integrated with (the start values' at initialisation): no output depends
directly on an input, so the aircraft closes a loop with its autopilot in any master.
Defaults: the Aerosonde (rotorfmu.parameters.aerosonde), trimmed straight and level at
25 m/s and 100 m. See fmus/README.md.
"""

import math

from rotorfmu_fmu_runtime import INPUT, OUTPUT, PARAMETER, TableSlave, integer, real, vector
from rotorfmu_models import checks, vec3
from rotorfmu_models.fixed_wing import PARAMETERS, FixedWingParams, air_data, derivatives, specific_force
from rotorfmu_models.integrators import rk4
from rotorfmu_models.rotation import euler_zyx_from_matrix, normalized, rotation_matrix

# The Aerosonde of rotorfmu.parameters.aerosonde (mavsim's aerosonde_parameters.py); tests compare them.
AEROSONDE = {
    "mass": 11.0, "Jx": 0.8244, "Jy": 1.135, "Jz": 1.759, "Jxz": 0.1204, "S_wing": 0.55, "b": 2.8956,
    "c": 0.18994, "rho": 1.2682, "e": 0.9, "gravity": 9.81, "C_L_0": 0.23, "C_D_0": 0.043, "C_m_0": 0.0135,
    "C_L_alpha": 5.61, "C_D_alpha": 0.03, "C_m_alpha": -2.74, "C_L_q": 7.95, "C_D_q": 0.0, "C_m_q": -38.21,
    "C_L_delta_e": 0.13, "C_D_delta_e": 0.0135, "C_m_delta_e": -0.99, "M": 50.0, "alpha0": 0.47,
    "epsilon": 0.16, "C_D_p": 0.0, "C_Y_0": 0.0, "C_ell_0": 0.0, "C_n_0": 0.0, "C_Y_beta": -0.98,
    "C_ell_beta": -0.13, "C_n_beta": 0.073, "C_Y_p": 0.0, "C_ell_p": -0.51, "C_n_p": 0.069, "C_Y_r": 0.0,
    "C_ell_r": 0.25, "C_n_r": -0.095, "C_Y_delta_a": 0.075, "C_ell_delta_a": 0.17, "C_n_delta_a": -0.011,
    "C_Y_delta_r": 0.19, "C_ell_delta_r": 0.0024, "C_n_delta_r": -0.069, "D_prop": 0.508,
    "KV": 60.0 / (2.0 * math.pi * 145.0), "KQ": 60.0 / (2.0 * math.pi * 145.0), "R_motor": 0.042, "i0": 1.5,
    "V_max": 44.4, "C_Q0": 0.00523, "C_Q1": 0.00497, "C_Q2": -0.01664, "C_T0": 0.09357, "C_T1": -0.06044,
    "C_T2": -0.1079,
}  # fmt: skip
# Its trim at Va = 25 m/s, straight and level (rotorfmu.linear.aircraft.trim): u, w, theta and the inputs.
TRIM_VELOCITY = (24.968622674110183, 0.0, 1.2521508526974614)
TRIM_THETA = 0.05010699815371063
TRIM_INPUTS = (-0.12504361296278219, 0.0018374813340363639, -0.00029293180687536233, 0.6767758123888618)
SURFACE_LIMIT = math.radians(45.0)

_UNITS = {"mass": "kg", "S_wing": "m2", "b": "m", "c": "m", "rho": "kg/m3", "gravity": "m/s2", "D_prop": "m"}
_UNITS.update({k: "kg.m2" for k in ("Jx", "Jy", "Jz", "Jxz")})
_UNITS.update({"KV": "V.s/rad", "KQ": "N.m/A", "R_motor": "Ohm", "i0": "A", "V_max": "V", "alpha0": "rad"})
_POSITIVE = ("mass", "Jx", "Jy", "Jz", "S_wing", "b", "c", "rho", "e", "D_prop", "KV", "KQ", "R_motor", "V_max")


def _parameter(name):
    bounds = {"above": 0.0} if name in _POSITIVE else {}
    return real(name, PARAMETER, f"Beard & McLain's {name}", _UNITS.get(name, "1"), start=AEROSONDE[name], **bounds)


class Aerosonde(TableSlave):
    """A fixed-wing aircraft (the Aerosonde by default), Beard & McLain chapters 3-4."""

    description = (
        "Fixed-wing aircraft of Beard & McLain, Small Unmanned Aircraft (2nd ed.): gravity, blended lift and "
        "drag, McLain's propeller and motor, wind through the airspeed; the Aerosonde's parameters; RK4"
    )

    VARIABLES = [
        *(_parameter(name) for name in PARAMETERS),
        integer("substeps", PARAMETER, "RK4 sub-steps per doStep", start=2, min=1, max=10000),
        *vector(real, "position0", 3, PARAMETER, "initial position (north, east, down)", "m", start=[0.0, 0.0, -100.0]),
        *vector(real, "velocity0", 3, PARAMETER, "initial velocity (u, v, w), body", "m/s", start=TRIM_VELOCITY),
        *vector(
            real,
            "q0",
            4,
            PARAMETER,
            "initial attitude quaternion (qx, qy, qz, qw), body to NED",
            "1",
            start=[0.0, math.sin(0.5 * TRIM_THETA), 0.0, math.cos(0.5 * TRIM_THETA)],
        ),
        *vector(real, "rates0", 3, PARAMETER, "initial body rates (p, q, r)", "rad/s", start=0.0),
        *(
            real(name, INPUT, f"{name} deflection", "rad", start=start, min=-SURFACE_LIMIT, max=SURFACE_LIMIT)
            for name, start in zip(("elevator", "aileron", "rudder"), TRIM_INPUTS)
        ),
        real("throttle", INPUT, "throttle delta_t", "1", start=TRIM_INPUTS[3], min=0.0, max=1.0),
        *vector(real, "wind", 3, INPUT, "wind velocity, world (x north, y west, z up: the Wind FMU's)", "m/s"),
        *vector(real, "position", 3, OUTPUT, "position (north, east, down)", "m"),
        *vector(real, "velocity", 3, OUTPUT, "velocity (u, v, w), body", "m/s"),
        *vector(real, "q", 4, OUTPUT, "attitude quaternion (qx, qy, qz, qw), body to NED", "1", start=[0, 0, 0, 1]),
        *vector(real, "rates", 3, OUTPUT, "body rates (p, q, r)", "rad/s"),
        real("Va", OUTPUT, "airspeed (in the wind of the last step)", "m/s"),
        real("alpha", OUTPUT, "angle of attack (in the wind of the last step)", "rad"),
        real("beta", OUTPUT, "sideslip angle (in the wind of the last step)", "rad"),
        real("altitude", OUTPUT, "altitude -down", "m"),
        real("phi", OUTPUT, "roll angle (ZYX Euler)", "rad"),
        real("theta", OUTPUT, "pitch angle (ZYX Euler)", "rad"),
        real("psi", OUTPUT, "heading (ZYX Euler)", "rad"),
        real("chi", OUTPUT, "course over ground", "rad"),
        real("Vg", OUTPUT, "ground speed", "m/s"),
        *vector(real, "x", 3, OUTPUT, "position, world (x north, y west, z up: the Wind FMU's)", "m"),
        *vector(real, "gust", 3, INPUT, "gust velocity, body (x forward, y right, z down)", "m/s"),
        *vector(real, "specific_force", 3, OUTPUT, "aerodynamic and propulsive force over the mass, body", "m/s2"),
    ]

    def check_parameters(self):
        v = self.value
        if not v("Jx") * v("Jz") - v("Jxz") ** 2 > 0:
            raise checks.ParameterError("Jxz", v("Jxz"), "Jx Jz - Jxz^2 > 0")
        self.check_each(checks.finite, "position0", "velocity0", "q0", "rates0")
        if sum(c * c for c in v("q0")) == 0:
            raise checks.ParameterError("q0", v("q0"), "q0 is a nonzero quaternion")

    def prepare(self):
        self.params = FixedWingParams(**{name: self.value(name) for name in PARAMETERS})
        self.substeps = self.value("substeps")
        s = self.slots
        self.s_state = slice(s["position"].start, s["rates"].stop)
        self.s_controls = slice(s["elevator"], s["throttle"] + 1)
        self.s_wind, self.s_gust = s["wind"], s["gust"]
        variables = self.table().variables
        self.bounded_inputs = [(vr, variables[vr]) for vr in range(s["elevator"], s["throttle"] + 1)]

    def start(self):
        values = self.values
        values[self.slots["position"]] = self.value("position0")
        values[self.slots["velocity"]] = self.value("velocity0")
        values[self.slots["q"]] = list(normalized(self.value("q0")))
        values[self.slots["rates"]] = self.value("rates0")
        self.air_wind, self.air_gust = ned(values[self.s_wind]), tuple(values[self.s_gust])
        self.update_state_outputs()

    def step(self, t, h):
        for vr, variable in self.bounded_inputs:
            if not variable.admits(self.values[vr]):
                raise checks.ParameterError(variable.name, self.values[vr], variable.bound_text())
        values = self.values
        p, controls, wind, gust = (
            self.params,
            tuple(values[self.s_controls]),
            ned(values[self.s_wind]),
            tuple(values[self.s_gust]),
        )
        state = rk4(lambda _, y: derivatives(p, y, controls, wind, gust), t, values[self.s_state], h, self.substeps)
        state[6:10] = normalized(state[6:10])
        if not all(math.isfinite(x) for x in state):
            raise FloatingPointError("the state is no longer finite")
        values[self.s_state] = state
        self.air_wind, self.air_gust = wind, gust
        self.update_state_outputs()

    def update_state_outputs(self):
        values, s = self.values, self.slots
        R = rotation_matrix(values[s["q"]])
        psi, theta, phi = euler_zyx_from_matrix(R)
        velocity = vec3.matvec(R, values[s["velocity"]])
        for name, value in (("phi", phi), ("theta", theta), ("psi", psi)):
            values[s[name]] = value
        north, east, down = values[s["position"]]
        values[s["x"]] = [north, -east, -down]
        values[s["altitude"]] = -down
        values[s["chi"]] = math.atan2(velocity[1], velocity[0])
        values[s["Vg"]] = math.sqrt(vec3.dot(velocity, velocity))
        body_velocity, rates = values[s["velocity"]], values[s["rates"]]
        Va, alpha, beta = air_data(body_velocity, R, self.air_wind, self.air_gust)
        values[s["Va"]], values[s["alpha"]], values[s["beta"]] = Va, alpha, beta
        controls = tuple(values[self.s_controls])
        air = (self.air_wind, self.air_gust)
        values[s["specific_force"]] = specific_force(self.params, R, body_velocity, rates, controls, *air)

    def internal_state(self):
        return {"air_wind": list(self.air_wind), "air_gust": list(self.air_gust)}

    def restore_internal_state(self, data):
        self.air_wind, self.air_gust = tuple(data["air_wind"]), tuple(data["air_gust"])


def ned(wind):
    """The Wind FMU's world wind (x north, y west, z up) in north-east-down."""
    return (wind[0], -wind[1], -wind[2])
