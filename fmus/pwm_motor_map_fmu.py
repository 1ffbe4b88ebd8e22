"""PwmMotorMap FMU: the motors' PWM and the battery voltage -> the rotor speed commands.

Per active rotor i the speed a brushed motor settles to at the duty cycle u_i =
pwm[i] / 65535 (``rotorfmu_models.motors.pwm_speed_command``):

    cmd_motor_speeds[i] = 0                                        if pwm[i] = 0
                          omega_0 + u_i (k_pwm + k_pwm_volt vbat)   else

a feedthrough of pwm[i] and vbat; unused slots stay at 0. With ``pwm_delay`` > 0 the
map reads the drive (PWM and voltage) through a sampled delay line: at a communication
point it takes the inputs latched at the doStep m = round(pwm_delay / h) steps before
(h the FMU's step; before the first of those, the inputs of the first step: the drive
before the start is taken as held). The inputs are checked against their declared
bounds at every doStep (a value beyond them fails the step, naming the bound). The
map's coefficients and the delay are what ``rotorfmu calibrate`` fits; the defaults are
Förster's Crazyflie map (w = 0.04076521 PWM + 380.8359 rad/s, no voltage term) and no
delay. The motor's lag is the Motors FMU's, downstream. See fmus/README.md.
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
DELAY_MAX = 0.1  # s
LINE = 128  # the delay line's length, steps (the native twin's buffer)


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
        real(
            "pwm_delay",
            PARAMETER,
            f"transport delay of the PWM and the voltage, sampled: round(pwm_delay / h) steps, at most {LINE}",
            "s",
            start=0.0,
            min=0.0,
            max=DELAY_MAX,
        ),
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
        self.delay = self.value("pwm_delay")
        self.coefficients = (self.value("omega_0"), self.value("k_pwm"), self.value("k_pwm_volt"))
        s = self.slots
        self.s_pwm = slice(s["pwm"].start, s["pwm"].start + self.n)
        self.s_commands = slice(s["cmd_motor_speeds"].start, s["cmd_motor_speeds"].start + self.n)
        variables = self.table().variables
        self.bounded_inputs = [(vr, variables[vr]) for vr in range(self.s_pwm.start, self.s_pwm.stop)]
        self.bounded_inputs.append((s["vbat"], variables[s["vbat"]]))
        self.s_vbat = s["vbat"]

    def start(self):
        self.line = []  # the drive (pwm[1..n], vbat) latched at each doStep, the latest last
        self.lag = 0  # steps of delay, round(pwm_delay / h) of the latest doStep

    def drive(self):
        """The drive the map reads at this point: the inputs, or those ``lag`` steps before."""
        if self.lag == 0 or not self.line:
            return (*self.values[self.s_pwm], self.values[self.s_vbat])
        return self.line[-self.lag] if len(self.line) >= self.lag else self.line[0]

    def step(self, t, h):
        for vr, variable in self.bounded_inputs:
            if not variable.admits(self.values[vr]):
                raise checks.ParameterError(variable.name, self.values[vr], variable.bound_text())
        lag = round(self.delay / h)
        if lag > LINE:
            raise checks.ParameterError("pwm_delay", self.delay, f"round(pwm_delay / h) <= {LINE} (h = {h!r} s)")
        self.lag = lag
        if lag:
            self.line = [*self.line[-(LINE - 1) :], (*self.values[self.s_pwm], self.values[self.s_vbat])]

    def update_outputs(self):
        *pwms, vbat = self.drive()
        self.values[self.s_commands] = [pwm_speed_command(duty_cycle(pwm), vbat, *self.coefficients) for pwm in pwms]

    def internal_state(self):
        return {"line": [list(d) for d in self.line], "lag": self.lag}

    def restore_internal_state(self, data):
        self.line, self.lag = [tuple(d) for d in data["line"]], data["lag"]
