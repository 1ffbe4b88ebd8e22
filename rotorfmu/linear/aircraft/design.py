"""The book's successive-loop-closure autopilot gains (Beard & McLain, chapter 6) from the transfer functions.

Each inner loop is placed at a natural frequency wn and damping zeta; each outer loop
is separated from its inner one in bandwidth (the book's W >= 5..20):

    roll       delta_a = kp_phi (phi_c - phi) - kd_phi p
               kp_phi = wn_phi^2 / a_phi2,   kd_phi = (2 zeta_phi wn_phi - a_phi1) / a_phi2
    course     phi_c = kp_chi (chi_c - chi) + ki_chi int(chi_c - chi)
               wn_chi = wn_phi / W_chi,  kp_chi = 2 zeta_chi wn_chi Va / g,  ki_chi = wn_chi^2 Va / g
    sideslip   delta_r = -kp_beta beta - ki_beta int(beta) + k_r s / (s + p_wo) r   (with the yaw damper)
               kp_beta = (2 zeta_beta wn_beta - a_beta1) / a_beta2,  ki_beta = wn_beta^2 / a_beta2
    pitch      delta_e = delta_e* + kp_theta (theta_c - theta) - kd_theta q
               kp_theta = (wn_theta^2 - a_theta2) / a_theta3,  kd_theta = (2 zeta_theta wn_theta - a_theta1) / a_theta3
               K_theta_DC = kp_theta a_theta3 / (a_theta2 + kp_theta a_theta3)
    altitude   theta_c = kp_h (h_c - h) + ki_h int(h_c - h)
               wn_h = wn_theta / W_h,  kp_h = 2 zeta_h wn_h / (K_theta_DC Va),  ki_h = wn_h^2 / (K_theta_DC Va)
    airspeed   delta_t = delta_t* + kp_V (Va_c - Va) + ki_V int(Va_c - Va)
               kp_V = (2 zeta_V wn_V - a_V1) / a_V2,  ki_V = wn_V^2 / a_V2

The design values (wn_phi = 20 rad/s, zeta 0.707; W_chi = 20, zeta 1; wn_theta = 24,
zeta 0.707; W_h = 30, zeta 1; wn_V = 3, zeta 2) are those of mavsim's chapter-6
``control_parameters.py``, and so is the yaw damper (k_r = 0.2, p_wo = 0.45 rad/s). The
sideslip loop's (wn_beta = 0.6 rad/s, zeta_beta = 0.707) are ours: the rudder's sideslip
authority a_beta2 is small (0.15 /s at 25 m/s), and a faster loop (wn_beta = 1.5) swings
the rudder by +-30 deg in the book's light turbulence. Without the yaw damper the
sideslip loop leaves the dutch roll at zeta 0.06 (:func:`.closed_loop`); with it, 0.55.
"""

import math
from dataclasses import asdict, dataclass

from ...models.autopilot import GAINS
from .transfer import transfer_coefficients
from .trim import aircraft

DESIGN = {
    "wn_roll": 20.0,
    "zeta_roll": 0.707,
    "course_separation": 20.0,
    "zeta_course": 1.0,
    "wn_sideslip": 0.6,
    "zeta_sideslip": 0.707,
    "yaw_damper_kr": 0.2,
    "yaw_damper_p_wo": 0.45,
    "wn_pitch": 24.0,
    "zeta_pitch": 0.707,
    "altitude_separation": 30.0,
    "zeta_altitude": 1.0,
    "wn_airspeed": 3.0,
    "zeta_airspeed": 2.0,
}


