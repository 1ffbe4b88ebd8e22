"""A fixed-wing aircraft after Beard & McLain, "Small Unmanned Aircraft" (2nd ed.), chapters 3-4.

Frames as the book: the inertial frame is north-east-down (NED), the body frame x
forward, y right, z down. The state is

    p = (pn, pe, pd)   position, NED                      m
    v = (u, v, w)      velocity of the body, body frame    m/s
    attitude           a quaternion q = (qx, qy, qz, qw) body to NED (scalar last, as
                       :mod:`.rotation`), or the ZYX Euler angles (phi, theta, psi)
    w = (p, q, r)      body rates                          rad/s

and the inputs are the control surfaces delta = (elevator, aileron, rudder) in rad and
the throttle delta_t in [0, 1].

Wind (chapter 2): the steady wind w_s (NED) and a gust w_g (body) enter through the
airspeed only, (2.6)-(2.9):

    (u_r, v_r, w_r) = v - (R^T w_s + w_g)
    Va = |(u_r, v_r, w_r)|,   alpha = atan2(w_r, u_r),   beta = asin(v_r / Va)

Forces and moments (chapter 4), with the dynamic pressure q_bar = 1/2 rho Va^2:

    gravity         f_g = m g R^T e3                                               (4.2)
    blending        sigma(a) = (1 + e^(-M(a-a0)) + e^(M(a+a0)))
                               / ((1 + e^(-M(a-a0))) (1 + e^(M(a+a0))))            (4.10)
    lift            C_L(a) = (1-sigma)(C_L0 + C_La a) + sigma 2 sgn(a) sin^2 a cos a   (4.9)
    drag            C_D(a) = C_Dp + (C_L0 + C_La a)^2 / (pi e AR)                  (4.11)
    F_lift = q_bar S (C_L(a) + C_Lq c q / (2 Va) + C_Lde de)
    F_drag = q_bar S (C_D(a) + C_Dq c q / (2 Va) + C_Dde de)                   (4.6)-(4.7)
    (f_x, f_z) = R(a) (-F_drag, -F_lift)                                            (4.19)
    f_y = q_bar S (C_Y0 + C_Yb b + C_Yp b p / (2 Va) + C_Yr b r / (2 Va) + C_Yda da + C_Ydr dr)
    l, n = q_bar S b (C_l0 + ...), (C_n0 + ...)  as f_y                       (4.14)-(4.16)
    m    = q_bar S c (C_m0 + C_ma a + C_mq c q / (2 Va) + C_mde de)                  (4.5)

Propeller and motor (section 4.3, McLain's addendum): the motor's input voltage
V_in = V_max delta_t; its speed Omega the positive root of

    rho D^5 C_Q0 / (2 pi)^2 Omega^2 + (rho D^4 C_Q1 Va / (2 pi) + K_Q^2 / R) Omega
        + rho D^3 C_Q2 Va^2 - K_Q V_in / R + K_Q i0 = 0                          (4.21)

and with the advance ratio J = 2 pi Va / (Omega D), C_T(J) = C_T2 J^2 + C_T1 J + C_T0 and
C_Q(J) likewise, the thrust T_p = rho (Omega / 2 pi)^2 D^4 C_T along body x and the
torque Q_p = rho (Omega / 2 pi)^2 D^5 C_Q, which rolls the aircraft by -Q_p (4.17)-(4.18).

Motion (chapter 3), the inertia with the cross product Jxz and the book's Gamma_1..8:

    dp/dt = R v                                                                     (3.14)
    dv/dt = (r v - q w, p w - r u, q u - p v) + f / m                               (3.15)
    d(phi, theta, psi)/dt = E(phi, theta) w     or  dq/dt = 1/2 G(q)^T w             (3.16)
    dp/dt = G1 p q - G2 q r + G3 l + G4 n
    dq/dt = G5 p r - G6 (p^2 - r^2) + m / Jy
    dr/dt = G7 p q - G1 q r + G4 l + G8 n                                           (3.17)
"""

import math

from . import vec3
from .rotation import quaternion_derivative, rotation_matrix
from .scalar import atan2, cos, exp, sin, sqrt, where

GRAVITY = 9.81

