"""The successive-loop-closure autopilot of Beard & McLain, "Small Unmanned Aircraft" (2nd ed.), chapter 6.

Lateral: the course loop commands the roll angle, the roll loop the aileron; the
sideslip loop holds beta = 0 with the rudder, and the yaw damper (the book's, through a
washout filter s / (s + p_wo) of the yaw rate r, so it leaves a steady turn alone) damps
the dutch roll, which the sideslip loop alone would leave at zeta 0.06. Longitudinal: the altitude loop commands
the pitch angle, the pitch loop the elevator; the airspeed loop sets the throttle.
With the trim values (starred) as feed-forward::

    phi_c   = sat(kp_chi e_chi + ki_chi I_chi, roll_max)          e_chi = wrap(chi_c - chi)
    delta_a = sat(delta_a* + kp_phi (phi_c - phi) - kd_phi p, aileron_max)
    delta_r = sat(delta_r* - kp_beta beta - ki_beta I_beta + k_r (r - r_f), rudder_max)
    theta_c = sat(theta* + kp_h e_h + ki_h I_h, pitch_max)         e_h = sat(h_c - h, altitude_zone)
    delta_e = sat(delta_e* + kp_theta (theta_c - theta) - kd_theta q, elevator_max)
    delta_t = sat(delta_t* + kp_V e_V + ki_V I_V, [0, 1])           e_V = Va_c - Va

(6.7), (6.12), (6.14), (6.22), (6.26), (6.30) of the book; the altitude error is limited to
``altitude_zone`` as mavsim limits the altitude command. Each integrator I integrates its
error over a step (trapezoid-free: the error at the step's start times h) unless its loop's
output is saturated (anti-windup by conditional integration, the book's section 6.5); the
washout's low-passed yaw rate r_f follows r exactly for r held over the step:
r_f <- r + (r_f - r) exp(-p_wo h). The functions run on floats and on casadi symbols (the
native Autopilot).
"""

import math

from .scalar import clip, exp, floor_mod, where

#: The gains and limits, as :class:`rotorfmu.linear.aircraft.AutopilotGains` names them.
GAINS = (
    "roll_kp",
    "roll_kd",
    "course_kp",
    "course_ki",
    "sideslip_kp",
    "sideslip_ki",
    "yaw_damper_kr",
    "yaw_damper_p_wo",
    "pitch_kp",
    "pitch_kd",
    "altitude_kp",
    "altitude_ki",
    "airspeed_kp",
    "airspeed_ki",
    "elevator_trim",
    "aileron_trim",
    "rudder_trim",
    "throttle_trim",
    "theta_trim",
    "altitude_zone",
    "roll_max",
    "pitch_max",
    "elevator_max",
    "aileron_max",
    "rudder_max",
)

#: The autopilot's states, in order: four integrators and the washout's low-passed yaw rate.
INTEGRATORS = ("course", "sideslip", "altitude", "airspeed", "yaw_rate_lowpass")


def wrap(angle):
    """``angle`` in [-pi, pi)."""
    return floor_mod(angle + math.pi, 2.0 * math.pi) - math.pi


def _loops(g, measured, reference, integrators):
    """The loops' unsaturated outputs and their errors."""
    Va, h, chi, phi, theta, beta, p, q, r = measured
    Va_c, h_c, chi_c = reference
    i_chi, i_beta, i_h, i_V, r_f = integrators
    e_chi = wrap(chi_c - chi)
    e_h = clip(h_c - h, -g["altitude_zone"], g["altitude_zone"])
    e_V = Va_c - Va
    phi_c = g["course_kp"] * e_chi + g["course_ki"] * i_chi
    theta_c = g["theta_trim"] + g["altitude_kp"] * e_h + g["altitude_ki"] * i_h
    yaw_damper = g["yaw_damper_kr"] * (r - r_f)
    rudder = g["rudder_trim"] - g["sideslip_kp"] * beta - g["sideslip_ki"] * i_beta + yaw_damper
    throttle = g["throttle_trim"] + g["airspeed_kp"] * e_V + g["airspeed_ki"] * i_V
    return (phi_c, theta_c, rudder, throttle), (e_chi, beta, e_h, e_V)


def commands(g, measured, reference, integrators):
    """The surface and throttle commands and the inner loops' references.

    Parameters
    ----------
    g : dict
        The :data:`GAINS` by name.
    measured : tuple
        (Va m/s, altitude m, course chi rad, phi rad, theta rad, beta rad, p, q, r rad/s).
    reference : tuple
        (Va_c m/s, h_c m, chi_c rad).
    integrators : tuple
        The :data:`INTEGRATORS`' values.

    Returns
    -------
    tuple
        (elevator, aileron, rudder, throttle, phi_c, theta_c): rad, rad, rad, 1, rad, rad.
    """
    (phi_c, theta_c, rudder, throttle), _ = _loops(g, measured, reference, integrators)
    phi, theta, p, q = measured[3], measured[4], measured[6], measured[7]
    phi_c = clip(phi_c, -g["roll_max"], g["roll_max"])
    theta_c = clip(theta_c, -g["pitch_max"], g["pitch_max"])
    aileron = g["aileron_trim"] + g["roll_kp"] * (phi_c - phi) - g["roll_kd"] * p
    elevator = g["elevator_trim"] + g["pitch_kp"] * (theta_c - theta) - g["pitch_kd"] * q
    return (
        clip(elevator, -g["elevator_max"], g["elevator_max"]),
        clip(aileron, -g["aileron_max"], g["aileron_max"]),
        clip(rudder, -g["rudder_max"], g["rudder_max"]),
        clip(throttle, 0.0, 1.0),
        phi_c,
        theta_c,
    )


def integrate(g, measured, reference, integrators, h):
    """The states after a step of ``h`` s: each integrator its error times h, held while its loop saturates."""
    outputs, errors = _loops(g, measured, reference, integrators)
    r, r_f = measured[8], integrators[4]
    limits = ((-g["roll_max"], g["roll_max"]), (-g["rudder_max"], g["rudder_max"]))
    limits += ((-g["pitch_max"], g["pitch_max"]), (0.0, 1.0))
    # the order of INTEGRATORS: course -> phi_c, sideslip -> rudder, altitude -> theta_c, airspeed -> throttle
    order = (outputs[0], outputs[2], outputs[1], outputs[3])
    held = tuple(
        where(low < out, where(out < high, i + h * e, i), i)
        for i, e, out, (low, high) in zip(integrators, errors, order, limits)
    )
    return (*held, r + (r_f - r) * exp(-g["yaw_damper_p_wo"] * h))
