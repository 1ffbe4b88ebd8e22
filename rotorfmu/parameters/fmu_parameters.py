"""``quad_params`` -> FMU parameter values: the one mapping from a RotorPy vehicle dict to
the parameters of the Multirotor, Motors, SE3Controller, ControlAbstraction and WindUKF FMUs.

Each function returns ``{FMU variable name: value}`` with Python types that say the FMI
type (``int`` Integer, ``bool`` Boolean, ``float`` Real). Every one of the
``MAX_ROTORS`` rotor slots is written, so a six-rotor set leaves nothing of a four-rotor
default behind. The callers add what is not a vehicle property (initial state, gains,
sub-steps): :mod:`rotorfmu.parameters.ssv` (the ``.ssv`` files of ``ssp/vehicles/``) and
the front-end objects of :mod:`rotorfmu.frontend`.
"""

from ..models.checks import MAX_ROTORS
from ..models.multirotor import GRAVITY

RIGID_BODY = ("mass", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")
DRAG = ("c_Dx", "c_Dy", "c_Dz", "k_d", "k_z", "k_h", "k_flap")
MOTOR_RANGE = ("tau_m", "rotor_speed_min", "rotor_speed_max")
# RotorPy 3.0.0's SE3Control: quad_params.get("kp_att", 310), quad_params.get("kd_att", 57)
SE3_ATTITUDE_GAINS = {"kp_att": 310.0, "kd_att": 57.0}
# RotorPy's Multirotor low-level gains when quad_params omits them
ABSTRACTION_GAINS = {"k_w": 1.0, "k_v": 10.0, "kp_att": 3000.0, "kd_att": 360.0}


def indexed(prefix, values):
    """``{prefix[1]: values[0], ...}``: a vector as FMU element names."""
    return {f"{prefix}[{i}]": v for i, v in enumerate(values, start=1)}


def indexed_matrix(prefix, rows):
    """``{prefix[i,j]: rows[i-1][j-1]}``: a matrix as FMU element names, row by row."""
    return {f"{prefix}[{i},{j}]": v for i, row in enumerate(rows, start=1) for j, v in enumerate(row, start=1)}


def rotor_positions(quad_params):
    """The rotor positions of ``quad_params`` as a list of rows (dict or sequence form)."""
    positions = quad_params["rotor_pos"]
    return list(positions.values()) if isinstance(positions, dict) else list(positions)


def _reals(quad_params, names):
    return {name: float(quad_params.get(name, 0.0)) for name in names}


def body(quad_params):
    """Mass, inertia, rotor layout, k_eta, k_m and g: what every vehicle-aware FMU shares."""
    n = int(quad_params["num_rotors"])
    positions = [tuple(float(c) for c in row) for row in rotor_positions(quad_params)[:n]]
    directions = [int(d) for d in list(quad_params["rotor_directions"])[:n]]
    return {
        **_reals(quad_params, RIGID_BODY),
        "num_rotors": n,
        **indexed_matrix("rotor_pos", positions + [(0.0, 0.0, 0.0)] * (MAX_ROTORS - n)),
        **indexed("rotor_directions", directions + [0] * (MAX_ROTORS - n)),
        "k_eta": float(quad_params["k_eta"]),
        "k_m": float(quad_params["k_m"]),
        "g": GRAVITY,
    }


def drag(quad_params):
    """The aerodynamic coefficients (0 where ``quad_params`` omits them, as RotorPy)."""
    return _reals(quad_params, DRAG)


def multirotor(quad_params):
    """The Multirotor FMU's vehicle parameters: body, drag, motor lag and speed range."""
    return {**body(quad_params), **drag(quad_params), **_reals(quad_params, MOTOR_RANGE)}


def motors(quad_params):
    """The Motors FMU's vehicle parameters: rotor count, lag, speed range, noise."""
    return {
        "num_rotors": int(quad_params["num_rotors"]),
        **_reals(quad_params, MOTOR_RANGE),
        "motor_noise_std": abs(float(quad_params.get("motor_noise_std", 0.0))),
    }


def attitude_gains(quad_params, defaults=SE3_ATTITUDE_GAINS):
    """``kp_att``, ``kd_att`` (and any other key of ``defaults``) from ``quad_params``, else the defaults."""
    return {key: float(quad_params.get(key, default)) for key, default in defaults.items()}


def controller(quad_params):
    """The SE3Controller FMU's vehicle parameters: body and the attitude gains RotorPy 3.0.0 reads."""
    return {**body(quad_params), **attitude_gains(quad_params)}


def abstraction(quad_params):
    """The ControlAbstraction FMU's vehicle parameters: body and the low-level gains."""
    return {**body(quad_params), **attitude_gains(quad_params, ABSTRACTION_GAINS)}


def estimator(quad_params):
    """The WindUKF FMU's vehicle parameters: body, drag and the motor lag."""
    return {**body(quad_params), **drag(quad_params), "tau_m": float(quad_params.get("tau_m", 0.0))}
