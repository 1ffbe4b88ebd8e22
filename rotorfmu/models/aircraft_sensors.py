"""The sensors of a small fixed-wing aircraft after Beard & McLain, "Small Unmanned Aircraft" (2nd ed.), chapter 7.

Frames as :mod:`.fixed_wing`: position north-east-down (NED), velocity, rates and the
specific force in the body frame (x forward, y right, z down). Each reading is its true
value plus a bias b and white noise sigma n, n ~ N(0, 1) drawn per sample::

    rate gyros              y_gyro = (p, q, r) + b_gyro + sigma_gyro n                     (7.4)-(7.6)
    accelerometers          y_accel = f / m + sigma_accel n                                (7.1)-(7.3)
                            (f the aerodynamic and propulsive force, body: the specific
                            force, (u_dot + q w - r v + g sin(theta), ...) of the book)
    static pressure         y_abs = rho g h + b_abs + sigma_abs n                          (7.8)
                            (the pressure below the ground's, h the altitude above it)
    differential pressure   y_diff = rho Va^2 / 2 + b_diff + sigma_diff n                   (7.9)
    magnetometer            y_mag = R^T m_i + sigma_mag n,                                 (7.10)
                            m_i = (cos(incl) cos(decl), cos(incl) sin(decl), sin(incl))  (unit, NED)
    GPS                     nu[k+1] = exp(-k_gps T_s) nu[k] + sigma_gps n                  (7.16)
                            y_gps = (pn, pe, h) + nu,   per axis
                            y_Vg = |(vn, ve)| + sigma_Vg n,   y_chi = atan2(ve, vn) + (sigma_Vg / Vg) n   (7.18)-(7.21)

with (vn, ve, vd) = R (u, v, w) the velocity over the ground. The book's values are those
of mavsim's ``parameters/sensor_parameters.py`` (the GPS's of the book's table 7.1: 0.21,
0.21, 0.40 m at 1 Hz, k_gps = 1/1100 s^-1).
"""

import math

from . import vec3


def magnetic_field(inclination, declination):
    """The unit vector of the earth's magnetic field in NED, m_i of (7.10) (angles in rad)."""
    ci = math.cos(inclination)
    return (ci * math.cos(declination), ci * math.sin(declination), math.sin(inclination))


def static_pressure(altitude, rho, gravity):
    """rho g h: the static pressure below the ground's at altitude h (m), Pa (7.8)."""
    return rho * gravity * altitude


def differential_pressure(Va, rho):
    """rho Va^2 / 2, the pitot's differential (dynamic) pressure, Pa (7.9)."""
    return 0.5 * rho * Va * Va


def pressure_altitude(pressure, rho, gravity):
    """The altitude a static-pressure reading stands for, m: the inverse of :func:`static_pressure`."""
    return pressure / (rho * gravity)


def indicated_airspeed(pressure, rho):
    """The airspeed a differential-pressure reading stands for, m/s (0 for a reading below 0)."""
    return math.sqrt(2.0 * max(pressure, 0.0) / rho)


def ground_velocity(R, velocity):
    """(Vg, chi): the horizontal speed over the ground (m/s) and the course (rad) of the body velocity."""
    north, east, _ = vec3.matvec(R, velocity)
    return math.hypot(north, east), math.atan2(east, north)


def gauss_markov(nu, k, period, sigma, gauss):
    """One GPS error sample nu[k+1] = exp(-k T_s) nu[k] + sigma n per axis, (7.16)."""
    decay = math.exp(-k * period)
    return tuple(decay * x + s * gauss() for x, s in zip(nu, sigma))


def course_sigma(sigma_Vg, Vg):
    """The course noise sigma_Vg / Vg (rad) of (7.21), its speed's noise across the track; pi standing still."""
    return sigma_Vg / Vg if Vg > 0.0 else math.pi
