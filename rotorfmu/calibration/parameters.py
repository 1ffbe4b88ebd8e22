"""A fit as what the FMUs take: a ``quad_params`` dict and SSP parameter sets.

:func:`write_parameter_sets` writes, from one :class:`~.fit.Fit`, the set of the
PWM-driven plant ``ssp/crazyflie_pwm.ssd`` (``fitted.ssv``: its names, ``esc.k_pwm``,
``motors.tau_m``, ``vehicle.mass``, ..., the PWM map's coefficients for the
PwmMotorMap FMU ``esc``), and for the other systems the Multirotor FMU's set
(``fitted_vehicle.ssv``), the Motors FMU's (``fitted_motors.ssv``: lag and speed
range) and the IMU's (``fitted_imu.ssv``: its biases), named as in ``ssp/vehicles/``;
``fitted.json`` records every fitted value with its standard deviation.
"""

import json
from pathlib import Path

import numpy as np

from ..errors import UserError
from ..parameters import fmu_parameters
from ..parameters.ssv import parameter_set
from . import model

FULL_BATTERY = 4.2  # V, a full LiPo cell: the fastest the PWM map commands
PWM_MAP = ("omega_0", "k_pwm", "k_pwm_volt", "pwm_delay")  # the PwmMotorMap FMU's parameters of these names


def rotor_speed_max(values):
    """The PWM map at 100 % duty and a full battery, rad/s."""
    return values["omega_0"] + values["k_pwm"] + values["k_pwm_volt"] * FULL_BATTERY


def quad_params(fit):
    """The fitted vehicle as a RotorPy ``quad_params`` dict (rotor positions about the centre of mass)."""
    v, vehicle = fit.values, fit.vehicle
    offset = np.array([v["com_x"], v["com_y"], v.get("com_z", 0.0)])
    return {
        "mass": vehicle.mass,
        "Ixx": v["Ixx"],
        "Iyy": v["Iyy"],
        "Izz": vehicle.Izz,
        "Ixy": 0.0,
        "Ixz": 0.0,
        "Iyz": 0.0,
        "num_rotors": vehicle.num_rotors,
        "rotor_pos": [tuple(float(c) for c in np.array(r) - offset) for r in vehicle.rotor_pos],
        "rotor_directions": np.array([int(d) for d in vehicle.rotor_directions]),
        "rI": np.zeros(3),
        "c_Dx": v["c_Dxy"],
        "c_Dy": v["c_Dxy"],
        "c_Dz": v["c_Dz"],
        "k_eta": vehicle.k_eta,
        "k_m": v["k_m"],
        "k_d": v["k_d"],
        "k_z": v["k_z"],
        "k_h": 0.0,
        "k_flap": 0.0,
        "tau_m": v["tau_m"],
        "rotor_speed_min": 0.0,
        "rotor_speed_max": float(np.ceil(rotor_speed_max(v))),
        "motor_noise_std": 0.0,
    }


def imu_values(fit):
    """The IMU FMU's biases: ``accel_bias0[1..3]`` fitted, ``gyro_bias0[1..3]`` from the rest."""
    v = fit.values
    accel = (v["accel_bias_x"], v["accel_bias_y"], v["accel_bias_z"])
    return {**fmu_parameters.indexed("accel_bias0", accel), **fmu_parameters.indexed("gyro_bias0", fit.gyro_bias)}


def esc_values(fit):
    """The PwmMotorMap FMU's parameters: the rotor count and the fitted map."""
    return {"num_rotors": fit.vehicle.num_rotors, **{name: fit.values.get(name, 0.0) for name in PWM_MAP}}


def system_values(fit):
    """``{component.variable: value}`` of ``ssp/crazyflie_pwm.ssd``'s components ``esc``, ``motors``, ``vehicle``."""
    params = quad_params(fit)
    sets = {
        "esc": esc_values(fit),
        "motors": fmu_parameters.motors(params),
        "vehicle": fmu_parameters.multirotor(params),
    }
    return {f"{component}.{name}": value for component, values in sets.items() for name, value in values.items()}


def paths(out):
    """The files :func:`write_parameter_sets` writes for ``out`` (``fitted.ssv``).

    ``system`` (``out``), ``vehicle``, ``motors``, ``imu`` and ``report`` (the JSON record).
    """
    out = Path(out)
    if out.suffix != ".ssv":
        raise UserError(f"--out {out}: a parameter set's name ends in .ssv")
    stem = out.with_suffix("")
    return {
        "system": out,
        "vehicle": stem.with_name(stem.name + "_vehicle.ssv"),
        "motors": stem.with_name(stem.name + "_motors.ssv"),
        "imu": stem.with_name(stem.name + "_imu.ssv"),
        "report": stem.with_suffix(".json"),
    }


def write_parameter_sets(fit, out):
    """Write the fit's parameter sets and its JSON record; return :func:`paths`."""
    from ..cosim.ssv import write_ssv

    files = paths(out)
    params = quad_params(fit)
    name = files["system"].stem
    write_ssv(parameter_set(name, system_values(fit)), files["system"])
    write_ssv(parameter_set(f"{name}_vehicle", fmu_parameters.multirotor(params)), files["vehicle"])
    write_ssv(parameter_set(f"{name}_motors", fmu_parameters.motors(params)), files["motors"])
    write_ssv(parameter_set(f"{name}_imu", imu_values(fit)), files["imu"])
    record = {
        "vehicle": {"mass": fit.vehicle.mass, "k_eta": fit.vehicle.k_eta, "Izz": fit.vehicle.Izz},
        "rotor_pos": [list(r) for r in fit.vehicle.rotor_pos],
        "rotor_directions": list(fit.vehicle.rotor_directions),
        "values": fit.values,
        "std": fit.std,
        "units": {p.name: p.unit for p in model.PARAMETERS},
        "at_bound": fit.at_bound,
        "logs": fit.logs,
        "rows": fit.rows,
        "gyro_bias": [float(b) for b in fit.gyro_bias],
        "held": fit.held,
        "std_iid": fit.std_iid,
        "flights": fit.flights,
    }
    files["report"].write_text(json.dumps(record, indent=2) + "\n")
    return files


def read_fit(path):
    """The :class:`~.fit.Fit` recorded beside ``path`` (``fitted.ssv`` -> ``fitted.json``)."""
    from .fit import Fit

    report = paths(path)["report"]
    if not report.is_file():
        raise UserError(f"{path}: no fit record {report.name} beside it (written by rotorfmu calibrate)")
    try:
        record = json.loads(report.read_text())
        vehicle = model.Vehicle(
            mass=record["vehicle"]["mass"],
            k_eta=record["vehicle"]["k_eta"],
            Izz=record["vehicle"]["Izz"],
            rotor_pos=tuple(tuple(r) for r in record["rotor_pos"]),
            rotor_directions=tuple(record["rotor_directions"]),
        )
        values = {name: float(record["values"][name]) for name in model.NAMES}
    except (KeyError, TypeError, ValueError) as error:
        raise UserError(f"{report}: not a fit record ({error})") from None
    return Fit(
        vehicle=vehicle,
        values=values,
        std=record.get("std", {}),
        at_bound=record.get("at_bound", []),
        logs=record.get("logs", []),
        rows=record.get("rows", 0),
        gyro_bias=np.array(record.get("gyro_bias", [0.0, 0.0, 0.0])),
        held=record.get("held", {}),
        std_iid=record.get("std_iid", {}),
        flights=record.get("flights", {}),
    )
