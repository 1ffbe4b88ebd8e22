"""Benchmark: the paper's circle through RotorPy's front end, rotorfmu against RotorPy 3.0.0.

Run: python benchmarks/bench_environment.py [--repeat 5] [--no-fidelity]

One script, written once against a namespace of classes, is run with rotorpy's and
with rotorfmu's (a script ported by its imports): Crazyflie, SE(3) control, circle of
radius 1.5 m at 2.5 m/s from x0 = [1.5, 0, 0], v0 = [0, 2.5, 0], hover rotor speeds,
aero on, default (noisy) sensors, 10 s at 100 Hz.

Speed: wall time of ``Environment(...)`` plus ``run(t_final=10)``, RotorPy with its
default integrator (the default script), rotorfmu with its FMUs already built; the two
alternate, after one warm-up run each; medians of ``--repeat`` runs. Target ratio
<= 0.25.

Fidelity: rotorfmu's positions against RotorPy's at RK45 rtol 1e-10, atol 1e-12;
target at most 1e-4 m at every sample.
"""

import argparse
import statistics
import time
import types

import numpy as np

FREQ = 2.5 / (2 * np.pi * 1.5)
SPEED_TARGET = 0.25
FIDELITY_TARGET = 1e-4


def rotorpy_namespace():
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.environments import Environment
    from rotorpy.trajectories.circular_traj import ThreeDCircularTraj
    from rotorpy.vehicles.crazyflie_params import quad_params as crazyflie
    from rotorpy.vehicles.multirotor import Multirotor

    return types.SimpleNamespace(**locals())


def rotorfmu_namespace():
    from rotorfmu import Environment, Multirotor, SE3Control
    from rotorfmu.trajectories import ThreeDCircularTraj
    from rotorfmu.vehicles import crazyflie

    return types.SimpleNamespace(**locals())


def circle(ns, integrator_kwargs=None):
    """The benchmark script; returns the results dict."""
    p = ns.crazyflie
    hover = np.sqrt(p["mass"] * 9.81 / (4 * p["k_eta"]))
    x0 = {
        "x": np.array([1.5, 0, 0]),
        "v": np.array([0, 2.5, 0]),
        "q": np.array([0, 0, 0, 1]),
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(4, hover),
    }
    extra = {} if integrator_kwargs is None else {"integrator_kwargs": integrator_kwargs}
    env = ns.Environment(
        vehicle=ns.Multirotor(p, initial_state=x0, aero=True, **extra),
        controller=ns.SE3Control(p),
        trajectory=ns.ThreeDCircularTraj(
            center=np.array([0, 0, 0]), radius=np.array([1.5, 1.5, 0]), freq=np.array([FREQ, FREQ, 0])
        ),
        sim_rate=100,
    )
    return env.run(t_final=10)


def timed(ns):
    start = time.perf_counter()
    circle(ns)
    return time.perf_counter() - start


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="timed runs of each (default 5, at least 3)")
    parser.add_argument("--no-fidelity", action="store_true", help="skip the tight-tolerance RotorPy reference run")
    args = parser.parse_args(argv)
    theirs, ours = rotorpy_namespace(), rotorfmu_namespace()

    start = time.perf_counter()
    circle(ours)  # builds missing FMUs, extracts them, loads the system once per process
    first = time.perf_counter() - start
    circle(theirs)
    times = {"rotorpy": [], "rotorfmu": []}
    for _ in range(max(3, args.repeat)):
        times["rotorpy"].append(timed(theirs))
        times["rotorfmu"].append(timed(ours))
    median = {k: statistics.median(v) for k, v in times.items()}
    ratio = median["rotorfmu"] / median["rotorpy"]
    print(f"paper circle, Environment(...) + run(t_final=10), medians of {len(times['rotorpy'])} alternating runs")
    print(
        f"  rotorpy 3.0.0 (default script):  {median['rotorpy']:.3f} s  "
        f"({', '.join(f'{t:.3f}' for t in times['rotorpy'])})"
    )
    print(
        f"  rotorfmu (FMUs built):           {median['rotorfmu']:.3f} s  "
        f"({', '.join(f'{t:.3f}' for t in times['rotorfmu'])}); first in the process {first:.3f} s"
    )
    print(f"  ratio {ratio:.3f}; target <= {SPEED_TARGET}: {'met' if ratio <= SPEED_TARGET else 'MISSED'}")
    ok = ratio <= SPEED_TARGET

    if not args.no_fidelity:
        reference = circle(theirs, {"method": "RK45", "rtol": 1e-10, "atol": 1e-12})
        result = circle(ours)
        n = len(result["time"])
        error = np.linalg.norm(result["state"]["x"] - reference["state"]["x"][:n], axis=1).max()
        print(
            f"  max |x - x_rotorpy(rtol 1e-10)| over {n} samples: {error:.2e} m; target <= {FIDELITY_TARGET:g}: "
            f"{'met' if error <= FIDELITY_TARGET else 'MISSED'}"
        )
        ok = ok and error <= FIDELITY_TARGET
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
