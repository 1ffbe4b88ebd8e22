"""A fleet in one call: rotorfmu's ``simulate_batch`` beside RotorPy 3.0.0's, the same script renamed.

The script (:func:`flight`) is a RotorPy batched script: ``BatchedMultirotorParams``,
``BatchedMultirotor(..., integrator="rk4")``, ``BatchedSE3Control``, a user-written
``BatchedTrajectory`` subclass (a 1.5 m circle at 2.5 m/s, torch tensors, with its own
``update``), ``BatchedNoWind``, ``BatchedImu`` and ``simulate_batch`` for 2 s at 100 Hz
on the Crazyflie (motor noise off). It runs once importing ``rotorpy`` and once importing
``rotorfmu``: nothing else differs. Timed from the parameters to the returned tuple
(set-up included), one torch thread, N = 1, 16, 256, 1024, 4096 vehicles, the two
interleaved per N; figures are vehicle-steps per second (N x 200 / wall time), medians
over the repeats. Also: the largest position difference between the two over every
vehicle and sample.

Then the vectorised environment, ``QuadrotorEnv(num_envs=N, ...)`` from
``{package}.learning.quadrotor_environments`` (RotorPy's a stable-baselines3 ``VecEnv`` on
its torch batch, ours on the fleet): the Crazyflie in ``cmd_ctbr``, seeded random actions
near hover, 200 steps after a reset, set-up included, at N = 16 and 256 (env-steps per
second).

Usage::

    python benchmarks/bench_batch.py [--sizes 1 16 256 1024 4096] [--envs 16 256] [--repeats R]

Needs torch, torchdiffeq, roma and opt-einsum (the ``test`` extra).
"""

import argparse
import importlib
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


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 16, 256, 1024, 4096])
    parser.add_argument("--envs", type=int, nargs="+", default=[16, 256])
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args()
    import torch

    torch.set_num_threads(1)
    flight("rotorpy", 1)  # first-use costs (imports, FMU builds, the sweep's compilation) left out
    flight("rotorfmu", 1)
    print(f"{'N':>6} {'RotorPy batched rk4':>20} {'rotorfmu':>12} {'ratio':>8} {'max |dx| m':>12}")
    for n in args.sizes:
        ours, theirs, worst = [], [], 0.0
        for _ in range(args.repeats):
            x_ours, t_ours = flight("rotorfmu", n)
            x_theirs, t_theirs = flight("rotorpy", n)
            ours.append(n * STEPS / t_ours)
            theirs.append(n * STEPS / t_theirs)
            worst = max(worst, float(np.max(np.abs(x_ours - x_theirs))))
        a, b = statistics.median(theirs), statistics.median(ours)
        print(f"{n:>6} {a:>20.0f} {b:>12.0f} {b / a:>7.1f}x {worst:>12.1e}", flush=True)
    vec_env("rotorpy", 1, 5)
    vec_env("rotorfmu", 1, 5)
    print(f"{'envs':>6} {'RotorPy VecEnv':>20} {'rotorfmu':>12} {'ratio':>8}")
    for n in args.envs:
        ours, theirs = [], []
        for _ in range(args.repeats):
            ours.append(n * STEPS / vec_env("rotorfmu", n)[1])
            theirs.append(n * STEPS / vec_env("rotorpy", n)[1])
        a, b = statistics.median(theirs), statistics.median(ours)
        print(f"{n:>6} {a:>20.0f} {b:>12.0f} {b / a:>7.1f}x", flush=True)


if __name__ == "__main__":
    main()
