"""Replay a real flight on a fitted vehicle: its accelerometer row by row, and open-loop flights ahead.

For every row the model of :mod:`.model` gives the body-frame specific force from the
logged PWM, battery voltage and motion-capture state. For the position ahead, the
PWM-driven plant ``ssp/crazyflie_pwm.ssd`` (the PwmMotorMap, Motors and Multirotor
FMUs) runs with the fitted set (``fitted.ssv``) from the row's state (position,
velocity, attitude, body rates, the model's rotor speeds) for ``horizon`` seconds,
open loop: at each point its inputs ``esc.pwm[i]`` and ``esc.vbat`` are set to the logged
PWM and voltage of the row at or before that time and carried through the system
(:meth:`~rotorfmu.cosim.master.Master.resolve`) before the step from it.
"""

import numpy as np

from ..errors import UserError
from ..models.motors import PWM_FULL_SCALE
from . import model, parameters

COLUMNS = ("accel", "accel_measured", "x_pred", "x_measured")
POSITION = ("vehicle.x[1]", "vehicle.x[2]", "vehicle.x[3]")
SYSTEM = "crazyflie_pwm.ssd"


def system_parameters(files):
    """``{"component.name": value}`` of the fitted system set (:func:`.parameters.paths`' ``system``)."""
    from ..cosim.ssv import read_ssv

    return read_ssv(files["system"]).as_dict()


def load_pwm_plant(resolve_fmu=None):
    """``ssp/crazyflie_pwm.ssd`` loaded, its FMUs built on demand (or resolved by ``resolve_fmu``)."""
    from ..cosim.system import load_system
    from ..paths import systems_dir
    from ..provision import build_on_demand

    return load_system(systems_dir() / SYSTEM, resolve_fmu=resolve_fmu or build_on_demand)


def start_values(log, k, speeds):
    """The plant's initial state at row ``k``: the logged position, velocity, attitude, body rates, ``speeds``."""
    start = {}
    for i in range(3):
        start[f"vehicle.x0[{i + 1}]"] = float(log.position[k, i])
        start[f"vehicle.v0[{i + 1}]"] = float(log.velocity[k, i])
        start[f"vehicle.w0[{i + 1}]"] = float(log.body_rates[k, i])
    for i in range(4):
        start[f"vehicle.q0[{i + 1}]"] = float(log.attitude[k, i])
    for i, speed in enumerate(speeds):
        start[f"motors.rotor_speeds0[{i + 1}]"] = float(speed)
    return start


def held_rows(log, k, steps, h):
    """The log row at or before each of the ``steps`` communication points from row ``k`` on."""
    times = log.time[k] + np.arange(steps) * h + 1e-9
    return k + np.searchsorted(log.time[k:], times, side="right") - 1


def open_loop(fit, files, log, horizon, rows, system=None):
    """Position (len(rows), 3) ``horizon`` s after each start row, flying the PWM-driven plant open loop.

    Parameters
    ----------
    fit : Fit
        Its rotor positions (about its centre of mass) override the set's: a fit
        trimmed on the flight flies its own centre of mass.
    files : dict
        :func:`.parameters.paths` of the fitted sets.
    log : FlightLog
    horizon : float
        Seconds ahead (a whole number of the system's steps).
    rows : sequence of int
        Start rows.
    system : rotorfmu.cosim.system.System, optional
        Default :func:`load_pwm_plant` (``ssp/crazyflie_pwm.ssd``).
    """
    from ..cosim.master import Master

    system = system or load_pwm_plant()
    h = system.step_size
    steps = int(round(horizon / h))
    if steps < 1 or abs(steps * h - horizon) > 1e-9:
        raise UserError(f"--horizon {horizon:g}: not a positive whole number of steps of {h:g} s")
    # the set's values, with the rotor positions about the Fit's own centre of mass (a flight's, after fit.trim)
    base = system_parameters(files)
    base.update({k: v for k, v in parameters.system_values(fit).items() if k.startswith("vehicle.rotor_pos[")})
    _, _, speeds = model.predict(fit.vehicle, fit.values, log)
    counts = log.pwm * PWM_FULL_SCALE
    n = fit.vehicle.num_rotors
    inputs = [f"esc.pwm[{i + 1}]" for i in range(n)] + ["esc.vbat"]
    out = np.full((len(rows), 3), np.nan)
    for a, k in enumerate(rows):
        with Master(system, parameters={**base, **start_values(log, k, speeds[k])}, record=POSITION) as master:
            drive = master.accessor(inputs)
            for row in held_rows(log, k, steps, h):
                drive.set([*counts[row], log.battery_voltage[row]])
                master.resolve()  # the map's commands reach the motors at this point, not the next
                master.step()
            out[a] = [master.get(name) for name in POSITION]
    return out


def replay(fit, files, log, horizon=0.5, every=1):
    """The replay table of ``log``: ``{column: ndarray}`` with ``time`` and :data:`COLUMNS` (N, 3).

    ``x_pred`` is computed from every ``every``-th flying row whose horizon stays within
    the flight (NaN elsewhere); ``x_measured`` is the logged position ``horizon`` later.
    """
    accel, _, _ = model.predict(fit.vehicle, fit.values, log)
    ahead = np.searchsorted(log.time, log.time + horizon - 1e-6)
    inside = ahead < len(log)
    flying = log.flying
    starts = np.flatnonzero(inside & flying & flying[np.minimum(ahead, len(log) - 1)])[:: int(every)]
    x_pred = np.full((len(log), 3), np.nan)
    x_pred[starts] = open_loop(fit, files, log, horizon, starts)
    x_measured = np.full((len(log), 3), np.nan)
    x_measured[inside] = log.position[ahead[inside]]
    return {"time": log.time, "accel": accel, "accel_measured": log.accel, "x_pred": x_pred, "x_measured": x_measured}


def errors(table, log):
    """Per-axis accelerometer RMSE on the flying rows (3,) and the RMS position error of the open-loop flights (m)."""
    flying = log.flying
    accel = np.sqrt(np.mean((table["accel"][flying] - table["accel_measured"][flying]) ** 2, axis=0))
    done = np.all(np.isfinite(table["x_pred"]), axis=1)
    miss = np.sum((table["x_pred"][done] - table["x_measured"][done]) ** 2, axis=1)
    return accel, float(np.sqrt(np.mean(miss))) if done.any() else float("nan")


def write_csv(table, path):
    """The replay table as CSV: ``time``, then ``accel``, ``accel_measured``, ``x_pred``, ``x_measured`` [1..3]."""
    names = ["time"] + [f"{c}[{i}]" for c in COLUMNS for i in (1, 2, 3)]
    data = np.column_stack([table["time"]] + [table[c] for c in COLUMNS])
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.9g")
