"""Monte Carlo on dask: 20 wind-UKF trials on 1 and on 2 local workers, and the UKF's cost per step.

    python benchmarks/bench_montecarlo.py [--trials 20] [--vehicle hummingbird]

Each wall time is the whole ``run_study`` call: the LocalCluster's start, the trials
(each worker loads the FMUs on its first trial) and the shutdown, as a user sees it.
The two runs must give the same table (trial i uses seed S + i whatever the worker count).
The UKF's cost is measured twice: the filter's equations alone (``WindUKF.step``), and
in the loop, as the difference between a 10 s hover with and without the estimator.
"""

import argparse
import functools
import os
import time

import numpy as np

from rotorfmu import Environment, Multirotor, SE3Control, vehicles
from rotorfmu.estimation import run_study, wind_ukf_trial
from rotorfmu.estimation.calibrate import hover_state
from rotorfmu.estimation.wind_study import TUNING
from rotorfmu.estimators import WindUKF
from rotorfmu.frontend.system import fmu_paths
from rotorfmu.models.multirotor import MultirotorParams, hover_rotor_speed
from rotorfmu.models.wind_estimation import WindUKF as FilterEquations
from rotorfmu.trajectories import HoverTraj
from rotorfmu.wind import DrydenGust


def study_times(trials, vehicle, seed=0):
    trial = functools.partial(wind_ukf_trial, vehicle=vehicle)
    frames, times = {}, {}
    for workers in (1, 2):
        start = time.perf_counter()
        frames[workers] = run_study(trial, trials, seed, workers=workers, progress=False)
        times[workers] = time.perf_counter() - start
    same = frames[1].drop(columns="wall_time").equals(frames[2].drop(columns="wall_time"))
    return times, same, frames[2]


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
    parser = argparse.ArgumentParser(description="wind-UKF Monte Carlo: 1 vs 2 workers; UKF cost per step")
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--vehicle", default="hummingbird")
    args = parser.parse_args()
    fmu_paths()
    print(f"{os.cpu_count()} cores; {args.trials} trials of the wind-UKF protocol ({args.vehicle}, seeds 0..)")
    times, same, frame = study_times(args.trials, args.vehicle)
    print(f"  1 worker : {times[1]:6.1f} s")
    print(
        f"  2 workers: {times[2]:6.1f} s   speed-up {times[1] / times[2]:.2f}x   "
        f"(tables identical: {same}; mean trial {frame['wall_time'].mean():.2f} s)"
    )
    per_step = filter_cost(args.vehicle)
    loop = loop_cost(args.vehicle)
    print(f"UKF equations: {1e3 * per_step:.3f} ms per step (correct + predict, 2 x 13 sigma points)")
    print(
        f"10 s hover at 100 Hz: {loop['without']:.3f} s without the estimator, {loop['with']:.3f} s with it: "
        f"{1e3 * (loop['with'] - loop['without']) / 1000:.3f} ms per step for the WindUKF FMU in the loop"
    )


if __name__ == "__main__":
    main()
