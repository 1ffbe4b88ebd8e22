"""A fleet in one call: rotorfmu's ``simulate_batch`` beside RotorPy 3.0.0's, the same script renamed.

The script (:func:`flight`) is a RotorPy batched script: ``BatchedMultirotorParams``,
``BatchedMultirotor(..., integrator="rk4")``, ``BatchedSE3Control``, a user-written
``BatchedTrajectory`` subclass (a 1.5 m circle at 2.5 m/s, torch tensors, with its own
``update``), ``BatchedNoWind``, ``BatchedImu`` and ``simulate_batch`` for 2 s at 100 Hz
on the Crazyflie (motor noise off). It runs once importing ``rotorpy`` and once importing
``rotorfmu``: nothing else differs. Timed from the parameters to the returned tuple
(set-up included), one torch thread, N = 1, 16, 256, 1024, 4096 vehicles.

Then the vectorised environment, ``QuadrotorEnv(num_envs=N, ...)`` from
``{package}.learning.quadrotor_environments`` (RotorPy's a stable-baselines3 ``VecEnv`` on
its torch batch, ours on the fleet): the Crazyflie in ``cmd_ctbr``, seeded random actions
near hover, 200 steps after a reset, set-up included, at N = 16 and 256 (env-steps per
second).

On a shared machine the load changes while a case runs, so each repeat runs both sides
back to back in this process (which goes first alternates) and gives one ratio; a case
reports the median and the range of its ratios, the median rates of each side, the
median ratio of CPU times (the process's; less sensitive to the load, which takes wall
time from both sides unevenly) and the load average (1 min) before and after it. Figures
are vehicle-steps (env-steps) per second; the output is a markdown table.

Usage::

    python benchmarks/bench_batch.py [--quick] [--sizes 1 16 256 1024 4096] [--envs 16 256] [--repeats R]

``--quick``: N = 16 and 1024, 256 envs, 3 repeats (unless given). Needs torch, torchdiffeq,
roma and opt-einsum (the ``test`` extra).
"""

import argparse
import importlib
import os
import statistics
import time

import numpy as np

T_FINAL, T_STEP = 2.0, 0.01
STEPS = round(T_FINAL / T_STEP)


def flight(package, n):
    """The batched script on ``package`` (``"rotorpy"`` or ``"rotorfmu"``) for ``n`` vehicles: (positions, seconds)."""
    import torch

    multirotor = importlib.import_module(f"{package}.vehicles.multirotor")
    control = importlib.import_module(f"{package}.controllers.quadrotor_control")
    batched_traj = importlib.import_module(f"{package}.trajectories.batched_traj")
    winds = importlib.import_module(f"{package}.wind.default_winds")
    imu = importlib.import_module(f"{package}.sensors.imu")
    simulate = importlib.import_module(f"{package}.simulate")
    world = importlib.import_module(f"{package}.world")
    params = importlib.import_module(f"{package}.vehicles.crazyflie_params")

    class Circle(batched_traj.BatchedTrajectory):
        """A user-written batched trajectory: its own ``update`` on torch tensors."""

        def __init__(self, n, radius, speed):
            self.n, self.r, self.w = n, radius, speed / radius

        def update(self, t):
            t = torch.as_tensor(np.asarray(t, dtype=float)).reshape(-1)
            r, w, zero = self.r, self.w, torch.zeros(self.n, dtype=torch.double)
            c, s = torch.cos(w * t), torch.sin(w * t)
            return {
                "x": torch.stack([-r + r * c, r * s, zero], 1),
                "x_dot": torch.stack([-r * w * s, r * w * c, zero], 1),
                "x_ddot": torch.stack([-r * w * w * c, -r * w * w * s, zero], 1),
                "x_dddot": torch.zeros(self.n, 3, dtype=torch.double),
                "x_ddddot": torch.zeros(self.n, 3, dtype=torch.double),
                "yaw": zero,
                "yaw_dot": zero,
                "yaw_ddot": zero,
            }

    start = time.perf_counter()
    device = torch.device("cpu")
    quad = dict(params.quad_params, motor_noise_std=0)
    x0 = {
        "x": torch.zeros(n, 3).double(),
        "v": torch.zeros(n, 3).double(),
        "q": torch.tensor([0, 0, 0, 1.0]).repeat(n, 1).double(),
        "w": torch.zeros(n, 3).double(),
        "wind": torch.zeros(n, 3).double(),
        "rotor_speeds": torch.full((n, 4), 1788.53).double(),
    }
    batch_params = multirotor.BatchedMultirotorParams([quad] * n, n, device)
    vehicle = multirotor.BatchedMultirotor(batch_params, n, x0, device, integrator="rk4")
    controller = control.BatchedSE3Control(batch_params, n, device)
    result = simulate.simulate_batch(
        world.World.empty([-10, 10, -10, 10, -10, 10]),
        x0,
        vehicle,
        controller,
        Circle(n, 1.5, 2.5),
        winds.BatchedNoWind(n),
        imu.BatchedImu(n),
        np.full(n, T_FINAL),
        T_STEP,
        0.25,
        terminate=False,
    )
    return result[1]["x"], time.perf_counter() - start


