"""The native IMU: :mod:`rotorfmu.models.imu` on the twin's symbols.

``IMU_outputs(v, bias, noise)`` is the output block (accel, gyro, accel_true,
gyro_true) from the inputs, the biases and the sample's six N(0, 1) draws;
``IMU_walk(v, bias, draws)`` is one sample period of both bias walks. The model file
keeps the sample clock, the biases and the draws (its hidden state).
"""

import casadi as ca

from ...models.imu import angular_rate, bias_walk, noisy, specific_force, white_noise_sigma
from ..symbolic import block, function

IDENTIFIER = "IMU"
MODEL_FILE = "imu_model.c"


def _rotation(V):
    flat = V("R_BS")
    return [flat[0:3], flat[3:6], flat[6:9]]


def _outputs(V, bias, noise):
    rate = V("sampling_rate")
    R_BS = _rotation(V)
    a_true = specific_force(V("q"), V("w"), V("v_dot"), V("w_dot"), tuple(V("p_BS")), R_BS, tuple(V("gravity")))
    g_true = angular_rate(V("w"), R_BS)
    sigma_a = [white_noise_sigma(d, rate) for d in V("accel_noise_density")]
    sigma_g = [white_noise_sigma(d, rate) for d in V("gyro_noise_density")]
    n = iter([noise[i] for i in range(6)]).__next__
    accel = noisy(a_true, [bias[i] for i in range(3)], sigma_a, n)
    gyro = noisy(g_true, [bias[i] for i in range(3, 6)], sigma_g, n)
    return block(V, {"accel": list(accel), "gyro": list(gyro), "accel_true": list(a_true), "gyro_true": list(g_true)})


def functions(V):
    bias, noise = ca.SX.sym("bias", 6), ca.SX.sym("noise", 6)
    _, expressions = _outputs(V, bias, noise)
    rate = V("sampling_rate")
    draws = iter([noise[i] for i in range(6)]).__next__
    walked = list(bias_walk([bias[i] for i in range(3)], V("accel_random_walk"), rate, draws)) + list(
        bias_walk([bias[i] for i in range(3, 6)], V("gyro_random_walk"), rate, draws)
    )
    return [
        function("IMU_outputs", [V.symbol, bias, noise], [expressions], ["v", "bias", "noise"], ["outputs"]),
        function("IMU_walk", [V.symbol, bias, noise], [walked], ["v", "bias", "draws"], ["bias1"]),
    ]


def constants(V):
    first, expressions = _outputs(V, ca.SX.sym("bias", 6), ca.SX.sym("noise", 6))
    return {"RF_OUTPUT_FIRST": first, "RF_OUTPUT_COUNT": len(expressions)}
