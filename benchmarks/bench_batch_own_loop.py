"""The batch in the user's own loop: RotorPy 3.0.0's ``step``/``update``/``statedot`` beside rotorfmu's, renamed.

The script (:func:`loop`) steps a batch itself: ``BatchedSE3Control.update``,
``BatchedMultirotor.step`` (rk4) and ``BatchedMultirotor.statedot`` each step, a
user-written ``BatchedTrajectory`` subclass (a 1.5 m circle at 2.5 m/s, torch tensors), the
Crazyflie, 2 s at 100 Hz, motor noise off. It runs once importing ``rotorpy`` and once
importing ``rotorfmu``; timed from the parameters to the last step (set-up included), one
torch thread, by ``bench_batch.side_by_side``: each repeat runs both back to back (which goes
first alternates); a case reports the median rates (vehicle-steps per second), the median
ratio and its range, the CPU-time ratio and the worst position difference. Output: a
markdown table.

Usage::

    python benchmarks/bench_batch_own_loop.py [--sizes 1 16 256 1024] [--repeats R]
"""

import argparse
import importlib
import os
import time

import numpy as np
from bench_batch import STEPS, T_FINAL, T_STEP, row, side_by_side  # the same harness as the fleet's benchmark


def loop(package, n):
    """The user's loop on ``package`` for ``n`` vehicles: (positions (STEPS + 1, n, 3), seconds)."""
    import torch

    multirotor = importlib.import_module(f"{package}.vehicles.multirotor")
    control = importlib.import_module(f"{package}.controllers.quadrotor_control")
    batched_traj = importlib.import_module(f"{package}.trajectories.batched_traj")
    params = importlib.import_module(f"{package}.vehicles.crazyflie_params")

    class Circle(batched_traj.BatchedTrajectory):
        def __init__(self):
            pass  # a user-written trajectory: no list of single trajectories

        def update(self, t):
            t = torch.as_tensor(np.asarray(t, dtype=float)).reshape(-1)
            r, w, zero = 1.5, 2.5 / 1.5, torch.zeros(n, dtype=torch.double)
            c, s = torch.cos(w * t), torch.sin(w * t)
            return {
                "x": torch.stack([-r + r * c, r * s, zero], 1),
                "x_dot": torch.stack([-r * w * s, r * w * c, zero], 1),
                "x_ddot": torch.stack([-r * w * w * c, -r * w * w * s, zero], 1),
                "x_dddot": torch.zeros(n, 3, dtype=torch.double),
                "x_ddddot": torch.zeros(n, 3, dtype=torch.double),
                "yaw": zero,
                "yaw_dot": zero,
                "yaw_ddot": zero,
            }

    start = time.perf_counter()
    device = torch.device("cpu")
    quad = dict(params.quad_params, motor_noise_std=0)
    state = {
        "x": torch.zeros(n, 3).double(),
        "v": torch.zeros(n, 3).double(),
        "q": torch.tensor([0, 0, 0, 1.0]).repeat(n, 1).double(),
        "w": torch.zeros(n, 3).double(),
        "wind": torch.zeros(n, 3).double(),
        "rotor_speeds": torch.full((n, 4), 1788.53).double(),
    }
    batch = multirotor.BatchedMultirotorParams([quad] * n, n, device)
    vehicle = multirotor.BatchedMultirotor(batch, n, state, device, integrator="rk4")
    controller = control.BatchedSE3Control(batch, n, device)
    trajectory, idxs, t = Circle(), np.arange(n), np.zeros(n)
    control_input = controller.update(t, state, trajectory.update(t))
    positions = [state["x"].clone()]
    for _ in range(STEPS):
        state = vehicle.step(state, control_input, T_STEP, idxs)
        t = t + T_STEP
        control_input = controller.update(t, state, trajectory.update(t), idxs)
        vehicle.statedot(state, control_input, T_STEP, idxs)
        positions.append(state["x"].clone())
    return torch.stack(positions).numpy(), time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[1, 16, 256, 1024])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    import torch

    torch.set_num_threads(1)
    loop("rotorpy", 1)  # first-use costs (imports, the equations' compilation) left out
    loop("rotorfmu", 1)
    print(f"The user's own loop (step + update + statedot), {T_FINAL:g} s at {T_STEP:g} s, set-up included")
    print()
    print(
        "| case | N | RotorPy /s | rotorfmu /s | ratio (median) | range | CPU-time ratio | repeats | load (1 min) "
        "| max dx m |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n in args.sizes:
        load = os.getloadavg()[0]
        ours, theirs, ratios, cpu, worst = side_by_side(loop, n, args.repeats)
        print(row("own loop", n, ours, theirs, ratios, cpu, (load, os.getloadavg()[0]), f" {worst:.1e} |"), flush=True)


if __name__ == "__main__":
    main()
