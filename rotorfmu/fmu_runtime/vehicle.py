"""The vehicle constants a controller FMU needs, declared and checked in one place.

The SE3Controller and the ControlAbstraction FMUs both take the vehicle's mass,
inertia, rotor geometry, thrust and yaw-moment coefficients and g, under the
Multirotor FMU's names (so one vehicle ``.ssv`` subset serves all three). Defaults:
the Crazyflie of RotorPy 3.0.0.
"""

import math

from .slots import MAX_ROTORS, check_rotor_slots
from .table import PARAMETER, integer, matrix, real, vector

if __package__ and __package__.startswith("rotorfmu."):
    from ..models import checks
    from ..models.allocation import TM_to_f
    from ..models.multirotor import GRAVITY, MultirotorParams
else:
    from rotorfmu_models import checks
    from rotorfmu_models.allocation import TM_to_f
    from rotorfmu_models.multirotor import GRAVITY, MultirotorParams

MASS = 0.03  # kg, the Crazyflie's
K_ETA = 2.3e-08  # N s2/rad2, its thrust coefficient


def hover_speed(mass=MASS, k_eta=K_ETA, num_rotors=4, g=GRAVITY):
    """sqrt(m g / (n k_eta)): the rotor speed that holds a vehicle in still air, rad/s (default: the Crazyflie)."""
    return math.sqrt(mass * g / (num_rotors * k_eta))


_ARM = 0.043 * 0.70710678118
QUAD_X = [(_ARM, _ARM, 0.0), (_ARM, -_ARM, 0.0), (-_ARM, -_ARM, 0.0), (-_ARM, _ARM, 0.0)]
INERTIA = ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")
DRAG = ("c_Dx", "c_Dy", "c_Dz", "k_d", "k_z", "k_h", "k_flap")


def vehicle_variables():
    """The parameter variables: mass, inertia, rotors, k_eta, k_m, g (Crazyflie defaults)."""
    empty = MAX_ROTORS - 4
    return [
        real("mass", PARAMETER, "vehicle mass", "kg", start=MASS, above=0.0),
        real("Ixx", PARAMETER, "moment of inertia about body x", "kg.m2", start=1.43e-5),
        real("Iyy", PARAMETER, "moment of inertia about body y", "kg.m2", start=1.43e-5),
        real("Izz", PARAMETER, "moment of inertia about body z", "kg.m2", start=2.89e-5),
        real("Ixy", PARAMETER, "product of inertia xy", "kg.m2", start=0.0),
        real("Ixz", PARAMETER, "product of inertia xz", "kg.m2", start=0.0),
        real("Iyz", PARAMETER, "product of inertia yz", "kg.m2", start=0.0),
        integer("num_rotors", PARAMETER, "number of rotors used (slots 1..num_rotors)", start=4, min=3, max=MAX_ROTORS),
        *matrix(
            real,
            "rotor_pos",
            MAX_ROTORS,
            3,
            PARAMETER,
            "rotor hub position in the body frame",
            "m",
            start=QUAD_X + [(0.0, 0.0, 0.0)] * empty,
        ),
        *vector(
            integer,
            "rotor_directions",
            MAX_ROTORS,
            PARAMETER,
            "rotor spin direction (+1 or -1; 0 for an unused slot)",
            start=[1, -1, 1, -1] + [0] * empty,
            min=-1,
            max=1,
        ),
        real("k_eta", PARAMETER, "thrust coefficient", "N.s2/rad2", start=K_ETA, above=0.0),
        real("k_m", PARAMETER, "yaw moment coefficient", "N.m.s2/rad2", start=7.8e-10, min=0.0),
        real("g", PARAMETER, "gravitational acceleration", "m/s2", start=GRAVITY, above=0.0),
    ]


def check_vehicle(value):
    """Check the vehicle parameters; ``value(name)`` reads one (scalar or vector).

    Raises
    ------
    ParameterError
        For the first parameter out of bounds, or a rotor layout whose allocation is singular.
    """
    n = checks.integer_between("num_rotors", value("num_rotors"), 3, MAX_ROTORS)
    positions = value("rotor_pos")
    check_rotor_slots(n, [positions[3 * i : 3 * i + 3] for i in range(MAX_ROTORS)], value("rotor_directions"))
    for i, c in enumerate(positions[: 3 * n]):
        checks.finite(f"rotor_pos[{i // 3 + 1},{i % 3 + 1}]", c)
    checks.positive("mass", value("mass"))
    checks.positive_definite_inertia(*(value(name) for name in INERTIA))
    checks.positive("k_eta", value("k_eta"))
    checks.non_negative("k_m", value("k_m"))
    checks.positive("g", value("g"))
    try:
        allocation(value)
    except ZeroDivisionError:
        raise checks.ParameterError(
            "rotor_pos",
            positions[: 3 * n],
            "the rotors can make every thrust and moment (allocation matrix of full rank)",
        ) from None


def inertia(value):
    """The 3 x 3 inertia tensor as nested tuples."""
    Ixx, Iyy, Izz, Ixy, Ixz, Iyz = (value(name) for name in INERTIA)
    return ((Ixx, Ixy, Ixz), (Ixy, Iyy, Iyz), (Ixz, Iyz, Izz))


def allocation(value):
    """TM_to_f of the active rotors (n x 4)."""
    n = value("num_rotors")
    positions = value("rotor_pos")
    return TM_to_f(
        [positions[3 * i : 3 * i + 3] for i in range(n)], value("rotor_directions")[:n], value("k_eta"), value("k_m")
    )


def drag_variables(note=""):
    """The aerodynamic coefficients c_D, k_d, k_z, k_h, k_flap (Crazyflie defaults); ``note`` ends each description."""
    return [
        real("c_Dx", PARAMETER, f"parasitic drag coefficient, body x{note}", "N.s2/m2", start=0.0, min=0.0),
        real("c_Dy", PARAMETER, f"parasitic drag coefficient, body y{note}", "N.s2/m2", start=0.0, min=0.0),
        real("c_Dz", PARAMETER, f"parasitic drag coefficient, body z{note}", "N.s2/m2", start=0.0, min=0.0),
        real("k_d", PARAMETER, f"rotor drag coefficient, in-plane{note}", "N.s2/(m.rad)", start=10.2506e-07, min=0.0),
        real("k_z", PARAMETER, f"rotor drag coefficient, axial{note}", "N.s2/(m.rad)", start=7.553e-07, min=0.0),
        real("k_h", PARAMETER, f"induced inflow (translational lift) coefficient{note}", "N.s2/m2", start=0.0, min=0.0),
        real("k_flap", PARAMETER, f"blade flapping moment coefficient{note}", "N.s2/rad", start=0.0, min=0.0),
    ]


def check_drag(value):
    """Require every drag coefficient to be finite and >= 0."""
    for name in DRAG:
        checks.non_negative(name, value(name))


def multirotor_params(value, aero=True):
    """The :class:`MultirotorParams` of the vehicle and drag parameters (active rotors only)."""
    n = value("num_rotors")
    positions = value("rotor_pos")
    return MultirotorParams(
        mass=value("mass"),
        inertia=inertia(value),
        rotor_positions=[positions[3 * i : 3 * i + 3] for i in range(n)],
        rotor_directions=value("rotor_directions")[:n],
        k_eta=value("k_eta"),
        k_m=value("k_m"),
        k_d=value("k_d"),
        k_z=value("k_z"),
        k_h=value("k_h"),
        k_flap=value("k_flap"),
        c_D=(value("c_Dx"), value("c_Dy"), value("c_Dz")),
        aero=aero,
        gravity=value("g"),
    )
