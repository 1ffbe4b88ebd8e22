"""Tune the wind UKF's noise on the tuning seeds 1000 + i, never on the evaluation seeds 0 + i.

Runs the protocol (:func:`rotorfmu.estimation.wind_ukf_trial`) for a small grid of
(Q_wind, R_accel) with the other entries of ``TUNING`` fixed, and prints per setting
the fraction of per-axis RMSEs under 0.5 m/s and the mean RMSE per axis::

    python benchmarks/tune_wind_ukf.py --trials 20 --vehicle hummingbird crazyflie

and, for the filter's model under a mismatch (issue 16), e.g. whether the calibration
should fit k_eta::

    python benchmarks/tune_wind_ukf.py --gusts rotorpy --mismatch 0 0.05 0.1 --fit-thrust off on \
        --q-wind 2e-3 --r-accel 1e-4
"""

import argparse
import functools
import itertools
import time

import numpy as np

from rotorfmu.estimation import run_study, wind_ukf_trial
from rotorfmu.estimation.report import summary
from rotorfmu.estimation.wind_study import TUNING

TUNING_SEED = 1000


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--vehicle", nargs="+", default=["hummingbird", "crazyflie"])
    parser.add_argument("--q-wind", type=float, nargs="+", default=[2e-4, 1e-3, 2e-3, 5e-3, 2e-2])
    parser.add_argument("--r-accel", type=float, nargs="+", default=[1e-4, 4e-4])
    parser.add_argument("--gusts", default="mil-f-8785c", help="mil-f-8785c (default) or rotorpy")
    parser.add_argument("--mismatch", type=float, nargs="+", default=[0.0])
    parser.add_argument("--fit-thrust", nargs="+", choices=["off", "on"], default=["off"])
    args = parser.parse_args()
    print(f"tuning seeds {TUNING_SEED} .. {TUNING_SEED + args.trials - 1}, {args.workers} workers, {args.gusts} gusts")
    for vehicle, mismatch, fit in itertools.product(args.vehicle, args.mismatch, args.fit_thrust):
        for q_wind, r_accel in itertools.product(args.q_wind, args.r_accel):
            tuning = {**TUNING, "Q_wind": q_wind, "R_accel": r_accel}
            start = time.perf_counter()
            trial = functools.partial(
                wind_ukf_trial,
                vehicle=vehicle,
                tuning=tuning,
                gusts=args.gusts,
                mismatch=mismatch,
                fit_thrust=fit == "on",
            )
            frame = run_study(
                trial,
                args.trials,
                TUNING_SEED,
                workers=args.workers,
                progress=False,
            )
            s = summary(frame)
            ok = frame[frame.status == "ok"]
            worst = float(np.max(ok[["rmse_x", "rmse_y", "rmse_z"]].to_numpy())) if len(ok) else float("nan")
            print(
                f"{vehicle:12s} mismatch {mismatch:4.2f} fit k_eta {fit:3s} "
                f"Q_wind {q_wind:7.1e} R_accel {r_accel:7.1e}: "
                f"{100 * s['fraction_under']:5.1f} % < 0.5 m/s, mean RMSE "
                + " ".join(f"{a} {m:.4f}" for a, m in s["mean"].items())
                + f", worst {worst:.3f}, failed {s['failed']}  ({time.perf_counter() - start:.0f} s)",
                flush=True,
            )


if __name__ == "__main__":
    main()
