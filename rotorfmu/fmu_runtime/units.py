"""The units rotorfmu's FMUs use, as exponents of the SI base units (and rad).

``modelDescription.xml`` declares each unit a variable uses in ``<UnitDefinitions>``;
a unit missing here is a build error naming the variable.
"""

UNITS = {
    "1": {},
    "s": {"s": 1},
    "m": {"m": 1},
    "kg": {"kg": 1},
    "rad": {"rad": 1},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "m/s3": {"m": 1, "s": -3},
    "m/s4": {"m": 1, "s": -4},
    "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2},
    "kg.m2": {"kg": 1, "m": 2},
    # rotor and drag coefficients, named by what they multiply
    "N.s2/rad2": {"kg": 1, "m": 1, "rad": -2},  # k_eta: thrust / speed^2
    "N.m.s2/rad2": {"kg": 1, "m": 2, "rad": -2},  # k_m: yaw moment / speed^2
    "N.s2/(m.rad)": {"kg": 1, "rad": -1},  # k_d, k_z: force / (speed * airspeed)
    "N.s2/rad": {"kg": 1, "m": 1, "rad": -1},  # k_flap: moment / (speed * airspeed)
    "N.s2/m2": {"kg": 1, "m": -1},  # k_h, c_D: force / airspeed^2
    # fixed-wing aircraft: wing, air, motor
    "m2": {"m": 2},
    "kg/m3": {"kg": 1, "m": -3},
    "A": {"A": 1},
    "V": {"kg": 1, "m": 2, "s": -3, "A": -1},
    "Ohm": {"kg": 1, "m": 2, "s": -3, "A": -2},
    "V.s/rad": {"kg": 1, "m": 2, "s": -2, "A": -1, "rad": -1},  # back-emf constant
    "N.m/A": {"kg": 1, "m": 2, "s": -2, "A": -1},  # torque constant
    "rad/(s.V)": {"rad": 1, "kg": -1, "m": -2, "s": 2, "A": 1},  # a PWM map's speed per duty cycle and volt
    # the fixed-wing autopilot's gains
    "rad/m": {"rad": 1, "m": -1},
    "rad/(m.s)": {"rad": 1, "m": -1, "s": -1},
    "s/m": {"s": 1, "m": -1},
    "1/m": {"m": -1},
    # controllers and sensors
    "Hz": {"s": -1},
    "1/s": {"s": -1},  # derivative gains
    "1/s2": {"s": -2},  # proportional gains
    "N": {"kg": 1, "m": 1, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "Pa": {"kg": 1, "m": -1, "s": -2},
    # filter variances
    "m2/s2": {"m": 2, "s": -2},
    "m2/s4": {"m": 2, "s": -4},
    # white-noise densities and random walks: half-integer exponents, which FMI 2's
    # integer BaseUnit cannot state, so these units are declared by name only
    "m/(s2.sqrt(Hz))": {},
    "rad/(s.sqrt(Hz))": {},
    "m/(s3.sqrt(Hz))": {},
    "rad/(s2.sqrt(Hz))": {},
    "m/sqrt(Hz)": {},
    "m/(s.sqrt(Hz))": {},
    "rad/sqrt(Hz)": {},
}


def base_units(name, variable):
    """The exponents of unit ``name``; KeyError naming ``variable`` if it is unknown."""
    try:
        return UNITS[name]
    except KeyError:
        raise KeyError(f"variable {variable}: unit {name!r} is not in rotorfmu_fmu_runtime.units.UNITS") from None
