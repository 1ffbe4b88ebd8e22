"""The native ControlAbstraction: :func:`rotorfmu.models.control_abstractions.cmd_motor_speeds` on symbols.

One function per rotor count; all seven abstractions are evaluated and
``control_abstraction`` picks one at run time (casadi ``if_else``, which selects a
value and does not mix them).
"""

import casadi as ca

from ...fmu_runtime.slots import MAX_ROTORS
from ...models.control_abstractions import MODES, VehicleControlParams, cmd_motor_speeds
from ..symbolic import function
from .vehicle import allocation, inertia

IDENTIFIER = "ControlAbstraction"
MODEL_FILE = "control_abstraction_model.c"
ROTOR_COUNTS = range(3, MAX_ROTORS + 1)
COMMANDS = ("cmd_motor_speeds", "cmd_motor_thrusts", "cmd_thrust", "cmd_moment", "cmd_q", "cmd_w", "cmd_v", "cmd_acc")


def speeds(V, n):
    p = object.__new__(VehicleControlParams)
    p.mass, p.inertia, p.k_eta, p.gravity = V("mass"), inertia(V), V("k_eta"), V("g")
    p.allocation = allocation(V, n)
    p.num_rotors = n
    p.k_w, p.k_v, p.kp_att, p.kd_att = V("k_w"), V("k_v"), V("kp_att"), V("kd_att")
    control = {name: V(name) for name in COMMANDS}
    for name in ("cmd_motor_speeds", "cmd_motor_thrusts"):
        control[name] = control[name][:n]
    by_mode = [cmd_motor_speeds(mode, p, V("v"), V("q"), V("w"), control) for mode in MODES]
    mode = V("control_abstraction")
    chosen = list(by_mode[-1])
    for k in range(len(MODES) - 2, -1, -1):
        chosen = [ca.if_else(mode == k, a, b) for a, b in zip(by_mode[k], chosen)]
    return chosen + [0.0] * (MAX_ROTORS - n)


def functions(V):
    return [
        function(f"ControlAbstraction_outputs_{n}", [V.symbol], [speeds(V, n)], ["v"], ["motor_speeds_command"])
        for n in ROTOR_COUNTS
    ]