#: The parameter names of one aircraft, in the order of :class:`FixedWingParams`.
PARAMETERS = (
    # mass and inertia (kg, kg m^2)
    "mass",
    "Jx",
    "Jy",
    "Jz",
    "Jxz",
    # wing geometry (m^2, m, m), air density (kg/m^3), Oswald efficiency, gravity (m/s^2)
    "S_wing",
    "b",
    "c",
    "rho",
    "e",
    "gravity",
    # longitudinal coefficients
    "C_L_0",
    "C_D_0",
    "C_m_0",
    "C_L_alpha",
    "C_D_alpha",
    "C_m_alpha",
    "C_L_q",
    "C_D_q",
    "C_m_q",
    "C_L_delta_e",
    "C_D_delta_e",
    "C_m_delta_e",
    "M",
    "alpha0",
    "epsilon",
    "C_D_p",
    # lateral coefficients
    "C_Y_0",
    "C_ell_0",
    "C_n_0",
    "C_Y_beta",
    "C_ell_beta",
    "C_n_beta",
    "C_Y_p",
    "C_ell_p",
    "C_n_p",
    "C_Y_r",
    "C_ell_r",
    "C_n_r",
    "C_Y_delta_a",
    "C_ell_delta_a",
    "C_n_delta_a",
    "C_Y_delta_r",
    "C_ell_delta_r",
    "C_n_delta_r",
    # propeller (m) and motor (V s/rad, N m/A, ohm, A, V)
    "D_prop",
    "KV",
    "KQ",
    "R_motor",
    "i0",
    "V_max",
    "C_Q0",
    "C_Q1",
    "C_Q2",
    "C_T0",
    "C_T1",
    "C_T2",
)


class FixedWingParams:
    """The constants of one aircraft (SI units, angles in rad), with the book's derived Gammas.

    Build it from a dict holding every name of :data:`PARAMETERS` (such as
    :data:`rotorfmu.parameters.aerosonde`) with :meth:`from_dict`.
    """

    def __init__(self, **values):
        missing = [name for name in PARAMETERS if name not in values]
        if missing:
            raise KeyError(f"missing aircraft parameters: {', '.join(missing)}")
        for name in PARAMETERS:
            setattr(self, name, float(values[name]))
        self.derive()

    def derive(self):
        """Set the aspect ratio AR = b^2 / S and the book's Gamma_1..8 (3.13) from the attributes.

        They may be casadi symbols (the native FMU sets them so, then calls this).
        """
        self.AR = self.b * self.b / self.S_wing
        jx, jy, jz, jxz = self.Jx, self.Jy, self.Jz, self.Jxz
        gamma = jx * jz - jxz * jxz
        self.Gamma = (
            jxz * (jx - jy + jz) / gamma,
            (jz * (jz - jy) + jxz * jxz) / gamma,
            jz / gamma,
            jxz / gamma,
            (jz - jx) / jy,
            jxz / jy,
            ((jx - jy) * jx + jxz * jxz) / gamma,
            jx / gamma,
        )

    @classmethod
    def from_dict(cls, params):
        """The aircraft of a parameter dict (extra keys are ignored)."""
        return cls(**{name: params[name] for name in PARAMETERS})

    def as_dict(self):
        """``{name: value}`` over :data:`PARAMETERS`."""
        return {name: getattr(self, name) for name in PARAMETERS}

    @property
    def C_p(self):
        """Roll-rate coefficients (C_p_0, C_p_beta, C_p_p, C_p_r, C_p_delta_a, C_p_delta_r), book (3.17)."""
        g3, g4 = self.Gamma[2], self.Gamma[3]
        return tuple(g3 * lc + g4 * nc for lc, nc in zip(self._ell(), self._n()))

    @property
    def C_r(self):
        """Yaw-rate coefficients (C_r_0, ..., C_r_delta_r), book (3.17)."""
        g4, g8 = self.Gamma[3], self.Gamma[7]
        return tuple(g4 * lc + g8 * nc for lc, nc in zip(self._ell(), self._n()))

    def _ell(self):
        return (self.C_ell_0, self.C_ell_beta, self.C_ell_p, self.C_ell_r, self.C_ell_delta_a, self.C_ell_delta_r)

    def _n(self):
        return (self.C_n_0, self.C_n_beta, self.C_n_p, self.C_n_r, self.C_n_delta_a, self.C_n_delta_r)


# --- chapter 2: the wind triangle ----------------------------------------------------


def air_data(velocity, R, wind=(0.0, 0.0, 0.0), gust=(0.0, 0.0, 0.0)):
    """Airspeed Va, angle of attack alpha and sideslip beta, book (2.6)-(2.9).

    Parameters
    ----------
    velocity : tuple
        (u, v, w), the body's velocity in the body frame, m/s.
    R : tuple
        Rotation body -> NED (3x3 rows).
    wind : tuple
        Steady wind, NED, m/s.
    gust : tuple
        Gust, body frame, m/s.
    """
    wind_body = vec3.add(vec3.transpose_matvec(R, wind), gust)
    ur, vr, wr = vec3.sub(velocity, wind_body)
    Va = sqrt(ur * ur + vr * vr + wr * wr)
    alpha = atan2(wr, ur)
    beta = atan2(vr, sqrt(ur * ur + wr * wr))  # = asin(vr / Va)
    return Va, alpha, beta


# --- chapter 4: forces and moments ---------------------------------------------------


