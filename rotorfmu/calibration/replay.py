"""Replay a real flight on a fitted vehicle: its accelerometer row by row, and open-loop flights ahead.

For every row the model of :mod:`.model` gives the body-frame specific force from the
logged PWM, battery voltage and motion-capture state. For the position ahead, the
plant system ``ssp/quadrotor_plant.ssd`` (the Multirotor and Motors FMUs) runs with the
fitted parameter sets from the row's state (position, velocity, attitude, body rates,
the model's rotor speeds) for ``horizon`` seconds, open loop: each step its motors are
commanded the speed the PWM map gives for the logged PWM and voltage of the row at or
before that time.
"""

import numpy as np

from ..errors import UserError
from ..models.motors import pwm_speed_command
from . import model

COLUMNS = ("accel", "accel_measured", "x_pred", "x_measured")


def plant_parameters(files):
    """``{"vehicle.name": value, "motors.name": value}`` of the fitted sets (:func:`.parameters.paths`)."""
    from ..cosim.ssv import read_ssv

    values = {f"vehicle.{k}": v for k, v in read_ssv(files["vehicle"]).as_dict().items()}
    values.update({f"motors.{k}": v for k, v in read_ssv(files["motors"]).as_dict().items()})
    return values


def commands(fit, log):
    """The PWM map's speed command (N, n) of every row."""
    v = fit.values
    return np.array(
        [
            [pwm_speed_command(float(u), float(V), v["omega_0"], v["k_pwm"], v["k_pwm_volt"]) for u in row]
            for row, V in zip(log.pwm, log.battery_voltage)
        ]
    )


def open_loop(fit, files, log, horizon, rows, system=None):
    """Position (len(rows), 3) ``horizon`` s after each start row, flying the plant FMUs open loop.

    Parameters
    ----------
    fit : Fit
    files : dict
        :func:`.parameters.paths` of the fitted sets.
    log : FlightLog
    horizon : float
        Seconds ahead (a whole number of the system's steps).
    rows : sequence of int
        Start rows.
    """
    from ..cosim.master import Master
    from ..cosim.system import load_system
    from ..paths import systems_dir
    from ..provision import build_on_demand

    system = system or load_system(systems_dir() / "quadrotor_plant.ssd", resolve_fmu=build_on_demand)
    h = system.step_size
    steps = int(round(horizon / h))
    if steps < 1 or abs(steps * h - horizon) > 1e-9:
        raise UserError(f"--horizon {horizon:g}: not a positive whole number of steps of {h:g} s")
    base = plant_parameters(files)
    _, _, speeds = model.predict(fit.vehicle, fit.values, log)
    command = commands(fit, log)
    n = fit.vehicle.num_rotors
    out = np.full((len(rows), 3), np.nan)
    for a, k in enumerate(rows):
        start = dict(base)
        for i in range(3):
            start[f"vehicle.x0[{i + 1}]"] = float(log.position[k, i])
            start[f"vehicle.v0[{i + 1}]"] = float(log.velocity[k, i])
            start[f"vehicle.w0[{i + 1}]"] = float(log.body_rates[k, i])
        for i in range(4):
            start[f"vehicle.q0[{i + 1}]"] = float(log.attitude[k, i])
        for i in range(n):
            start[f"motors.rotor_speeds0[{i + 1}]"] = float(speeds[k, i])
        with Master(system, parameters=start, record=["vehicle.x[1]", "vehicle.x[2]", "vehicle.x[3]"]) as master:
            t0 = log.time[k]
            for j in range(steps):
                row = k + int(np.searchsorted(log.time[k:], t0 + j * h + 1e-9, side="right")) - 1
                for i in range(n):
                    master.set(f"motors.cmd_motor_speeds[{i + 1}]", float(command[row, i]))
                master.step()
            out[a] = [master.get(f"vehicle.x[{i + 1}]") for i in range(3)]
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
