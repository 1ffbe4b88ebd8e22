"""The native Motors: the exact first-order step and the rotor acceleration of :mod:`rotorfmu.models.motors`.

Both functions cover all MAX_ROTORS slots; the model file writes the active ones. The
step takes the noise draws as an input (zero without noise: ``w + 0.0`` is ``w``), so
the C generator draws them and the equations stay the models'.
"""

import casadi as ca

from ...fmu_runtime.slots import MAX_ROTORS
from ...models.motors import clipped_command, motor_derivative, motor_step
from ...models.scalar import clip
from ..symbolic import function

IDENTIFIER = "Motors"
MODEL_FILE = "motors_model.c"
STATE_VARIABLES = ()


def functions(V):
    """``Motors_step(v, noise) -> rotor_speeds`` and ``Motors_outputs(v) -> rotor_speeds_dot``."""
    low, high, tau_m = V("rotor_speed_min"), V("rotor_speed_max"), V("tau_m")
    h = ca.SX.sym("h")
    noise = ca.SX.sym("noise", MAX_ROTORS)
    speeds, commands = V("rotor_speeds"), V("cmd_motor_speeds")
    stepped = [
        clip(motor_step(w, clipped_command(c, low, high), tau_m, h) + noise[i], low, high)
        for i, (w, c) in enumerate(zip(speeds, commands))
    ]
    derivatives = [motor_derivative(w, clipped_command(c, low, high), tau_m) for w, c in zip(speeds, commands)]
    return [
        function("Motors_step", [V.symbol, h, noise], [stepped], ["v", "h", "noise"], ["rotor_speeds"]),
        function("Motors_outputs", [V.symbol], [derivatives], ["v"], ["rotor_speeds_dot"]),
    ]
