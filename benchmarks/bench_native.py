"""Native FMUs against pythonfmu FMUs: cost per component-step and the paper's circle end to end.

Run: python benchmarks/bench_native.py [--steps 1000] [--repeats 5]

1. Cost per component-step (Gauss-Seidel, 7 components, 100 Hz), the same system on
   the pythonfmu FMUs (``ssp/quadrotor.ssd``) and on their native twins
   (``ssp/quadrotor_native.ssd``): through rotorfmu's master with its C sweep (one
   foreign call per step, the default) and with its Python loop, and through bare
   ctypes calls on fresh instances replaying the master's inputs
   (``bench_master.floor_loop``: one set per type, one doStep, one get of what the
   master reads).
2. End to end: ``Environment(...) + run(t_final=10)`` on the paper's circle
   (``bench_environment.circle``: Crazyflie, SE(3), radius 1.5 m at 2.5 m/s, default
   noisy sensors), RotorPy 3.0.0 with its default integrator against rotorfmu with
   ``fmus="pythonfmu"`` and ``fmus="native"``, FMUs built beforehand, one warm-up run
   each, medians of alternating runs. Target: native at most 0.03 of RotorPy's time.
   The native run is timed three times: as the master runs now (its own ctypes table,
   the library bound once per process, the C sweep), with its Python loop
   (``native, Python sweep``), and as it ran before both (``native, as before``:
   fmpy's ``FMU2Slave`` per instance, ``bench_master.Fmu2SlaveInstance``, the Python
   loop).
3. Where the native run's time goes: the stepping of part 1 over the flight's 1000
   steps, and the rest of the end-to-end time of part 2.
4. The master's set-up, ``Master(system)`` + ``initialize()`` + ``close()`` on both
   systems, with each way of loading (``bench_master.LOADERS``: fmpy's ``FMU2Slave``;
   our own loader with its per-process library table cleared first; with it kept), and
   ``load_system`` with the per-process model descriptions cleared and kept.
5. ``QuadrotorEnv.step`` (cmd_ctbr) in us per step, the former step (``Master.set`` and
   ``Master.get`` per variable, :func:`former_step`) against today's (batched accessors),
   alternating on the same environment.
"""

import argparse
import functools
import statistics
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import bench_environment as environment  # noqa: E402
import bench_master as master_bench  # noqa: E402

from rotorfmu.cosim import load_system  # noqa: E402

SSP = HERE.parent / "ssp"
TARGET = 0.03
FLIGHT_STEPS = 1000  # the circle: 10 s at 100 Hz


def per_component_step(path, steps, repeats):
    """Median costs in us per component-step: the master with its C sweep, with its Python loop, the floor."""
    system = load_system(path)
    n = len(system.components)
    log = master_bench.input_log(system, "gauss-seidel", steps)
    masters, pythons, floors = [], [], []
    for _ in range(repeats):
        elapsed, master = master_bench.master_loop(system, "gauss-seidel", steps, sweep="python")
        master.close()
        pythons.append(elapsed)
        elapsed, master = master_bench.master_loop(system, "gauss-seidel", steps, sweep="c")
        floors.append(master_bench.floor_loop(system, master, steps, log))
        master.close()
        masters.append(elapsed)
    scale = 1e6 / (steps * n)
    return tuple(statistics.median(t) * scale for t in (masters, pythons, floors))


BEFORE = "native, as before"  # FMUs loaded through fmpy's FMU2Slave, the Python sweep
PYTHON_SWEEP = "native, Python sweep"  # our loading, the Python sweep


def end_to_end(repeats):
    """Median wall times of the circle: RotorPy, rotorfmu on pythonfmu FMUs, on native FMUs (also loaded as before)."""
    python = environment.rotorfmu_namespace()
    native = environment.rotorfmu_namespace()
    native.Environment = functools.partial(native.Environment, fmus="native")
    runs = {
        "rotorpy": environment.rotorpy_namespace(),
        "pythonfmu": python,
        BEFORE: native,
        PYTHON_SWEEP: native,
        "native": native,
    }
    loading = {BEFORE: (master_bench.LOADERS[0], "python"), PYTHON_SWEEP: (master_bench.LOADERS[2], "python")}
    times = {name: [] for name in runs}
    for _name, ns in runs.items():
        environment.circle(ns)  # warm-up: imports, FMU builds, extraction
    for repeat in range(repeats):
        for name in list(runs) if repeat % 2 == 0 else list(runs)[::-1]:
            with master_bench.loader(*loading.get(name, (master_bench.LOADERS[2], "auto"))):
                start = time.perf_counter()
                environment.circle(runs[name])
                times[name].append(time.perf_counter() - start)
    return {name: statistics.median(t) for name, t in times.items()}


def former_step(env, action):
    """``QuadrotorEnv.step`` as it was: one ``Master.set`` per action input, a get and a set per carried value."""
    master = env._master
    for name, value in zip(env._inputs, env.rescale_action(action)):
        master.set(name, value)
    for source, target in env._carry:
        master.set(target, master.get(source))
    master.step(1, until=env._capture)
    env.k += 1
    env.t = env.k * env.t_step
    observation = env._observation()
    env.reward = float(env.reward_fn(observation, np.asarray(action)))
    status = env._exit()
    terminated = status is not None
    return observation, env.reward, terminated, not terminated and env.k >= env.max_steps, {"t": env.t}


