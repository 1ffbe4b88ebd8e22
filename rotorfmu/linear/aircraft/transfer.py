"""The book's transfer-function coefficients of chapter 5 at a trim.

Beard & McLain (5.26)-(5.29), (5.36)-(5.38) and (5.44), with q_bar = 1/2 rho Va*^2:

    phi / delta_a        = a_phi2 / (s (s + a_phi1))
    a_phi1 = -q_bar S b C_p_p b / (2 Va*),        a_phi2 = q_bar S b C_p_delta_a
    theta / delta_e      = a_theta3 / (s^2 + a_theta1 s + a_theta2)
    a_theta1 = -q_bar c S C_m_q c / (2 Jy Va*),   a_theta2 = -q_bar c S C_m_alpha / Jy,
    a_theta3 = q_bar c S C_m_delta_e / Jy
    Va / (delta_t, theta) = (a_V2 delta_t - a_V3 theta) / (s + a_V1)
    a_V1 = rho Va* S (C_D_0 + C_D_alpha alpha* + C_D_delta_e delta_e*) / m - dT_p/dVa / m,
    a_V2 = dT_p/d(delta_t) / m,                  a_V3 = g cos(theta* - alpha*)
    beta / delta_r       = a_beta2 / (s + a_beta1)
    a_beta1 = -rho Va* S C_Y_beta / (2 m),       a_beta2 = rho Va* S C_Y_delta_r / (2 m)

a_V1 uses the linear drag polar C_D_0 + C_D_alpha alpha of the book's (5.36), as mavsim
does; the derivatives of the propeller's thrust are casadi's, exact.
"""

import math

import casadi as ca

from ...models import fixed_wing
from .trim import aircraft


def transfer_coefficients(vehicle, op):
    """The coefficients a_phi1, a_phi2, a_theta1..3, a_V1..3, a_beta1, a_beta2 at ``op`` (a dict)."""
    p, _ = aircraft(vehicle)
    Va, alpha, theta = op.Va, op.alpha, op.theta
    elevator, throttle = op.elevator, op.throttle
    q_bar = 0.5 * p.rho * Va * Va
    C_p_p, C_p_delta_a = p.C_p[2], p.C_p[4]
    va, dt = ca.SX.sym("Va"), ca.SX.sym("delta_t")
    thrust = fixed_wing.propeller(p, va, dt)[0]
    derivative = ca.Function("dT", [va, dt], [ca.jacobian(thrust, va), ca.jacobian(thrust, dt)])
    dT_dVa, dT_ddt = (float(x) for x in derivative(Va, throttle))
    return {
        "a_phi1": -q_bar * p.S_wing * p.b * C_p_p * p.b / (2.0 * Va),
        "a_phi2": q_bar * p.S_wing * p.b * C_p_delta_a,
        "a_theta1": -q_bar * p.c * p.S_wing * p.C_m_q * p.c / (2.0 * p.Jy * Va),
        "a_theta2": -q_bar * p.c * p.S_wing * p.C_m_alpha / p.Jy,
        "a_theta3": q_bar * p.c * p.S_wing * p.C_m_delta_e / p.Jy,
        "a_V1": p.rho * Va * p.S_wing * (p.C_D_0 + p.C_D_alpha * alpha + p.C_D_delta_e * elevator) / p.mass
        - dT_dVa / p.mass,
        "a_V2": dT_ddt / p.mass,
        "a_V3": p.gravity * math.cos(theta - alpha),
        "a_beta1": -p.rho * Va * p.S_wing * p.C_Y_beta / (2.0 * p.mass),
        "a_beta2": p.rho * Va * p.S_wing * p.C_Y_delta_r / (2.0 * p.mass),
    }