def blending(p, alpha):
    """sigma(alpha), the blend from the linear lift to the flat plate's, book (4.10)."""
    minus = exp(-p.M * (alpha - p.alpha0))
    plus = exp(p.M * (alpha + p.alpha0))
    return (1.0 + minus + plus) / ((1.0 + minus) * (1.0 + plus))


def lift_coefficient(p, alpha):
    """C_L(alpha), linear below the stall, a flat plate beyond it, book (4.9)."""
    sigma = blending(p, alpha)
    sign = where(alpha < 0.0, -1.0, 1.0)
    flat_plate = 2.0 * sign * sin(alpha) ** 2 * cos(alpha)
    return (1.0 - sigma) * (p.C_L_0 + p.C_L_alpha * alpha) + sigma * flat_plate


def drag_coefficient(p, alpha):
    """C_D(alpha), parasitic plus induced drag, book (4.11)."""
    linear_lift = p.C_L_0 + p.C_L_alpha * alpha
    return p.C_D_p + linear_lift * linear_lift / (math.pi * p.e * p.AR)


def propeller(p, Va, throttle):
    """Thrust T_p (N), torque Q_p (N m) and speed Omega (rad/s) of the motor and propeller, book (4.17)-(4.22)."""
    v_in = p.V_max * throttle
    D = p.D_prop
    two_pi = 2.0 * math.pi
    a = p.rho * D**5 * p.C_Q0 / two_pi**2
    b = p.rho * D**4 * p.C_Q1 * Va / two_pi + p.KQ * p.KQ / p.R_motor
    c = p.rho * D**3 * p.C_Q2 * Va * Va - p.KQ * v_in / p.R_motor + p.KQ * p.i0
    omega = (-b + sqrt(b * b - 4.0 * a * c)) / (2.0 * a)
    # T = rho n^2 D^4 C_T(J), J = 2 pi Va / (Omega D), written out so that Omega = 0 is harmless
    thrust = (
        p.rho * D**4 * p.C_T0 * omega * omega / two_pi**2
        + p.rho * D**3 * p.C_T1 * Va * omega / two_pi
        + p.rho * D**2 * p.C_T2 * Va * Va
    )
    torque = (
        p.rho * D**5 * p.C_Q0 * omega * omega / two_pi**2
        + p.rho * D**4 * p.C_Q1 * Va * omega / two_pi
        + p.rho * D**3 * p.C_Q2 * Va * Va
    )
    return thrust, torque, omega


def forces_moments(p, R, velocity, rates, controls, wind=(0.0, 0.0, 0.0), gust=(0.0, 0.0, 0.0)):
    """Body-frame force f and moment (l, m, n) on the aircraft, and its air data, book chapter 4.

    Parameters
    ----------
    p : FixedWingParams
    R : tuple
        Rotation body -> NED.
    velocity, rates : tuple
        (u, v, w) m/s and (p, q, r) rad/s, body frame.
    controls : tuple
        (elevator, aileron, rudder, throttle): rad, rad, rad, in [0, 1].
    wind, gust : tuple
        Steady wind (NED) and gust (body), m/s.

    Returns
    -------
    force, moment, air : tuple
        f (N) and (l, m, n) (N m) in the body frame; air = (Va, alpha, beta).
    """
    elevator, aileron, rudder, throttle = controls
    roll_rate, pitch_rate, yaw_rate = rates
    Va, alpha, beta = air_data(velocity, R, wind, gust)
    q_bar_S = 0.5 * p.rho * Va * Va * p.S_wing
    # the rates non-dimensionalised: b p / (2 Va), c q / (2 Va), b r / (2 Va)
    p_hat = p.b * roll_rate / (2.0 * Va)
    q_hat = p.c * pitch_rate / (2.0 * Va)
    r_hat = p.b * yaw_rate / (2.0 * Va)

    lift = q_bar_S * (lift_coefficient(p, alpha) + p.C_L_q * q_hat + p.C_L_delta_e * elevator)
    drag = q_bar_S * (drag_coefficient(p, alpha) + p.C_D_q * q_hat + p.C_D_delta_e * elevator)
    ca, sa = cos(alpha), sin(alpha)
    side = q_bar_S * (
        p.C_Y_0
        + p.C_Y_beta * beta
        + p.C_Y_p * p_hat
        + p.C_Y_r * r_hat
        + p.C_Y_delta_a * aileron
        + p.C_Y_delta_r * rudder
    )
    thrust, torque, _ = propeller(p, Va, throttle)
    gravity = vec3.scale(p.mass * p.gravity, vec3.transpose_matvec(R, (0.0, 0.0, 1.0)))
    force = (
        gravity[0] - ca * drag + sa * lift + thrust,
        gravity[1] + side,
        gravity[2] - sa * drag - ca * lift,
    )
    roll_moment = (
        q_bar_S
        * p.b
        * (
            p.C_ell_0
            + p.C_ell_beta * beta
            + p.C_ell_p * p_hat
            + p.C_ell_r * r_hat
            + p.C_ell_delta_a * aileron
            + p.C_ell_delta_r * rudder
        )
    )
    pitch_moment = q_bar_S * p.c * (p.C_m_0 + p.C_m_alpha * alpha + p.C_m_q * q_hat + p.C_m_delta_e * elevator)
    yaw_moment = (
        q_bar_S
        * p.b
        * (
            p.C_n_0
            + p.C_n_beta * beta
            + p.C_n_p * p_hat
            + p.C_n_r * r_hat
            + p.C_n_delta_a * aileron
            + p.C_n_delta_r * rudder
        )
    )
    moment = (roll_moment - torque, pitch_moment, yaw_moment)
    return force, moment, (Va, alpha, beta)