def learning_steps(steps, repeats):
    """Median us per ``QuadrotorEnv.step`` (cmd_ctbr), the former step and today's, pythonfmu and native FMUs."""
    from bench_learning import actions

    from rotorfmu.learning import QuadrotorEnv

    sequence = actions(steps, 1, 4)[:, 0]
    out = {}
    for fmus in ("pythonfmu", "native"):
        env = QuadrotorEnv(control_mode="cmd_ctbr", max_time=1000, fmus=fmus)
        times = {"former": [], "accessors": []}
        for repeat in range(repeats + 1):
            for kind in times if repeat % 2 else list(times)[::-1]:
                step = env.step if kind == "accessors" else functools.partial(former_step, env)
                env.reset(seed=0, options={"initial_states": "deterministic"})
                start = time.perf_counter()
                for a in sequence:
                    step(a)
                if repeat:
                    times[kind].append((time.perf_counter() - start) / steps * 1e6)
        env.close()
        out[fmus] = {kind: statistics.median(t) for kind, t in times.items()}
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    print(f"1. cost per component-step, us (7 components, {args.steps} steps, median of {args.repeats})")
    print(f"   {'FMUs':10s} {'master':>8s} {'(Python sweep)':>15s} {'bare ctypes':>12s} {'master/bare':>12s}")
    costs = {}
    for name, path in (("pythonfmu", SSP / "quadrotor.ssd"), ("native", SSP / "quadrotor_native.ssd")):
        m, p, f = per_component_step(path, args.steps, args.repeats)
        costs[name] = m, f, p
        print(f"   {name:10s} {m:8.2f} {p:15.2f} {f:12.2f} {m / f:12.2f}")
    print(
        f"   native / pythonfmu: master {costs['native'][0] / costs['pythonfmu'][0]:.3f}, "
        f"bare {costs['native'][1] / costs['pythonfmu'][1]:.3f}"
    )

    print(f"2. paper circle end to end, Environment(...) + run(t_final=10), s (median of {args.repeats})")
    t = end_to_end(args.repeats)
    for name in ("rotorpy", "pythonfmu", BEFORE, PYTHON_SWEEP, "native"):
        print(f"   {name:21s} {t[name]:8.3f}   {t[name] / t['rotorpy']:6.4f} of RotorPy's")
    ratio = t["native"] / t["rotorpy"]
    print(f"   native: {ratio:.4f} of RotorPy's time, target <= {TARGET}: {'met' if ratio <= TARGET else 'NOT met'}")
    print(f"   native / native as before: {t['native'] / t[BEFORE]:.3f}")

    m, f, p = costs["native"]
    steps_time = m * 7 * FLIGHT_STEPS / 1e6
    print("3. where the native run's time goes (per 10 s flight)")
    print(f"   stepping, FMU calls and the C sweep      {m * 7 * FLIGHT_STEPS / 1e3:7.1f} ms")
    print(f"   the same as bare ctypes calls            {f * 7 * FLIGHT_STEPS / 1e3:7.1f} ms")
    print(f"   the same in the master's Python loop     {p * 7 * FLIGHT_STEPS / 1e3:7.1f} ms")
    print(
        f"   Environment outside stepping             {(t['native'] - steps_time) * 1e3:7.1f} ms "
        "(building the system, initialisation, per-step exit checks, results)"
    )

    print(f"4. the master's set-up, Master(system) + initialize() + close(), ms (median of {args.repeats})")
    print(f"   {'FMUs':10s} " + " ".join(f"{kind:>24s}" for kind in master_bench.LOADERS))
    for name, path in (("pythonfmu", SSP / "quadrotor.ssd"), ("native", SSP / "quadrotor_native.ssd")):
        setup = master_bench.setup_times(load_system(path), args.repeats)
        cells = " ".join(f"{setup[kind] * 1e3:24.2f}" for kind in master_bench.LOADERS)
        ratio = setup[master_bench.LOADERS[2]] / setup[master_bench.LOADERS[0]]
        print(f"   {name:10s} {cells}   (kept / fmpy {ratio:.3f})")
    loads = master_bench.load_times(SSP / "quadrotor_native.ssd", args.repeats)
    print(
        f"   load_system(quadrotor_native.ssd): descriptions parsed anew {loads['parsed anew'] * 1e3:.2f} ms, "
        f"kept {loads['kept'] * 1e3:.2f} ms"
    )

    print(f"5. QuadrotorEnv.step (cmd_ctbr, 100 Hz), us per step ({args.steps} steps, median of {args.repeats})")
    for fmus, cost in learning_steps(args.steps, args.repeats).items():
        print(
            f"   {fmus:10s} former (Master.set/get) {cost['former']:8.1f}   accessors {cost['accessors']:8.1f}   "
            f"ratio {cost['accessors'] / cost['former']:.3f}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
