"""The native PwmMotorMap: :func:`rotorfmu.models.motors.pwm_speed_command` on the twin's symbols.

One function per rotor count: the active slots' speed commands from their PWM and the
battery voltage, the unused slots 0.
"""

from ...fmu_runtime.slots import MAX_ROTORS
from ...models.motors import duty_cycle, pwm_speed_command
from ..symbolic import function

IDENTIFIER = "PwmMotorMap"
MODEL_FILE = "pwm_motor_map_model.c"
ROTOR_COUNTS = range(3, MAX_ROTORS + 1)


def commands(V, n):
    """The rotor speed commands of ``n`` active rotors, then zeros to MAX_ROTORS."""
    coefficients = V("omega_0"), V("k_pwm"), V("k_pwm_volt")
    active = [pwm_speed_command(duty_cycle(pwm), V("vbat"), *coefficients) for pwm in V("pwm")[:n]]
    return active + [0.0] * (MAX_ROTORS - n)


def functions(V):
    return [
        function(f"PwmMotorMap_outputs_{n}", [V.symbol], [commands(V, n)], ["v"], ["cmd_motor_speeds"])
        for n in ROTOR_COUNTS
    ]
