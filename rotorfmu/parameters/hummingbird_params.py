"""AscTec Hummingbird, RotorPy 3.0.0's ``hummingbird_params``.

RotorPy's sources: a UNM thesis (digitalrepository.unm.edu, ece_etds 1189) and
IEEE 7991501; k_d and k_z were reduced tenfold there.
"""

import numpy as np

from ._geometry import quad_x

quad_params = {
    "mass": 0.500,
    "Ixx": 3.65e-3,
    "Iyy": 3.68e-3,
    "Izz": 7.03e-3,
    "Ixy": 0.0,
    "Iyz": 0.0,
    "Ixz": 0.0,
    "num_rotors": 4,
    "rotor_radius": 0.10,
    "rotor_pos": quad_x(0.17),
    "rotor_directions": np.array([1, -1, 1, -1]),
    "rI": np.array([0, 0, 0]),
    "c_Dx": 0.5e-2,
    "c_Dy": 0.5e-2,
    "c_Dz": 1e-2,
    "k_eta": 5.57e-06,
    "k_m": 1.36e-07,
    "k_d": 1.19e-04,
    "k_z": 2.32e-04,
    "k_h": 3.39e-3,
    "k_flap": 0.0,
    "tau_m": 0.005,
    "rotor_speed_min": 0,
    "rotor_speed_max": 1500,
    "motor_noise_std": 0.0,
    "k_w": 1,
    "k_v": 10,
    "kp_att": 544,
    "kd_att": 46.64,
}
