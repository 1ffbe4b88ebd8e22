"""The native Mocap: :mod:`rotorfmu.models.mocap` on the twin's symbols.

``Mocap_outputs(v, noise, spikes)``: the measured state from the inputs, one sample's
twelve N(0, 1) draws and the velocity and rate spikes. The equations' attitude
perturbation branches on floats (a small-angle guard, qw >= 0); here the same two
choices are casadi ``if_else`` around the equations' own quaternion product.
"""

import casadi as ca

from ...models.imu import white_noise_sigma
from ...models.mocap import quaternion_multiply
from ..symbolic import block, function

IDENTIFIER = "Mocap"
MODEL_FILE = "mocap_model.c"
DENSITIES = ("pos_noise_density", "vel_noise_density", "att_noise_density", "rate_noise_density")


def perturb_attitude(q, phi):
    """``models.mocap.perturb_attitude`` for a drawn rotation vector phi, branches as if_else."""
    angle = ca.sqrt(phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2])
    small = angle < 1e-12
    s = ca.sin(0.5 * angle) / angle
    dq = [ca.if_else(small, 0.5 * phi[i], s * phi[i]) for i in range(3)] + [ca.if_else(small, 1.0, ca.cos(0.5 * angle))]
    result = quaternion_multiply(q, dq)
    return [ca.if_else(result[3] >= 0, c, -c) for c in result]


def _outputs(V, noise, spikes):
    rate = V("sampling_rate")
    s_x, s_v, s_att, s_w = ([white_noise_sigma(d, rate) for d in V(name)] for name in DENSITIES)
    x, v, q, w = V("x"), V("v"), V("q"), V("w")
    n = [noise[i] for i in range(12)]
    x_m = [a + s * e for a, s, e in zip(x, s_x, n[0:3])]
    v_m = [a + s * e + spikes[i] for i, (a, s, e) in enumerate(zip(v, s_v, n[3:6]))]
    q_m = perturb_attitude(q, [s * e for s, e in zip(s_att, n[6:9])])
    w_m = [a + s * e + spikes[3 + i] for i, (a, s, e) in enumerate(zip(w, s_w, n[9:12]))]
    return block(V, {"x_measured": x_m, "v_measured": v_m, "q_measured": q_m, "w_measured": w_m})


def functions(V):
    noise, spikes = ca.SX.sym("noise", 12), ca.SX.sym("spikes", 6)
    _, expressions = _outputs(V, noise, spikes)
    return [function("Mocap_outputs", [V.symbol, noise, spikes], [expressions], ["v", "noise", "spikes"], ["outputs"])]


def constants(V):
    first, expressions = _outputs(V, ca.SX.sym("noise", 12), ca.SX.sym("spikes", 6))
    return {"RF_OUTPUT_FIRST": first, "RF_OUTPUT_COUNT": len(expressions)}
