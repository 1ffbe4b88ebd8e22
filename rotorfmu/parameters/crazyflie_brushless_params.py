"""Bitcraze Crazyflie Brushless with propeller guards, RotorPy 3.0.0's ``crazyfliebrushless_params``.

RotorPy's sources: Grafe et al. 2026 (arXiv 2603.05944) and Folk's 2026 PhD thesis,
chapter 6 (drag). Its lower-level gains were picked by hand.
"""

from ._geometry import quad_x_frame

quad_params = {
    "mass": 0.044,
    "Ixx": 3.3e-5,
    "Iyy": 3.6e-5,
    "Izz": 5.9e-5,
    **quad_x_frame(0.043),  # the Crazyflie 2.x frame: 43 mm arms
    "c_Dx": 0.0,
    "c_Dy": 0.0,
    "c_Dz": 0.0,
    "k_eta": 4.052e-08,
    "k_m": 7.8e-10,
    "k_d": 5.09e-06,
    "k_z": 1.19e-05,
    "k_h": 1.11e-3,
    "k_flap": 0.0,
    "tau_m": 0.050,
    "rotor_speed_min": 0,
    "rotor_speed_max": 3100,
    "motor_noise_std": 0.0,
    "k_w": 5.27,
    "k_v": 10,
    "kp_att": 3264.54,
    "kd_att": 361.58,
}