def specific_force(p, R, velocity, rates, controls, wind=(0.0, 0.0, 0.0), gust=(0.0, 0.0, 0.0)):
    """What accelerometers at the centre of mass read: the force but gravity over the mass, body, m/s^2 (7.1)-(7.3).

    The arguments are those of :func:`forces_moments`; in steady level flight it is
    R^T (0, 0, -g), the lift and thrust holding the weight.
    """
    force, _, _ = forces_moments(p, R, velocity, rates, controls, wind, gust)
    return vec3.sub(vec3.scale(1.0 / p.mass, force), vec3.scale(p.gravity, vec3.transpose_matvec(R, (0.0, 0.0, 1.0))))


# --- chapter 3: kinematics and dynamics ----------------------------------------------


def velocity_derivative(p, velocity, rates, force):
    """d(u, v, w)/dt, book (3.15)."""
    u, v, w = velocity
    pr, qr, rr = rates
    return (
        rr * v - qr * w + force[0] / p.mass,
        pr * w - rr * u + force[1] / p.mass,
        qr * u - pr * v + force[2] / p.mass,
    )


def rates_derivative(p, rates, moment):
    """d(p, q, r)/dt, book (3.17)."""
    g1, g2, g3, g4, g5, g6, g7, g8 = p.Gamma
    pr, qr, rr = rates
    ell, m, n = moment
    return (
        g1 * pr * qr - g2 * qr * rr + g3 * ell + g4 * n,
        g5 * pr * rr - g6 * (pr * pr - rr * rr) + m / p.Jy,
        g7 * pr * qr - g1 * qr * rr + g4 * ell + g8 * n,
    )


def euler_rotation(phi, theta, psi):
    """R body -> NED of the ZYX Euler angles, book (2.4)-(2.5) transposed."""
    cf, sf = cos(phi), sin(phi)
    ct, st = cos(theta), sin(theta)
    cp, sp = cos(psi), sin(psi)
    return (
        (ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp),
        (ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp),
        (-st, sf * ct, cf * ct),
    )


def euler_derivative(phi, theta, rates):
    """d(phi, theta, psi)/dt of the body rates, book (3.16)."""
    pr, qr, rr = rates
    cf, sf = cos(phi), sin(phi)
    ct = cos(theta)
    tt = sin(theta) / ct
    return (pr + sf * tt * qr + cf * tt * rr, cf * qr - sf * rr, (sf * qr + cf * rr) / ct)


def derivatives(p, state, controls, wind=(0.0, 0.0, 0.0), gust=(0.0, 0.0, 0.0)):
    """d(state)/dt of the 13-element quaternion state (pn, pe, pd, u, v, w, qx, qy, qz, qw, p, q, r)."""
    velocity, q, rates = tuple(state[3:6]), tuple(state[6:10]), tuple(state[10:13])
    R = rotation_matrix(q)
    force, moment, _ = forces_moments(p, R, velocity, rates, controls, wind, gust)
    return (
        *vec3.matvec(R, velocity),
        *velocity_derivative(p, velocity, rates, force),
        *quaternion_derivative(q, rates),
        *rates_derivative(p, rates, moment),
    )


def derivatives_euler(p, state, controls, wind=(0.0, 0.0, 0.0), gust=(0.0, 0.0, 0.0)):
    """d(state)/dt of the book's 12-element state (pn, pe, pd, u, v, w, phi, theta, psi, p, q, r)."""
    velocity, (phi, theta, psi), rates = tuple(state[3:6]), tuple(state[6:9]), tuple(state[9:12])
    R = euler_rotation(phi, theta, psi)
    force, moment, _ = forces_moments(p, R, velocity, rates, controls, wind, gust)
    return (
        *vec3.matvec(R, velocity),
        *velocity_derivative(p, velocity, rates, force),
        *euler_derivative(phi, theta, rates),
        *rates_derivative(p, rates, moment),
    )
