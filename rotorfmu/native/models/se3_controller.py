"""The native SE3Controller: :func:`rotorfmu.models.se3_control.se3_command` on the twin's symbols.

One function per rotor count (the allocation's shape), returning the whole output
block (``cmd_motor_speeds`` .. ``cmd_acc``) with unused rotor slots at 0.
"""

from ...fmu_runtime.slots import MAX_ROTORS
from ...models.se3_control import ControllerParams, SE3Gains, se3_command
from ..symbolic import block, function
from .vehicle import allocation, inertia

IDENTIFIER = "SE3Controller"
MODEL_FILE = "se3_controller_model.c"
ROTOR_COUNTS = range(3, MAX_ROTORS + 1)


def command(V, n):
    p = object.__new__(ControllerParams)
    p.mass, p.inertia, p.k_eta, p.gravity = V("mass"), inertia(V), V("k_eta"), V("g")
    p.allocation = allocation(V, n)
    p.num_rotors = n
    gains = object.__new__(SE3Gains)
    gains.kp_pos, gains.kd_pos = tuple(V("kp_pos")), tuple(V("kd_pos"))
    gains.kp_att, gains.kd_att = V("kp_att"), V("kd_att")
    gains.kp_vel = tuple(0.1 * k for k in gains.kp_pos)
    flat = {name: V(f"flat_{name}") for name in ("x", "x_dot", "x_ddot", "yaw", "yaw_dot")}
    cmd = se3_command(p, gains, V("x"), V("v"), V("q"), V("w"), flat)
    return block(
        V,
        {
            name: list(getattr(cmd, name)) if isinstance(getattr(cmd, name), tuple) else getattr(cmd, name)
            for name in cmd._fields
        },
    )


def functions(V):
    out = []
    for n in ROTOR_COUNTS:
        first, expressions = command(V, n)
        out.append(function(f"SE3Controller_outputs_{n}", [V.symbol], [expressions], ["v"], ["outputs"]))
    return out


def constants(V):
    """The output block's first value reference and length, for the model file."""
    first, expressions = command(V, 4)
    return {"RF_OUTPUT_FIRST": first, "RF_OUTPUT_COUNT": len(expressions)}
