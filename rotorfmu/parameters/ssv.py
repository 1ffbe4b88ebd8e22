"""Vehicle parameter sets as SSP ``.ssv`` files for the Multirotor, Motors and SE3Controller FMUs.

The files come from the one ``quad_params`` dict of a vehicle through the one mapping
:mod:`rotorfmu.parameters.fmu_parameters`, so the vehicle body, its motors and the
controller's belief cannot drift apart (``tau_m`` and the speed range are in two). The
names are the FMU variable names of ``docs/architecture.md``: vectors ``x[i]``,
matrices ``rotor_pos[i,j]`` (1-based), and every one of the ``MAX_ROTORS`` slots is
written so that a six-rotor set leaves nothing of a four-rotor default behind.

libcosim skips names an FMU lacks with a warning, but rotorfmu's master refuses them,
so the body's and the motors' parameters are two files, each naming only variables
its FMU has.
"""

import math
from pathlib import Path

from ..models.multirotor import GRAVITY
from . import fmu_parameters

MULTIROTOR_REALS = fmu_parameters.RIGID_BODY + fmu_parameters.DRAG + ("k_eta", "k_m") + fmu_parameters.MOTOR_RANGE
MOTORS_REALS = fmu_parameters.MOTOR_RANGE + ("motor_noise_std",)


def _params(vehicle):
    from . import get

    return get(vehicle) if isinstance(vehicle, str) else vehicle


def parameter_set(name, values):
    """``{FMU variable: value}`` as a :class:`rotorfmu.cosim.ssv.ParameterSet` (types from the values)."""
    from ..cosim.ssv import ParameterSet

    result = ParameterSet(name)
    for key, value in values.items():
        result.add(key, value)
    return result


def vehicle_parameter_set(vehicle, name=None):
    """The Multirotor FMU's parameters of ``vehicle`` (a name or a ``quad_params`` dict).

    Returns
    -------
    rotorfmu.cosim.ssv.ParameterSet
        :func:`rotorfmu.parameters.fmu_parameters.multirotor` of the vehicle.
    """
    return parameter_set(
        name or (vehicle if isinstance(vehicle, str) else "vehicle"), fmu_parameters.multirotor(_params(vehicle))
    )


def motors_parameter_set(vehicle, name=None):
    """The Motors FMU's parameters of ``vehicle``: rotor count, lag, speed range, noise."""
    default = f"{vehicle}_motors" if isinstance(vehicle, str) else "motors"
    return parameter_set(name or default, fmu_parameters.motors(_params(vehicle)))


def controller_parameter_set(vehicle, name=None):
    """The SE3Controller FMU's vehicle parameters of ``vehicle``: body, kp_att and kd_att (RotorPy's defaults)."""
    default = f"{vehicle}_controller" if isinstance(vehicle, str) else "controller"
    return parameter_set(name or default, fmu_parameters.controller(_params(vehicle)))


def hover_speed(vehicle, gravity=GRAVITY):
    """The rotor speed that holds ``vehicle`` in still air, sqrt(m g / (n k_eta)), rad/s."""
    p = _params(vehicle)
    return math.sqrt(p["mass"] * gravity / (p["num_rotors"] * p["k_eta"]))


def ssv_paths(out_dir, name):
    """The body and motors ``.ssv`` paths of vehicle ``name`` in ``out_dir``."""
    out_dir = Path(out_dir)
    return out_dir / f"{name}.ssv", out_dir / f"{name}_motors.ssv"


def write_vehicle_ssvs(out_dir, vehicles=None):
    """Write ``<name>.ssv``, ``<name>_motors.ssv`` and ``<name>_controller.ssv`` for each vehicle; return the paths.

    Parameters
    ----------
    out_dir : path-like
        Target folder (created if missing).
    vehicles : iterable of str, optional
        Vehicle names; default every one in :data:`rotorfmu.parameters.VEHICLES`.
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
        controller = out_dir / f"{name}_controller.ssv"
        write_ssv(controller_parameter_set(name), controller)
        written += [body, motors, controller]
    return written
