"""A, B and B_w against central differences of the FMU co-simulation itself.

One communication step h of the plant system (Multirotor + Motors FMUs, ssp/quadrotor_plant.ssd,
run by rotorfmu's master) is the flow of the 16-state model over h, so its central
differences must equal expm(A h) and the zero-order-hold input matrices computed from
the casadi linearisation (issue 5: to 1e-5 relative; measured about 2e-9).
"""

from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
from scipy.spatial.transform import Rotation

from rotorfmu.linear import jacobians, trim

QUADROTOR = Path(__file__).resolve().parents[1] / "ssp" / "quadrotor_plant.ssd"
OUTPUTS = [f"vehicle.{v}[{i}]" for v, n in (("x", 3), ("v", 3), ("q", 4), ("w", 3)) for i in range(1, n + 1)] + [
    f"motors.rotor_speeds[{i}]" for i in range(1, 5)
]


@pytest.fixture(scope="module")
def plant():
    from rotorfmu import cosim
    from rotorfmu.provision import build_on_demand

    system = cosim.load_system(QUADROTOR, stop_time=1.0, resolve_fmu=build_on_demand)
    return system


def _one_step(plant, s, u, wind):
    """Minimal state after one co-simulation step from state s with commands u held, in wind."""
    from rotorfmu.cosim import Master

    q = Rotation.from_euler("ZYX", [s[8], s[7], s[6]]).as_quat()
    parameters = {}
    for i in range(3):
        parameters[f"vehicle.x0[{i + 1}]"] = s[i]
        parameters[f"vehicle.v0[{i + 1}]"] = s[3 + i]
        parameters[f"vehicle.w0[{i + 1}]"] = s[9 + i]
        parameters[f"vehicle.wind[{i + 1}]"] = wind[i]
    for i in range(4):
        parameters[f"vehicle.q0[{i + 1}]"] = q[i]
        parameters[f"motors.rotor_speeds0[{i + 1}]"] = s[12 + i]
        parameters[f"motors.cmd_motor_speeds[{i + 1}]"] = u[i]
    with Master(plant, parameters=parameters, record=OUTPUTS) as master:
        master.initialize()
        master.step(1)
        y = np.array([master.get(name) for name in OUTPUTS])
    yaw, pitch, roll = Rotation.from_quat(y[6:10]).as_euler("ZYX")
    return np.concatenate([y[0:6], [roll, pitch, yaw], y[10:13], y[13:17]])


def _central(f, z, steps):
    columns = []
    for i, h in enumerate(steps):
        up, down = z.copy(), z.copy()
        up[i] += h
        down[i] -= h
        columns.append((f(up) - f(down)) / (2 * h))
    return np.array(columns).T


@pytest.mark.parametrize(
    "velocity, wind, yaw",
    [((0, 0, 0), (0, 0, 0), 0.0), ((3, 1, 0), (0.5, -0.5, 0), 0.3)],
    ids=["hover", "forward flight in wind"],
)
def test_linearisation_matches_central_differences_of_the_cosimulation(plant, velocity, wind, yaw):
    op = trim("crazyflie", velocity=velocity, wind=wind, yaw=yaw)
    s0, u0, w0 = op.state(), op.rotor_speeds.copy(), op.wind.copy()
    h = plant.step_size
    J = jacobians("crazyflie", op)
    n = len(s0)
    # zero-order hold of (A, [B, B_w]) over one step
    M = np.zeros((n + 7, n + 7))
    M[:n, :n], M[:n, n : n + 4], M[:n, n + 4 :] = J.A * h, J.B * h, J.B_w * h
    E = scipy.linalg.expm(M)
    Ad, Bd, Wd = E[:n, :n], E[:n, n : n + 4], E[:n, n + 4 :]

    A_fd = _central(lambda s: _one_step(plant, s, u0, w0), s0, [1e-4] * 12 + [1e-2] * 4)
    B_fd = _central(lambda u: _one_step(plant, s0, u, w0), u0, [1e-2] * 4)
    W_fd = _central(lambda w: _one_step(plant, s0, u0, w), w0, [1e-4] * 3)
    for exact, fd in ((Ad - np.eye(n), A_fd - np.eye(n)), (Bd, B_fd), (Wd, W_fd)):  # measured <= 2e-9
        scale = np.abs(exact).max(axis=0)
        error = np.abs(exact - fd).max(axis=0)
        assert np.all(error <= 1e-5 * scale + 1e-10)
