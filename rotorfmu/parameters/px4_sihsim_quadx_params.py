"""PX4's SIH quadrotor (quad X), RotorPy 3.0.0's ``px4_sihsim_quadx_params``.

PX4's SIH_* parameters: mass 1 kg, inertia diag(0.025, 0.025, 0.030) kg m^2, arms 0.17 m
along the diagonals in PX4's motor order, k_eta = SIH_T_MAX / w_max^2, k_m = SIH_Q_MAX /
w_max^2, tau_m = SIH_T_TAU, w_max 1000 rad/s. No rotor aerodynamics; parasitic drag 0.01.
No SE(3) attitude gains: SE3Control takes its defaults (310 / 57).
"""

import numpy as np

d = 0.17  # m, centre to rotor along each axis
quad_params = {
    "mass": 1.0,
    "Ixx": 0.025,
    "Iyy": 0.025,
    "Izz": 0.030,
    "Ixy": 0.0,
    "Ixz": 0.0,
    "Iyz": 0.0,
    "num_rotors": 4,
    "rotor_pos": {
        "r1": d * np.array([1.0, -1.0, 0.0]),
        "r2": d * np.array([-1.0, 1.0, 0.0]),
        "r3": d * np.array([1.0, 1.0, 0.0]),
        "r4": d * np.array([-1.0, -1.0, 0.0]),
    },
    "rotor_directions": np.array([-1, -1, 1, 1]),
    "rI": np.array([0.0, 0.0, 0.0]),
    "c_Dx": 1e-2,
    "c_Dy": 1e-2,
    "c_Dz": 1e-2,
    "k_eta": 5e-6,
    "k_m": 1e-7,
    "k_d": 0.0,
    "k_z": 0.0,
    "k_h": 0.0,
    "k_flap": 0.0,
    "tau_m": 0.05,
    "rotor_speed_min": 0.0,
    "rotor_speed_max": 1000.0,
    "motor_noise_std": 0.0,
}
