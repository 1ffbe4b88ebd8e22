"""Motors FMU: up to 8 first-order motors with RotorPy's noise and clipping.

Per doStep and active rotor i: the exact response to the clipped command held over
the step, then additive noise N(0, motor_noise_std) from its seeded stream (``rotorfmu_fmu_runtime.noise``),
then clipping to [rotor_speed_min, rotor_speed_max] (RotorPy 3.0.0's order). The
output rotor_speeds_dot = (clip(cmd) - w) / tau_m depends on the command (direct
feedthrough). Unused slots stay at 0. See fmus/README.md.
"""

from rotorfmu_fmu_runtime import INPUT, OUTPUT, PARAMETER, TableSlave, integer, real, vector
from rotorfmu_fmu_runtime.noise import generator, get_state, set_state
from rotorfmu_fmu_runtime.slots import MAX_ROTORS
from rotorfmu_fmu_runtime.vehicle import hover_speed
from rotorfmu_models import checks
from rotorfmu_models.motors import clipped_command, motor_derivative, motor_step
from rotorfmu_models.scalar import clip

# Crazyflie 2.x (rotorfmu.vehicles.crazyflie), hovering; tests compare them.
HOVER = hover_speed()
EMPTY = MAX_ROTORS - 4


class Motors(TableSlave):
    """First-order motors with command clipping and seeded speed noise."""

    description = (
        "Multirotor motors: first-order lag to the clipped command (exact over each step), "
        "additive Gaussian speed noise, clipping; RotorPy 3.0.0 semantics"
    )

    VARIABLES = [
        integer("num_rotors", PARAMETER, "number of motors used (slots 1..num_rotors)", start=4, min=3, max=MAX_ROTORS),
        real("tau_m", PARAMETER, "motor time constant", "s", start=0.072, above=0.0),
        real("rotor_speed_min", PARAMETER, "lowest rotor speed", "rad/s", start=0.0, min=0.0),
        real("rotor_speed_max", PARAMETER, "highest rotor speed", "rad/s", start=2500.0),
        real(
            "motor_noise_std",
            PARAMETER,
            "standard deviation of the speed noise added per step",
            "rad/s",
            start=0.0,
            min=0.0,
        ),
        integer("seed", PARAMETER, "seed of the noise generator", start=0),
        *vector(
            real,
            "rotor_speeds0",
            MAX_ROTORS,
            PARAMETER,
            "initial rotor speed",
            "rad/s",
            start=[HOVER] * 4 + [0.0] * EMPTY,
        ),
        *vector(
            real,
            "cmd_motor_speeds",
            MAX_ROTORS,
            INPUT,
            "commanded rotor speed",
            "rad/s",
            start=[HOVER] * 4 + [0.0] * EMPTY,
        ),
        *vector(real, "rotor_speeds", MAX_ROTORS, OUTPUT, "rotor speed", "rad/s"),
        *vector(
            real,
            "rotor_speeds_dot",
            MAX_ROTORS,
            OUTPUT,
            "rotor acceleration (clip(cmd) - w) / tau_m",
            "rad/s2",
            depends=("cmd_motor_speeds[{i}]",),
        ),
    ]

    def check_parameters(self):
        checks.speed_range(self.value("rotor_speed_min"), self.value("rotor_speed_max"))
        self.check_each(checks.finite, "rotor_speeds0")

    def prepare(self):
        self.n = self.value("num_rotors")
        self.tau_m = self.value("tau_m")
        self.low = self.value("rotor_speed_min")
        self.high = self.value("rotor_speed_max")
        self.noise = self.value("motor_noise_std")
        self.rng = generator("Motors", self.value("seed"))
        s = self.slots
        self.s_cmd = slice(s["cmd_motor_speeds"].start, s["cmd_motor_speeds"].start + self.n)
        self.s_speeds = slice(s["rotor_speeds"].start, s["rotor_speeds"].start + self.n)
        self.s_speeds_dot = slice(s["rotor_speeds_dot"].start, s["rotor_speeds_dot"].start + self.n)

    def start(self):
        self.values[self.s_speeds] = self.value("rotor_speeds0")[: self.n]

    def step(self, t, h):
        values = self.values
        low, high, tau_m = self.low, self.high, self.tau_m
        speeds = [
            motor_step(w, clipped_command(c, low, high), tau_m, h)
            for w, c in zip(values[self.s_speeds], values[self.s_cmd])
        ]
        if self.noise > 0:
            gauss, std = self.rng.gauss, self.noise
            speeds = [w + gauss(0.0, std) for w in speeds]
        values[self.s_speeds] = [clip(w, low, high) for w in speeds]

    def update_outputs(self):
        values = self.values
        low, high, tau_m = self.low, self.high, self.tau_m
        values[self.s_speeds_dot] = [
            motor_derivative(w, clipped_command(c, low, high), tau_m)
            for w, c in zip(values[self.s_speeds], values[self.s_cmd])
        ]

    def internal_state(self):
        return {"rng": get_state(self.rng)}

    def restore_internal_state(self, data):
        set_state(self.rng, data["rng"])