@dataclass(frozen=True)
class AutopilotGains:
    """The autopilot's gains and limits, named as the Autopilot FMU's parameters."""

    roll_kp: float
    roll_kd: float
    course_kp: float
    course_ki: float
    sideslip_kp: float
    sideslip_ki: float
    yaw_damper_kr: float
    yaw_damper_p_wo: float
    pitch_kp: float
    pitch_kd: float
    K_theta_DC: float
    altitude_kp: float
    altitude_ki: float
    airspeed_kp: float
    airspeed_ki: float
    elevator_trim: float
    aileron_trim: float
    rudder_trim: float
    throttle_trim: float
    theta_trim: float
    airspeed_command: float
    altitude_zone: float
    roll_max: float
    pitch_max: float
    elevator_max: float
    aileron_max: float
    rudder_max: float

    def as_dict(self):
        """Every field by name."""
        return asdict(self)

    def fmu_parameters(self):
        """``{parameter: value}`` of the Autopilot FMU: the autopilot GAINS and the airspeed command."""
        values = asdict(self)
        return {name: values[name] for name in (*GAINS, "airspeed_command")}


def design_autopilot(vehicle, op, **design):
    """The chapter-6 gains at the trim ``op``.

    Parameters
    ----------
    vehicle : str or dict
        Aircraft name or parameter dict.
    op : AircraftOperatingPoint
        The trim the loops are designed about (its Va is the airspeed command).
    **design
        Overrides of :data:`DESIGN` (natural frequencies rad/s, dampings, separations).

    Returns
    -------
    AutopilotGains
    """
    unknown = set(design) - set(DESIGN)
    if unknown:
        raise ValueError(f"unknown design values {sorted(unknown)}; known: {sorted(DESIGN)}")
    d = {**DESIGN, **design}
    _, params = aircraft(vehicle)
    tf = transfer_coefficients(vehicle, op)
    Va, g = op.Va, params["gravity"]
    wn_chi = d["wn_roll"] / d["course_separation"]
    pitch_kp = (d["wn_pitch"] ** 2 - tf["a_theta2"]) / tf["a_theta3"]
    K_theta_DC = pitch_kp * tf["a_theta3"] / (tf["a_theta2"] + pitch_kp * tf["a_theta3"])
    wn_h = d["wn_pitch"] / d["altitude_separation"]
    return AutopilotGains(
        roll_kp=d["wn_roll"] ** 2 / tf["a_phi2"],
        roll_kd=(2.0 * d["zeta_roll"] * d["wn_roll"] - tf["a_phi1"]) / tf["a_phi2"],
        course_kp=2.0 * d["zeta_course"] * wn_chi * Va / g,
        course_ki=wn_chi**2 * Va / g,
        sideslip_kp=(2.0 * d["zeta_sideslip"] * d["wn_sideslip"] - tf["a_beta1"]) / tf["a_beta2"],
        sideslip_ki=d["wn_sideslip"] ** 2 / tf["a_beta2"],
        yaw_damper_kr=d["yaw_damper_kr"],
        yaw_damper_p_wo=d["yaw_damper_p_wo"],
        pitch_kp=pitch_kp,
        pitch_kd=(2.0 * d["zeta_pitch"] * d["wn_pitch"] - tf["a_theta1"]) / tf["a_theta3"],
        K_theta_DC=K_theta_DC,
        altitude_kp=2.0 * d["zeta_altitude"] * wn_h / (K_theta_DC * Va),
        altitude_ki=wn_h**2 / (K_theta_DC * Va),
        airspeed_kp=(2.0 * d["zeta_airspeed"] * d["wn_airspeed"] - tf["a_V1"]) / tf["a_V2"],
        airspeed_ki=d["wn_airspeed"] ** 2 / tf["a_V2"],
        elevator_trim=op.elevator,
        aileron_trim=op.aileron,
        rudder_trim=op.rudder,
        throttle_trim=op.throttle,
        theta_trim=op.theta,
        airspeed_command=Va,
        altitude_zone=10.0,
        roll_max=params["roll_max"],
        pitch_max=params["pitch_max"],
        elevator_max=params["elevator_max"],
        aileron_max=params["aileron_max"],
        rudder_max=params["rudder_max"],
    )


def degrees(gains):
    """The limits of ``gains`` in degrees, for printing: {name: deg}."""
    return {k: math.degrees(v) for k, v in gains.as_dict().items() if k.endswith("_max")}
