"""Monte Carlo on dask: wind-UKF trials one by one and as fleets, on 1 and 2 workers; the UKF's cost per step.

    python benchmarks/bench_montecarlo.py [--trials 20] [--share 16] [--repeats 3] [--vehicle hummingbird]

1. A worker's share (``--share`` trials, in this process): the trials one by one
   (``wind_ukf_trial(seed, fmus="native")``, each flight its own master) against the same
   trials as one batch (``wind_ukf_trials``: the calibration flights as one fleet, then
   the hovers), ``--repeats`` times side by side; the median ratio, and the largest
   relative difference between the two paths' rows.
2. Whole studies (``rotorfmu montecarlo``'s ``run_study``) of ``--trials`` trials on 2 local
   workers: native one by one, native batched (the CLI's default) and, on a quarter of
   the trials, the pythonfmu FMUs one by one (the study before issue 22); each wall time is
   the whole call (the LocalCluster's start, the trials, the shutdown), as a user sees it.
3. 1 against 2 workers on the batched study: the same table (trial i uses seed S + i).
4. The UKF's cost, twice: the filter's equations alone (``WindUKF.step``), and in the loop,
   as the difference between a 10 s hover with and without the estimator.
"""

import argparse
import functools
import os
import time

import numpy as np

from rotorfmu import Environment, Multirotor, SE3Control, vehicles
from rotorfmu.estimation import WindUkfTrial, run_study, wind_ukf_trial, wind_ukf_trials
from rotorfmu.estimation.calibrate import hover_state
from rotorfmu.estimation.wind_study import TUNING
from rotorfmu.estimators import WindUKF
from rotorfmu.frontend.system import fmu_paths
from rotorfmu.models.multirotor import MultirotorParams, hover_rotor_speed
from rotorfmu.models.wind_estimation import WindUKF as FilterEquations
from rotorfmu.trajectories import HoverTraj
from rotorfmu.wind import DrydenGust


def share_times(share, vehicle, repeats, seed=0):
    """``(one-by-one times, batch times, largest relative row difference)`` for ``share`` trials in this process."""
    seeds = list(range(seed, seed + share))
    wind_ukf_trials(seeds[:2], vehicle=vehicle, fmus="native")  # load the systems, compile the fleet once
    ones, batches, worst = [], [], 0.0
    for _ in range(repeats):
        start = time.perf_counter()
        alone = [wind_ukf_trial(s, vehicle=vehicle, fmus="native") for s in seeds]
        ones.append(time.perf_counter() - start)
        start = time.perf_counter()
        batched = wind_ukf_trials(seeds, vehicle=vehicle, fmus="native")
        batches.append(time.perf_counter() - start)
        for a, b in zip(alone, batched):
            for key, value in a.items():
                if isinstance(value, float) and value != 0:
                    worst = max(worst, abs(b[key] - value) / abs(value))
    return ones, batches, worst


def study_time(trial, trials, workers, seed=0):
    start = time.perf_counter()
    frame = run_study(trial, trials, seed, workers=workers, progress=False)
    return time.perf_counter() - start, frame


