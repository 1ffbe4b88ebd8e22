"""Vehicle parameter sets as SSP ``.ssv`` files for the Multirotor and Motors FMUs.

Both files come from the one ``quad_params`` dict of a vehicle, so the vehicle body
and its motors cannot drift apart (``tau_m`` and the speed range are in both). The
names are the FMU variable names of ``docs/architecture.md``: vectors ``x[i]``,
matrices ``rotor_pos[i,j]`` (1-based), and every one of the ``MAX_ROTORS`` slots is
written so that a six-rotor set leaves nothing of a four-rotor default behind.

libcosim skips names an FMU lacks with a warning, but rotorfmu's master refuses them,
so the body's and the motors' parameters are two files, each naming only variables
its FMU has.
"""

import math
from pathlib import Path

from ..models.checks import MAX_ROTORS
from ..models.multirotor import GRAVITY

MULTIROTOR_REALS = ("mass", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz", "c_Dx", "c_Dy", "c_Dz",
                    "k_eta", "k_m", "k_d", "k_z", "k_h", "k_flap", "tau_m", "rotor_speed_min", "rotor_speed_max")
MOTORS_REALS = ("tau_m", "rotor_speed_min", "rotor_speed_max", "motor_noise_std")


def _params(vehicle):
    from . import get

    return get(vehicle) if isinstance(vehicle, str) else vehicle


def _rotor_positions(quad_params):
    positions = quad_params["rotor_pos"]
    return list(positions.values()) if isinstance(positions, dict) else list(positions)


def vehicle_parameter_set(vehicle, name=None):
    """The Multirotor FMU's parameters of ``vehicle`` (a name or a ``quad_params`` dict).

    Returns
    -------
    rotorfmu.cosim.ssv.ParameterSet
    """
    from ..cosim.ssv import ParameterSet

    p = _params(vehicle)
    result = ParameterSet(name or (vehicle if isinstance(vehicle, str) else "vehicle"))
    for key in MULTIROTOR_REALS:
        result.add(key, float(p.get(key, 0.0)), "Real")
    n = int(p["num_rotors"])
    result.add("num_rotors", n, "Integer")
    positions = _rotor_positions(p)
    for i in range(MAX_ROTORS):
        for j in range(3):
            result.add(f"rotor_pos[{i + 1},{j + 1}]", float(positions[i][j]) if i < n else 0.0, "Real")
    directions = list(p["rotor_directions"])
    for i in range(MAX_ROTORS):
        result.add(f"rotor_directions[{i + 1}]", int(directions[i]) if i < n else 0, "Integer")
    return result


def motors_parameter_set(vehicle, name=None):
    """The Motors FMU's parameters of ``vehicle``: rotor count, lag, speed range, noise."""
    from ..cosim.ssv import ParameterSet

    p = _params(vehicle)
    default = f"{vehicle}_motors" if isinstance(vehicle, str) else "motors"
    result = ParameterSet(name or default)
    result.add("num_rotors", int(p["num_rotors"]), "Integer")
    for key in MOTORS_REALS:
        result.add(key, float(p.get(key, 0.0)), "Real")
    return result


def hover_speed(vehicle, gravity=GRAVITY):
    """The rotor speed that holds ``vehicle`` in still air, sqrt(m g / (n k_eta)), rad/s."""
    p = _params(vehicle)
    return math.sqrt(p["mass"] * gravity / (p["num_rotors"] * p["k_eta"]))


def ssv_paths(out_dir, name):
    """The body and motors ``.ssv`` paths of vehicle ``name`` in ``out_dir``."""
    out_dir = Path(out_dir)
    return out_dir / f"{name}.ssv", out_dir / f"{name}_motors.ssv"


def write_vehicle_ssvs(out_dir, vehicles=None):
    """Write ``<name>.ssv`` and ``<name>_motors.ssv`` for each vehicle; return the paths.

    Parameters
    ----------
    out_dir : path-like
        Target folder (created if missing).
    vehicles : iterable of str, optional
        Vehicle names; default every one in :data:`rotorfmu.vehicles.VEHICLES`.
    """
    from ..cosim.ssv import write_ssv
    from . import VEHICLES

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name in vehicles or VEHICLES:
        body, motors = ssv_paths(out_dir, name)
        write_ssv(vehicle_parameter_set(name), body)
        write_ssv(motors_parameter_set(name), motors)
        written += [body, motors]
    return written
