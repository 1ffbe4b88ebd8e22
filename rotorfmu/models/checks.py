"""Physical bounds on parameters, checked before a model runs.

Each check raises :class:`ParameterError`, whose message names the variable, its
value and the bound it broke, e.g. ``mass = -1.0 violates mass > 0``.
"""

import math

MAX_ROTORS = 8


class ParameterError(ValueError):
    """A parameter outside its physical bounds."""

    def __init__(self, name, value, bound):
        self.name = name
        self.value = value
        self.bound = bound
        super().__init__(f"{name} = {value!r} violates {bound}")


def finite(name, value):
    """Require a finite number."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(name, value, f"{name} is a finite number")
    return value


def positive(name, value):
    """Require a finite number > 0."""
    if finite(name, value) <= 0:
        raise ParameterError(name, value, f"{name} > 0")
    return value


def non_negative(name, value):
    """Require a finite number >= 0."""
    if finite(name, value) < 0:
        raise ParameterError(name, value, f"{name} >= 0")
    return value


def integer_between(name, value, lower, upper):
    """Require an integer in [lower, upper]."""
    if isinstance(value, bool) or not isinstance(value, int) or not lower <= value <= upper:
        raise ParameterError(name, value, f"{lower} <= {name} <= {upper}")
    return value


def each(check, value, *names):
    """Apply ``check(name, x)`` to each named scalar and to each element ``name[i]`` of a vector.

    ``value(name)`` reads a parameter: a number, or a list for a vector.
    """
    for name in names:
        x = value(name)
        if isinstance(x, (list, tuple)):
            for i, c in enumerate(x, start=1):
                check(f"{name}[{i}]", c)
        else:
            check(name, x)


def positive_definite_inertia(Ixx, Iyy, Izz, Ixy=0.0, Ixz=0.0, Iyz=0.0):
    """Require the inertia tensor to be symmetric positive definite (Sylvester's test)."""
    for name, value in (("Ixx", Ixx), ("Iyy", Iyy), ("Izz", Izz), ("Ixy", Ixy), ("Ixz", Ixz), ("Iyz", Iyz)):
        finite(name, value)
    minors = (
        Ixx,
        Ixx * Iyy - Ixy * Ixy,
        Ixx * (Iyy * Izz - Iyz * Iyz) - Ixy * (Ixy * Izz - Iyz * Ixz) + Ixz * (Ixy * Iyz - Iyy * Ixz),
    )
    if min(minors) <= 0:
        value = (Ixx, Iyy, Izz, Ixy, Ixz, Iyz)
        raise ParameterError("inertia (Ixx, Iyy, Izz, Ixy, Ixz, Iyz)", value, "inertia is positive definite")


def speed_range(rotor_speed_min, rotor_speed_max):
    """Require 0 <= rotor_speed_min < rotor_speed_max."""
    non_negative("rotor_speed_min", rotor_speed_min)
    finite("rotor_speed_max", rotor_speed_max)
    if rotor_speed_max <= rotor_speed_min:
        raise ParameterError(
            "rotor_speed_max", rotor_speed_max, f"rotor_speed_max > rotor_speed_min = {rotor_speed_min!r}"
        )


def rotor_geometry(num_rotors, positions, directions):
    """Require n >= 3 rotors, each with a finite position and a direction of +1 or -1.

    ``positions`` and ``directions`` hold one entry per declared rotor; a rotor count
    that disagrees with them is refused.
    """
    integer_between("num_rotors", num_rotors, 3, MAX_ROTORS)
    if len(positions) != num_rotors:
        raise ParameterError("num_rotors", num_rotors, f"num_rotors equals the {len(positions)} rotor positions given")
    if len(directions) != num_rotors:
        raise ParameterError(
            "num_rotors", num_rotors, f"num_rotors equals the {len(directions)} rotor directions given"
        )
    for i, (r, d) in enumerate(zip(positions, directions), start=1):
        for j, component in enumerate(r, start=1):
            finite(f"rotor_pos[{i},{j}]", component)
        if d not in (1, -1):
            raise ParameterError(f"rotor_directions[{i}]", d, f"rotor_directions[{i}] is +1 or -1")


def multirotor(p):
    """Check a dict with RotorPy ``quad_params`` keys; raise ParameterError on the first fault."""
    positive("mass", p["mass"])
    positive_definite_inertia(p["Ixx"], p["Iyy"], p["Izz"], p.get("Ixy", 0.0), p.get("Ixz", 0.0), p.get("Iyz", 0.0))
    positions = p["rotor_pos"]
    positions = list(positions.values()) if isinstance(positions, dict) else list(positions)
    rotor_geometry(p["num_rotors"], positions, [int(d) if float(d) == int(d) else d for d in p["rotor_directions"]])
    positive("k_eta", p["k_eta"])
    non_negative("k_m", p["k_m"])
    for key in ("c_Dx", "c_Dy", "c_Dz", "k_d", "k_z", "k_h", "k_flap"):
        non_negative(key, p.get(key, 0.0))
    positive("tau_m", p["tau_m"])
    speed_range(p["rotor_speed_min"], p["rotor_speed_max"])
    non_negative("motor_noise_std", p.get("motor_noise_std", 0.0))