def study_times(trials, vehicle, repeats):
    """Median wall times of whole studies on 2 workers: native one by one, native batched, pythonfmu one by one."""
    alone = functools.partial(wind_ukf_trial, vehicle=vehicle, fmus="native")
    batched = WindUkfTrial(vehicle=vehicle, fmus="native")
    times = {"alone": [], "batched": []}
    for _ in range(repeats):
        times["alone"].append(study_time(alone, trials, 2)[0])
        times["batched"].append(study_time(batched, trials, 2)[0])
    python = max(2, trials // 4)
    times["pythonfmu"] = [study_time(functools.partial(wind_ukf_trial, vehicle=vehicle), python, 2)[0]]
    per_trial = {k: float(np.median(v)) / (python if k == "pythonfmu" else trials) for k, v in times.items()}
    return times, per_trial, python


def workers_same(trials, vehicle):
    """1 against 2 workers, batched: wall times and whether the tables (wall_time aside) are the same."""
    batched = WindUkfTrial(vehicle=vehicle, fmus="native")
    (one, a), (two, b) = study_time(batched, trials, 1), study_time(batched, trials, 2)
    return one, two, a.drop(columns="wall_time").equals(b.drop(columns="wall_time"))


def filter_cost(vehicle, steps=3000):
    params = MultirotorParams.from_quad_params(vehicles.get(vehicle))
    omega = [hover_rotor_speed(params)] * params.num_rotors
    ukf = FilterEquations(params, 0.01, **{k: v for k, v in TUNING.items() if k not in ("wind0",)})
    gen = np.random.default_rng(0)
    noise = gen.normal(scale=0.01, size=(steps, 6)).tolist()  # floats, as the FMU gets them
    start = time.perf_counter()
    for k in range(steps):
        n = noise[k]
        ukf.step((0.01, -0.02, 0.1, 0.995), (0.05, -0.02, 0.01), omega, n[:3], (0.1 + n[3], -0.2 + n[4], 9.81 + n[5]))
    return (time.perf_counter() - start) / steps


def loop_cost(vehicle, repeats=3):
    qp = vehicles.get(vehicle)
    times = {}
    for label, estimator in (("without", None), ("with", WindUKF(qp, **TUNING))):
        env = Environment(
            vehicle=Multirotor(qp, initial_state=hover_state(qp)),
            controller=SE3Control(qp),
            trajectory=HoverTraj(),
            wind_profile=DrydenGust(dt=0.01, avg_wind=[1, 2, 0], sig_wind=[0.8, 0.8, 0.8]),
            estimator=estimator,
        )
        env.run(t_final=1, seed=0)  # load the system once
        best = float("inf")
        for _ in range(repeats):
            start = time.perf_counter()
            env.run(t_final=10, seed=1)
            best = min(best, time.perf_counter() - start)
        times[label] = best
    return times


def main():
    parser = argparse.ArgumentParser(description="wind-UKF Monte Carlo: one by one vs fleets; 1 vs 2 workers")
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--share", type=int, default=16)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--vehicle", default="hummingbird")
    args = parser.parse_args()
    fmu_paths()
    print(f"{os.cpu_count()} cores; wind-UKF protocol ({args.vehicle}, seeds 0..), load {os.getloadavg()[0]:.1f}")
    ones, batches, worst = share_times(args.share, args.vehicle, args.repeats)
    ratios = [a / b for a, b in zip(ones, batches)]
    print(
        f"a share of {args.share} trials in one process: one by one {np.median(ones):.2f} s, as fleets "
        f"{np.median(batches):.2f} s: median ratio {np.median(ratios):.2f}x "
        f"({', '.join(f'{r:.2f}' for r in ratios)}); rows agree to {worst:.1e} (relative)"
    )
    times, per_trial, python = study_times(args.trials, args.vehicle, args.repeats)
    print(f"studies on 2 workers, set-up included (median of {args.repeats}; pythonfmu: {python} trials, once):")
    for label, what in (
        ("pythonfmu", "pythonfmu FMUs, one by one (before)"),
        ("alone", "native FMUs, one by one"),
        ("batched", "native FMUs, shares as fleets (default)"),
    ):
        ratio = per_trial["pythonfmu"] / per_trial[label]
        print(f"  {what:40s}: {1e3 * per_trial[label]:8.0f} ms per trial   {ratio:6.1f}x the pythonfmu study")
    print(f"  batched against native one by one: {per_trial['alone'] / per_trial['batched']:.2f}x")
    one, two, same = workers_same(args.trials, args.vehicle)
    print(f"batched, 1 worker {one:.1f} s, 2 workers {two:.1f} s: speed-up {one / two:.2f}x (tables identical: {same})")
    per_step = filter_cost(args.vehicle)
    loop = loop_cost(args.vehicle)
    print(f"UKF equations: {1e3 * per_step:.3f} ms per step (correct + predict, 2 x 13 sigma points)")
    print(
        f"10 s hover at 100 Hz: {loop['without']:.3f} s without the estimator, {loop['with']:.3f} s with it: "
        f"{1e3 * (loop['with'] - loop['without']) / 1000:.3f} ms per step for the WindUKF FMU in the loop"
    )


if __name__ == "__main__":
    main()
