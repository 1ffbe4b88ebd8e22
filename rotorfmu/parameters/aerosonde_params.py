"""The Aerosonde small UAV of Beard & McLain, "Small Unmanned Aircraft: Theory and Practice" (2nd ed.).

Source: the book's Appendix E (Aerosonde parameters) as carried by its companion
simulator mavsim, ``mavsim_python/parameters/aerosonde_parameters.py`` of
github.com/randybeard/mavsim_public (commit 5a55fc6f); the propeller and motor after
McLain's addendum to chapter 4 (a 20-inch propeller, a 145 rpm/V motor on a 12-cell
battery) with the polynomial fits C_T(J), C_Q(J) of the same file. Angles are in rad,
everything else SI. The control-surface limits (+-45 deg) are those of the book's
chapter-6 autopilot (mavsim's ``delta_*_max``); the throttle is in [0, 1].

Keys: those of :data:`rotorfmu.models.fixed_wing.PARAMETERS`, plus the limits.
"""

import math

_KV_RPM_PER_VOLT = 145.0
_KV = 60.0 / (2.0 * math.pi * _KV_RPM_PER_VOLT)  # back-emf constant, V s/rad

aircraft_params = {
    # physical
    "mass": 11.0,
    "Jx": 0.8244,
    "Jy": 1.135,
    "Jz": 1.759,
    "Jxz": 0.1204,
    "S_wing": 0.55,
    "b": 2.8956,
    "c": 0.18994,
    "S_prop": 0.2027,
    "rho": 1.2682,
    "e": 0.9,
    "gravity": 9.81,
    # longitudinal
    "C_L_0": 0.23,
    "C_D_0": 0.043,
    "C_m_0": 0.0135,
    "C_L_alpha": 5.61,
    "C_D_alpha": 0.03,
    "C_m_alpha": -2.74,
    "C_L_q": 7.95,
    "C_D_q": 0.0,
    "C_m_q": -38.21,
    "C_L_delta_e": 0.13,
    "C_D_delta_e": 0.0135,
    "C_m_delta_e": -0.99,
    "M": 50.0,
    "alpha0": 0.47,
    "epsilon": 0.16,
    "C_D_p": 0.0,
    # lateral
    "C_Y_0": 0.0,
    "C_ell_0": 0.0,
    "C_n_0": 0.0,
    "C_Y_beta": -0.98,
    "C_ell_beta": -0.13,
    "C_n_beta": 0.073,
    "C_Y_p": 0.0,
    "C_ell_p": -0.51,
    "C_n_p": 0.069,
    "C_Y_r": 0.0,
    "C_ell_r": 0.25,
    "C_n_r": -0.095,
    "C_Y_delta_a": 0.075,
    "C_ell_delta_a": 0.17,
    "C_n_delta_a": -0.011,
    "C_Y_delta_r": 0.19,
    "C_ell_delta_r": 0.0024,
    "C_n_delta_r": -0.069,
    # propeller and motor
    "D_prop": 20 * 0.0254,
    "KV": _KV,
    "KQ": _KV,
    "R_motor": 0.042,
    "i0": 1.5,
    "V_max": 3.7 * 12,
    "C_Q0": 0.005230,
    "C_Q1": 0.004970,
    "C_Q2": -0.01664,
    "C_T0": 0.09357,
    "C_T1": -0.06044,
    "C_T2": -0.1079,
    # limits of the inputs (rad, rad, rad, 1)
    "elevator_max": math.radians(45.0),
    "aileron_max": math.radians(45.0),
    "rudder_max": math.radians(45.0),
    "throttle_min": 0.0,
    "throttle_max": 1.0,
    # the book's chapter-6 autopilot's command limits (rad)
    "roll_max": math.radians(45.0),
    "pitch_max": math.radians(30.0),
}
