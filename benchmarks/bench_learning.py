"""Environment steps per second: rotorfmu's QuadrotorEnv beside RotorPy's, measured in the same run.

Ours: :class:`rotorfmu.learning.QuadrotorEnv` (Crazyflie, ``cmd_ctbr``, 100 Hz, 5 s
episodes), alone and as a 2-process ``gymnasium.vector.AsyncVectorEnv``, and alone on the
native C twins of the FMUs (``fmus="native"``). RotorPy's:
``rotorpy.learning.quadrotor_environments.QuadrotorEnv`` (torch-batched, CPU, one torch
thread) with ``num_envs`` 1 and 2, the same vehicle, mode and rate; if torch,
torchdiffeq, roma or stable-baselines3 are missing, RotorPy's ``Environment`` (one
``Multirotor.step`` per point, with its SE(3) controller) stands in. The actions are the
same seeded random sequence near hover for all. Then where our step's time goes:
setting the action, carrying the command across, the master's step, and the rest
(observation, reward, end checks).

Usage::

    python benchmarks/bench_learning.py [--steps N] [--repeats R]

Prints medians over R repeats in environment steps per second (a vector env of 2 counts
2 per call).
"""

import argparse
import statistics
import time

import numpy as np


def actions(steps, n_envs, size, seed=0):
    """Seeded actions near hover thrust (cmd_ctbr), shape (steps, n_envs, size)."""
    rng = np.random.default_rng(seed)
    a = 0.1 * rng.normal(size=(steps, n_envs, size))
    a[..., 0] += -0.5
    return np.clip(a, -1, 1).astype(np.float32)


def ours_single(steps, fmus="pythonfmu"):
    from rotorfmu.learning import QuadrotorEnv

    env = QuadrotorEnv(control_mode="cmd_ctbr", max_time=5, fmus=fmus)
    env.reset(seed=0)
    sequence = actions(steps, 1, 4)[:, 0]
    for a in sequence[:50]:
        env.step(a)
    start = time.perf_counter()
    for a in sequence:
        if any(env.step(a)[2:4]):
            env.reset()
    elapsed = time.perf_counter() - start
    env.close()
    return steps / elapsed


def _make():
    from rotorfmu.learning import QuadrotorEnv

    return QuadrotorEnv(control_mode="cmd_ctbr", max_time=5)


def ours_async(steps):
    import gymnasium as gym

    vector = gym.vector.AsyncVectorEnv([_make, _make])
    vector.reset(seed=[0, 1])
    sequence = actions(steps, 2, 4)
    for a in sequence[:50]:
        vector.step(a)
    start = time.perf_counter()
    for a in sequence:
        vector.step(a)
    elapsed = time.perf_counter() - start
    vector.close()
    return 2 * steps / elapsed


def rotorpy_vec(steps, n_envs):
    import torch
    from rotorpy.learning.quadrotor_environments import make_default_vec_env
    from rotorpy.vehicles.crazyflie_params import quad_params

    torch.set_num_threads(1)
    env = make_default_vec_env(n_envs, quad_params, "cmd_ctbr", torch.device("cpu"))
    env.reset()
    sequence = actions(steps, n_envs, 4)
    for a in sequence[:20]:
        env.step(a)
    start = time.perf_counter()
    for a in sequence:
        env.step(a)
    return n_envs * steps / (time.perf_counter() - start)


def rotorpy_environment(steps):
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.environments import Environment
    from rotorpy.trajectories.hover_traj import HoverTraj
    from rotorpy.vehicles.crazyflie_params import quad_params
    from rotorpy.vehicles.multirotor import Multirotor

    env = Environment(
        vehicle=Multirotor(quad_params), controller=SE3Control(quad_params), trajectory=HoverTraj(), sim_rate=100
    )
    start = time.perf_counter()
    env.run(t_final=steps / 100, use_mocap=False, terminate=False, plot=False)
    return steps / (time.perf_counter() - start)


def where_the_time_goes(steps):
    """Microseconds per step in each part of QuadrotorEnv.step."""
    from rotorfmu.learning import QuadrotorEnv

    env = QuadrotorEnv(control_mode="cmd_ctbr", max_time=1000)
    env.reset(seed=0)
    master = env._master
    parts = {
        "set the action (4 Master.set)": 0.0,
        "carry the command (8 get + 8 set)": 0.0,
        "Master.step(1)": 0.0,
        "observation, reward, end checks": 0.0,
    }
    keys = list(parts)
    for a in actions(steps, 1, 4)[:, 0]:
        t0 = time.perf_counter()
        for name, value in zip(env._inputs, env.rescale_action(a)):
            master.set(name, value)
        t1 = time.perf_counter()
        for source, target in env._carry:
            master.set(target, master.get(source))
        t2 = time.perf_counter()
        master.step(1, until=env._capture)
        t3 = time.perf_counter()
        env.k += 1
        observation = env._observation()
        env.reward_fn(observation, a)
        env._exit()
        t4 = time.perf_counter()
        for key, dt in zip(keys, (t1 - t0, t2 - t1, t3 - t2, t4 - t3)):
            parts[key] += dt
    env.close()
    return {key: 1e6 * value / steps for key, value in parts.items()}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    rows = [
        ("rotorfmu QuadrotorEnv, 1 env", lambda: ours_single(args.steps)),
        ("rotorfmu QuadrotorEnv, AsyncVectorEnv of 2 processes", lambda: ours_async(args.steps)),
        ("rotorfmu QuadrotorEnv, 1 env, native FMUs", lambda: ours_single(args.steps, "native")),
    ]
    try:
        import roma  # noqa: F401
        import stable_baselines3  # noqa: F401
        import torch  # noqa: F401
        import torchdiffeq  # noqa: F401

        short = max(100, args.steps // 5)  # RotorPy's torch env is slow: fewer steps, same actions
        rows += [
            ("RotorPy QuadrotorEnv, num_envs 1", lambda: rotorpy_vec(short, 1)),
            ("RotorPy QuadrotorEnv, num_envs 2", lambda: rotorpy_vec(short, 2)),
        ]
    except ImportError as error:
        print(f"RotorPy's QuadrotorEnv cannot run here ({error}); RotorPy's Environment instead")
    # for reference: RotorPy's non-learning loop (numpy Multirotor.step with scipy's RK45 and SE3Control)
    rows += [("RotorPy Environment (Multirotor.step + SE3Control)", lambda: rotorpy_environment(args.steps))]
    results = {}
    for label, run in rows:
        results[label] = statistics.median(run() for _ in range(args.repeats))
        print(f"{label:55s} {results[label]:9.0f} steps/s")
    ours = results["rotorfmu QuadrotorEnv, 1 env"]
    theirs = next(v for k, v in results.items() if k.startswith("RotorPy") and "num_envs 2" not in k)
    print(f"single environment: rotorfmu / RotorPy = {ours / theirs:.1f}x (goal >= 3x)")
    print("where a rotorfmu step goes (us):")
    for key, us in where_the_time_goes(args.steps).items():
        print(f"  {key:40s} {us:7.1f}")


if __name__ == "__main__":
    main()
