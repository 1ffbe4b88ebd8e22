"""Leave one out over the four NanoBench flights: the README's calibration table.

For each flight: fit the other three at once (every ``--every``-th flying row), trim the
held-out flight on its takeoff (``fit.trim``: its centre of mass and accelerometer x, y
bias from its first 2 s airborne), then replay it as ``rotorfmu replay`` does: the
accelerometer RMSE per axis on its flying rows and the RMS position error ``--horizon``
seconds ahead, flown open loop by the PWM-driven plant FMUs from every ``--starts``-th
row. Beside it the constant-velocity guess x + H v from the same rows, RotorPy's
default Crazyflie's accelerometer ("before"), and the same errors on the rows after the
takeoff window the trim saw (so no row of the held-out flight scores a fit made on it).

    python benchmarks/calibration_leave_one_out.py [--only circle,oval] [--every 8] [--starts 50]

About 5 min per held-out flight on a loaded 2-core machine (the fit; the replay ~20 s).
"""

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from rotorfmu.calibration import fit, logs, model, parameters, replay, report

DATA = Path(__file__).resolve().parent.parent / "tests" / "data" / "nanobench"
FLIGHTS = {
    "circle": "B2_circle_fast_rep2",
    "figure-eight": "B3_figure8_fast_rep2",
    "helix": "B5_helix_fast_rep2",
    "oval": "B7_oval_fast_rep2",
}


def held_out(name, flights, every, starts, horizon):
    """One row of the table: the fit on the others, the held-out flight's errors."""
    others = [log for key, log in flights.items() if key != name]
    log = flights[name]
    started = time.perf_counter()
    fitted = fit.fit(others, every=every)
    trimmed = fit.trim(fitted, log)
    seconds = time.perf_counter() - started
    with tempfile.TemporaryDirectory() as folder:
        files = parameters.write_parameter_sets(trimmed, Path(folder) / "fitted.ssv")
        table = replay.replay(trimmed, files, log, horizon=horizon, every=starts)
    accel, position = replay.errors(table, log)
    done = np.all(np.isfinite(table["x_pred"]), axis=1)
    guess = log.position[done] + horizon * log.velocity[done]
    constant_velocity = float(np.sqrt(np.mean(np.sum((guess - table["x_measured"][done]) ** 2, axis=1))))
    before = report.accel_rmse(fitted.vehicle, model.as_dict(model.start_vector()), log)
    later = np.arange(len(log)) >= trim_window_end(log)
    flying = log.flying & later
    accel_later = np.sqrt(np.mean((table["accel"][flying] - table["accel_measured"][flying]) ** 2, axis=0))
    done_later = done & later
    miss_later = np.sum((table["x_pred"][done_later] - table["x_measured"][done_later]) ** 2, axis=1)
    return {
        "accel": accel,
        "before_z": float(before[2]),
        "position": position,
        "constant_velocity": constant_velocity,
        "starts": int(done.sum()),
        "fit_seconds": seconds,
        "fitted": fitted,
        "trim": trimmed.flights[log.name],
        "accel_later": accel_later,
        "position_later": float(np.sqrt(np.mean(miss_later))),
    }


def trim_window_end(log):
    """The first row after the rows :func:`rotorfmu.calibration.fit.trim` fits on."""
    first = log.time[np.flatnonzero(log.flying)[0]]
    return int(np.searchsorted(log.time, first + fit.TRIM_SECONDS)) + model.WINDOW + 1


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", default=",".join(FLIGHTS), help="held-out flights, comma separated")
    parser.add_argument("--every", type=int, default=8, help="fit every N-th flying row (default 8)")
    parser.add_argument("--starts", type=int, default=50, help="open-loop flights from every N-th row (default 50)")
    parser.add_argument("--horizon", type=float, default=0.5)
    args = parser.parse_args()
    flights = {key: logs.read_log(DATA / f"{stem}.csv.gz") for key, stem in FLIGHTS.items()}
    print(
        "| held out | accel x | accel y | accel z (before) | 0.5 s position | constant-velocity guess "
        "| after the takeoff window: accel x, y, z; position |"
    )
    print("|---|---|---|---|---|---|---|")
    for name in args.only.split(","):
        row = held_out(name, flights, args.every, args.starts, args.horizon)
        x, y, z = row["accel"]
        print(
            f"| {name} | {x:.3f} | {y:.3f} | {z:.3f} ({row['before_z']:.1f}) | {row['position']:.3f} m "
            f"| {row['constant_velocity']:.3f} m "
            f"| {', '.join(f'{a:.3f}' for a in row['accel_later'])}; {row['position_later']:.3f} m |",
            flush=True,
        )
        v, s = row["fitted"].values, row["fitted"].std
        shown = ("pwm_delay", "tau_m", "com_z", "Ixx", "Iyy", "k_d", "k_pwm_volt")
        print(
            f"<!-- {name}: fit {row['fit_seconds']:.0f} s, {row['starts']} starts; "
            + ", ".join(f"{k} {v[k]:.3g} +- {s[k]:.2g}" for k in shown)
            + f"; trim {', '.join(f'{k} {t:.3g}' for k, t in row['trim'].items())} -->",
            flush=True,
        )


if __name__ == "__main__":
    main()
