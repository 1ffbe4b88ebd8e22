"""The native PwmMotorMap: :func:`rotorfmu.models.motors.pwm_speed_command` on the twin's symbols.

One function per rotor count, ``PwmMotorMap_outputs_<n>(v, drive)``: the active slots'
speed commands from a drive (pwm[1..8], vbat), the unused slots 0. The model file passes
the inputs, or the drive its delay line latched ``round(pwm_delay / h)`` steps before.
"""

import casadi as ca

from ...fmu_runtime.slots import MAX_ROTORS
from ...models.motors import duty_cycle, pwm_speed_command
from ..symbolic import function

IDENTIFIER = "PwmMotorMap"
MODEL_FILE = "pwm_motor_map_model.c"
ROTOR_COUNTS = range(3, MAX_ROTORS + 1)


def commands(V, drive, n):
    """The rotor speed commands of ``n`` active rotors driven by ``drive``, then zeros to MAX_ROTORS."""
    coefficients = V("omega_0"), V("k_pwm"), V("k_pwm_volt")
    vbat = drive[MAX_ROTORS]
    active = [pwm_speed_command(duty_cycle(drive[i]), vbat, *coefficients) for i in range(n)]
    return active + [0.0] * (MAX_ROTORS - n)


def functions(V):
    drive = ca.SX.sym("drive", MAX_ROTORS + 1)
    return [
        function(
            f"PwmMotorMap_outputs_{n}", [V.symbol, drive], [commands(V, drive, n)], ["v", "drive"], ["cmd_motor_speeds"]
        )
        for n in ROTOR_COUNTS
    ]