def vec_env(package, n, steps=STEPS):
    """``steps`` steps of the vectorised environment of ``package`` with ``n`` envs: (observations, seconds)."""
    environments = importlib.import_module(f"{package}.learning.quadrotor_environments")
    params = importlib.import_module(f"{package}.vehicles.crazyflie_params")
    rng = np.random.default_rng(0)
    actions = np.clip(0.1 * rng.normal(size=(steps, n, 4)), -1, 1).astype(np.float32)
    actions[..., 0] -= 0.3
    start = time.perf_counter()
    import torch

    quad = dict(params.quad_params, motor_noise_std=0)
    env = environments.make_default_vec_env(n, quad, "cmd_ctbr", torch.device("cpu"))
    observations = [env.reset()]
    for a in actions:
        observations.append(env.step(a)[0])
    elapsed = time.perf_counter() - start
    env.close()
    return np.array(observations), elapsed


def side_by_side(run, n, repeats):
    """``repeats`` runs of ``run(package, n)`` for both packages: (ours, theirs, ratios, CPU ratios, worst difference).

    ``run`` returns (result, seconds); rates are ``n * STEPS / seconds``, a ratio ours / theirs
    within one repeat (wall time; the CPU ratio the same with the process's CPU time).
    """
    ours, theirs, ratios, cpu, worst = [], [], [], [], 0.0
    for repeat in range(repeats):
        order = ("rotorfmu", "rotorpy") if repeat % 2 == 0 else ("rotorpy", "rotorfmu")
        results = {}
        for package in order:
            started = time.process_time()
            results[package] = (*run(package, n), time.process_time() - started)
        (x_ours, t_ours, c_ours), (x_theirs, t_theirs, c_theirs) = results["rotorfmu"], results["rotorpy"]
        ours.append(n * STEPS / t_ours)
        theirs.append(n * STEPS / t_theirs)
        ratios.append(t_theirs / t_ours)
        cpu.append(c_theirs / c_ours)
        if x_ours is not None:
            worst = max(worst, float(np.max(np.abs(np.asarray(x_ours) - np.asarray(x_theirs)))))
    return ours, theirs, ratios, cpu, worst


def _load():
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")


def row(name, n, ours, theirs, ratios, cpu, load, extra=""):
    """One markdown row: the case, both medians, the median ratio and its range, the CPU ratio, the loads."""
    return (
        f"| {name} | {n} | {statistics.median(theirs):.0f} | {statistics.median(ours):.0f} | "
        f"{statistics.median(ratios):.1f}x | {min(ratios):.1f}-{max(ratios):.1f}x | {statistics.median(cpu):.1f}x | "
        f"{len(ratios)} | {load[0]:.1f}-{load[1]:.1f} |{extra}"
    )


def _flight_positions(package, n):
    x, seconds = flight(package, n)
    return np.asarray(x), seconds


def _env_only(package, n):
    return None, vec_env(package, n)[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="N = 16 and 1024, 256 envs, 3 repeats")
    parser.add_argument("--sizes", type=int, nargs="*", default=None)
    parser.add_argument("--envs", type=int, nargs="*", default=None)
    parser.add_argument("--repeats", type=int, default=None)
    args = parser.parse_args()
    sizes = args.sizes if args.sizes is not None else [16, 1024] if args.quick else [1, 16, 256, 1024, 4096]
    envs = args.envs if args.envs is not None else [256] if args.quick else [16, 256]
    repeats = args.repeats or (3 if args.quick else 5)
    import torch

    torch.set_num_threads(1)
    flight("rotorpy", 1)  # first-use costs (imports, FMU builds, the sweep's compilation) left out
    flight("rotorfmu", 1)
    print(f"rotorfmu vs RotorPy 3.0.0 batch (rk4, 1 torch thread), {T_FINAL:g} s at {T_STEP:g} s, set-up included")
    print()
    print(
        "| case | N | RotorPy /s | rotorfmu /s | ratio (median) | range | CPU-time ratio | repeats | load (1 min) "
        "| max dx m |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n in sizes:
        before = _load()
        ours, theirs, ratios, cpu, worst = side_by_side(_flight_positions, n, repeats)
        print(row("simulate_batch", n, ours, theirs, ratios, cpu, (before, _load()), f" {worst:.1e} |"), flush=True)
    if envs:
        vec_env("rotorpy", 1, 5)
        vec_env("rotorfmu", 1, 5)
    for n in envs:
        before = _load()
        ours, theirs, ratios, cpu, _ = side_by_side(_env_only, n, repeats)
        print(row("VecEnv cmd_ctbr", n, ours, theirs, ratios, cpu, (before, _load()), " - |"), flush=True)


if __name__ == "__main__":
    main()
