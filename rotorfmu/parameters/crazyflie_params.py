"""Bitcraze Crazyflie 2.x, RotorPy 3.0.0's ``crazyflie_params``.

RotorPy's sources: Forster 2015 (system identification of the Crazyflie 2.0),
Bitcraze's thrust measurements, and Eschmann et al. 2024 (arXiv 2404.07837) for
tau_m = 0.072 s. Its attitude gains are RotorPy 3.0.0's (310 / 57), not GitHub main's.
"""

from ._geometry import quad_x_frame

quad_params = {
    "mass": 0.03,
    "Ixx": 1.43e-5,
    "Iyy": 1.43e-5,
    "Izz": 2.89e-5,
    **quad_x_frame(0.043),  # the Crazyflie 2.x frame: 43 mm arms
    "c_Dx": 0.0,
    "c_Dy": 0.0,
    "c_Dz": 0.0,
    "k_eta": 2.3e-08,
    "k_m": 7.8e-10,
    "k_d": 10.2506e-07,
    "k_z": 7.553e-07,
    "k_h": 0.0,
    "k_flap": 0.0,
    "tau_m": 0.072,
    "rotor_speed_min": 0,
    "rotor_speed_max": 2500,
    "motor_noise_std": 0.0,
    "k_w": 200,
    "k_v": 10,
    "kp_att": 310,
    "kd_att": 57.0,
}
