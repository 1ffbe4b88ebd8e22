"""PwmMotorMap FMU: the motors' PWM and the battery voltage -> the rotor speed commands.

Per active rotor i the speed a brushed motor settles to at the duty cycle u_i =
pwm[i] / 65535 (``rotorfmu_models.motors.pwm_speed_command``):

    cmd_motor_speeds[i] = 0                                        if pwm[i] = 0
                          omega_0 + u_i (k_pwm + k_pwm_volt vbat)   else

a feedthrough of pwm[i] and vbat; unused slots stay at 0. The inputs are checked
against their declared bounds at every doStep (a value beyond them fails the step,
naming the bound). The map's coefficients are what ``rotorfmu calibrate`` fits; the
defaults are Förster's Crazyflie map (w = 0.04076521 PWM + 380.8359 rad/s, no voltage
term). The motor's lag is the Motors FMU's, downstream. See fmus/README.md.
"""

from rotorfmu_fmu_runtime import INPUT, OUTPUT, PARAMETER, TableSlave, integer, real, vector
from rotorfmu_fmu_runtime.slots import MAX_ROTORS
from rotorfmu_fmu_runtime.vehicle import hover_speed
from rotorfmu_models import checks
from rotorfmu_models.motors import PWM_FULL_SCALE, PWM_MAP_RANGE, duty_cycle, pwm_speed_command

# Förster's map of the Crazyflie 2.0 (no voltage term)
OMEGA_0 = 380.8359
K_PWM = 0.04076521 * PWM_FULL_SCALE
# the PWM that holds RotorPy's Crazyflie in hover on that map
HOVER_PWM = (hover_speed() - OMEGA_0) / K_PWM * PWM_FULL_SCALE
VBAT_MAX = 60.0  # V, above any pack a multirotor of up to 14 cells carries


def _coefficient(name, description, unit, start):
    low, high = PWM_MAP_RANGE[name]
    return real(name, PARAMETER, description, unit, start=start, min=low, max=high)


class PwmMotorMap(TableSlave):
    """The motors' PWM and battery voltage -> rotor speed commands (Förster's map, voltage-affine slope)."""

    description = (
        "PWM motor map (ESC): rotor speed commands omega_0 + u (k_pwm + k_pwm_volt vbat) from each motor's "
        "duty cycle u = pwm / 65535 and the battery voltage; 0 at pwm 0"
    )

    VARIABLES = [
        integer("num_rotors", PARAMETER, "number of motors used (slots 1..num_rotors)", start=4, min=3, max=MAX_ROTORS),
        _coefficient("omega_0", "rotor speed offset of the map", "rad/s", OMEGA_0),
        _coefficient("k_pwm", "rotor speed per duty cycle at 0 V", "rad/s", K_PWM),
        _coefficient("k_pwm_volt", "rotor speed per duty cycle and volt of battery", "rad/(s.V)", 0.0),
        *vector(
            real,
            "pwm",
            MAX_ROTORS,
            INPUT,
            "motor PWM, counts of 65535 (100 % duty)",
            "1",
            start=[HOVER_PWM] * 4 + [0.0] * (MAX_ROTORS - 4),
            min=0.0,
            max=PWM_FULL_SCALE,
        ),
        real("vbat", INPUT, "battery voltage", "V", start=4.0, min=0.0, max=VBAT_MAX),
        *vector(
            real,
            "cmd_motor_speeds",
            MAX_ROTORS,
            OUTPUT,
            "commanded rotor speed",
            "rad/s",
            depends=("pwm[{i}]", "vbat"),
        ),
    ]

    def prepare(self):
        self.n = self.value("num_rotors")
        self.coefficients = (self.value("omega_0"), self.value("k_pwm"), self.value("k_pwm_volt"))
        s = self.slots
        self.s_pwm = slice(s["pwm"].start, s["pwm"].start + self.n)
        self.s_commands = slice(s["cmd_motor_speeds"].start, s["cmd_motor_speeds"].start + self.n)
        variables = self.table().variables
        self.bounded_inputs = [(vr, variables[vr]) for vr in range(self.s_pwm.start, self.s_pwm.stop)]
        self.bounded_inputs.append((s["vbat"], variables[s["vbat"]]))

    def step(self, t, h):
        for vr, variable in self.bounded_inputs:
            if not variable.admits(self.values[vr]):
                raise checks.ParameterError(variable.name, self.values[vr], variable.bound_text())

    def update_outputs(self):
        vbat = self.value("vbat")
        self.values[self.s_commands] = [
            pwm_speed_command(duty_cycle(pwm), vbat, *self.coefficients) for pwm in self.values[self.s_pwm]
        ]
