"""RotorPy's batched classes stepped in the user's own loop, against RotorPy 3.0.0's (torch, rk4).

``_flight(package)`` is a RotorPy batched script that calls ``BatchedMultirotor.step``,
``BatchedSE3Control.update`` and ``BatchedMultirotor.statedot`` itself (a user-written
trajectory class, heterogeneous vehicles, one vehicle dropped half-way through ``idxs``);
it runs on ``rotorpy`` or on ``rotorfmu`` with nothing else changed. RotorPy packs its state
derivative in float32, so the two agree to about 1e-6 m; the bound asserted is the issue's
1e-4 m.
"""

import importlib
import subprocess
import sys

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("torchdiffeq")
pytest.importorskip("roma")

from rotorfmu.errors import UserError  # noqa: E402

N, T_STEP = 4, 0.01
RADIUS, SPEED = 1.5, 2.5


def _modules(package):
    names = {
        "multirotor": "vehicles.multirotor",
        "control": "controllers.quadrotor_control",
        "batched_traj": "trajectories.batched_traj",
        "params": "vehicles.crazyflie_params",
    }
    return {k: importlib.import_module(f"{package}.{v}") for k, v in names.items()}


def _circle(batched_traj, n):
    class Circle(batched_traj.BatchedTrajectory):
        """User-written: a circle of its own per vehicle (centre offset by the index), torch tensors."""

        def __init__(self):
            self.offset = torch.arange(n, dtype=torch.double)

        def update(self, t):
            t = torch.as_tensor(np.asarray(t, dtype=float)).reshape(-1)
            r, w, zero = RADIUS, SPEED / RADIUS, torch.zeros(n, dtype=torch.double)
            c, s = torch.cos(w * t), torch.sin(w * t)
            return {
                "x": torch.stack([-r + r * c + self.offset, r * s, zero + 1.0], 1),
                "x_dot": torch.stack([-r * w * s, r * w * c, zero], 1),
                "x_ddot": torch.stack([-r * w * w * c, -r * w * w * s, zero], 1),
                "x_dddot": torch.zeros(n, 3, dtype=torch.double),
                "x_ddddot": torch.zeros(n, 3, dtype=torch.double),
                "yaw": 0.1 * self.offset,
                "yaw_dot": zero,
                "yaw_ddot": zero,
            }

    return Circle()


def _batch(package, mode="cmd_motor_speeds", n=N):
    m = _modules(package)
    device = torch.device("cpu")
    quad = dict(m["params"].quad_params, motor_noise_std=0)
    params = m["multirotor"].BatchedMultirotorParams([quad] * n, n, device)
    for i in range(n):
        params.update_mass(i, 0.03 + 0.002 * i)
        params.update_thrust_and_rotor_params(i, k_eta=quad["k_eta"] * (1 + 0.02 * i))
        params.update_drag(i, c_Dx=quad["c_Dx"] * (1 + 0.5 * i))
    x0 = {
        "x": torch.tensor([[float(i), 0.0, 1.0] for i in range(n)]).double(),
        "v": torch.zeros(n, 3).double(),
        "q": torch.tensor([0, 0, 0, 1.0]).repeat(n, 1).double(),
        "w": torch.zeros(n, 3).double(),
        "wind": torch.zeros(n, 3).double(),
        "rotor_speeds": torch.full((n, 4), 1788.53).double(),
    }
    vehicle = m["multirotor"].BatchedMultirotor(params, n, x0, device, control_abstraction=mode, integrator="rk4")
    controller = m["control"].BatchedSE3Control(params, n, device)
    return m, vehicle, controller, x0


def _flight(package, mode="cmd_motor_speeds", steps=80, command=None, n=N):
    """The user's loop; ``command(state)`` replaces the SE(3) controller (e.g. a body-rate command)."""
    m, vehicle, controller, state = _batch(package, mode, n)
    trajectory = _circle(m["batched_traj"], n)
    t = np.zeros(n)
    flat = trajectory.update(t)
    control = command(state) if command else controller.update(t, state, flat)
    positions, derivatives = [state["x"].clone()], []
    for k in range(steps):
        idxs = np.arange(n) if k < steps // 2 else np.arange(n - 1)  # the last vehicle stops half-way
        state = vehicle.step(state, control, T_STEP, idxs=idxs)
        t = t + T_STEP
        flat = trajectory.update(t)
        control = command(state) if command else controller.update(t, state, flat, idxs=idxs)
        derivatives.append(vehicle.statedot(state, control, T_STEP, idxs))
        positions.append(state["x"].clone())
    return torch.stack(positions).numpy(), derivatives, state


@pytest.fixture(scope="module")
def flights():
    torch.set_num_threads(1)
    return _flight("rotorpy"), _flight("rotorfmu")


def test_own_loop_agrees_with_rotorpys_batch(flights):
    (theirs, their_dots, _), (ours, our_dots, state) = flights
    assert isinstance(state["x"], torch.Tensor) and state["x"].dtype == torch.float64
    assert np.array_equal(np.isnan(ours), np.isnan(theirs))  # the dropped vehicle is NaN from then on
    assert np.isnan(ours[-1, N - 1]).all() and np.isfinite(ours[-1, : N - 1]).all()
    assert state["q"][N - 1].tolist()[3] == 1.0  # RotorPy's placeholder quaternion
    assert np.nanmax(np.abs(ours - theirs)) < 1e-4
    # physically right: each vehicle tracks its own circle (centre offset by its index)
    assert abs(theirs[40, 2, 0] - ours[40, 2, 0]) < 1e-4 and ours[40, 2, 0] > 1.0
    # the derivatives at states 1e-6 m apart: the closed loop's rotor speeds differ by ~1e-3 rad/s
    for a, b in zip(their_dots, our_dots):
        assert np.allclose(b["vdot"].numpy(), a["vdot"].numpy(), rtol=0, atol=1e-4)
        assert np.allclose(b["wdot"].numpy(), a["wdot"].numpy(), rtol=0, atol=5e-3)
    assert (our_dots[-1]["vdot"][N - 1] == 0).all()


@pytest.mark.parametrize("mode", ["cmd_motor_thrusts", "cmd_ctbm", "cmd_ctatt", "cmd_vel", "cmd_acc"])
def test_every_control_abstraction_agrees(mode):
    theirs, _, _ = _flight("rotorpy", mode, steps=30)
    ours, _, _ = _flight("rotorfmu", mode, steps=30)
    assert np.nanmax(np.abs(ours - theirs)) < 1e-4


def test_body_rate_commands_agree():
    def rates(state):
        thrust = torch.full((N, 1), 0.03 * 9.81 * 1.1, dtype=torch.double)
        return {"cmd_thrust": thrust, "cmd_w": torch.tensor([0.4, -0.2, 0.6]).repeat(N, 1).double()}

    theirs, _, _ = _flight("rotorpy", "cmd_ctbr", steps=30, command=rates)
    ours, _, state = _flight("rotorfmu", "cmd_ctbr", steps=30, command=rates)
    assert np.nanmax(np.abs(ours - theirs)) < 1e-4
    # the body turns the way it is told (the 72 ms motor lag makes the loop overshoot within 0.3 s)
    assert np.array_equal(np.sign(state["w"][0].numpy()), [1, -1, 1])


def test_controller_update_is_rotorpys():
    their_control, our_control = _batch("rotorpy")[2], _batch("rotorfmu")[2]
    rng = np.random.default_rng(3)
    q = rng.normal(size=(N, 4))
    states = {
        "x": torch.from_numpy(rng.normal(size=(N, 3))),
        "v": torch.from_numpy(rng.normal(size=(N, 3))),
        "q": torch.from_numpy(q / np.linalg.norm(q, axis=1, keepdims=True)),
        "w": torch.from_numpy(rng.normal(size=(N, 3))),
    }
    flat = _circle(_modules("rotorpy")["batched_traj"], N).update(np.full(N, 0.3))
    a = their_control.update(0.3, states, flat, idxs=[0, 2, 3])
    b = our_control.update(0.3, states, flat, idxs=[0, 2, 3])
    for key, value in a.items():
        mine, reference = b[key].numpy(), value.numpy()
        if key == "cmd_q":  # the same rotation; the sign of a quaternion is free
            mine = mine * np.sign(np.sum(mine * reference, axis=1, keepdims=True) + (mine[:, 3:] == 0))
        assert mine.shape == reference.shape
        # RotorPy's g is a float32 tensor (9.8100004): 4e-8 relative
        assert np.allclose(mine, reference, rtol=1e-6, atol=1e-9), key
    assert (b["cmd_thrust"][1] == 0).all()


def test_a_vehicle_does_not_depend_on_its_batch(flights):
    alone, _, _ = _flight("rotorfmu", steps=40, n=2)  # vehicles 0 and 1 of the batch of 4, in a batch of 2
    ours = flights[1][0]
    assert np.abs(alone[:21] - ours[:21, :2]).max() <= 1e-12
    assert np.abs(alone[:41, 0] - ours[:41, 0]).max() <= 1e-12


def test_own_loop_is_the_fleet_flight():
    """The compiled equations and the fleet of native FMUs (simulate_batch) fly the same vehicles."""
    from rotorfmu.simulate import simulate_batch
    from rotorfmu.world import World

    m, vehicle, controller, x0 = _batch("rotorfmu")
    trajectory = _circle(m["batched_traj"], N)
    ours, _, _ = _flight("rotorfmu", steps=40)
    from rotorfmu.batch.wind import BatchedNoWind
    from rotorfmu.sensors.imu import BatchedImu

    world = World.empty([-10, 10, -10, 10, -10, 10])
    t_final = np.full(N, 0.4)
    _, fleet_state, *_ = simulate_batch(
        world, x0, vehicle, controller, trajectory, BatchedNoWind(N), BatchedImu(N), t_final, T_STEP, 0.25, False
    )
    assert np.abs(fleet_state["x"][:21] - ours[:21]).max() < 1e-9  # the own loop drops vehicle 3 after 20 steps
    assert np.abs(fleet_state["x"][:41, :3] - ours[:41, :3]).max() < 1e-9


FALLBACK = """
import json, sys
import numpy as np
from rotorfmu.batch import equations
from rotorfmu.vehicles.multirotor import BatchedMultirotor, BatchedMultirotorParams
from rotorfmu.controllers.quadrotor_control import BatchedSE3Control
from rotorfmu.vehicles.crazyflie_params import quad_params
n = 2
params = BatchedMultirotorParams([quad_params, dict(quad_params, mass=0.031)], n, "cpu")
state = {"x": np.zeros((n, 3)), "v": np.zeros((n, 3)), "q": np.tile([0, 0, 0, 1.0], (n, 1)),
         "w": np.zeros((n, 3)), "wind": np.zeros((n, 3)), "rotor_speeds": np.full((n, 4), 1788.53)}
vehicle = BatchedMultirotor(params, n, state, "cpu", control_abstraction="cmd_ctatt")
controller = BatchedSE3Control(params, n, "cpu")
flat = {"x": np.array([[0.3, 0, 0.5], [0, -0.2, 0.4]]), "x_dot": np.zeros((n, 3)), "x_ddot": np.zeros((n, 3)),
        "yaw": np.array([0.0, 0.5]), "yaw_dot": np.zeros(n)}
for _ in range(20):
    state = vehicle.step(state, controller.update(0, state, flat), 0.01)
native = equations.compiled("plant_step", 4, True, 1).native
print(json.dumps({"native": native, "x": state["x"].tolist(), "q": state["q"].tolist()}))
"""


def test_without_a_c_compiler_the_same_equations_run_in_casadi(tmp_path):
    import json
    import os

    runs = []
    for env in ({}, {"CC": "false", "ROTORFMU_CACHE": str(tmp_path)}):  # a fresh cache: nothing compiled
        done = subprocess.run(
            [sys.executable, "-c", FALLBACK], capture_output=True, text=True, env={**os.environ, **env}
        )
        assert done.returncode == 0, done.stderr
        runs.append(json.loads(done.stdout))
    compiled, interpreted = runs
    assert compiled["native"] and not interpreted["native"]
    for key in ("x", "q"):
        assert np.abs(np.array(compiled[key]) - np.array(interpreted[key])).max() < 1e-12
    assert np.array(compiled["x"])[0, 2] > 0.05  # climbing towards its reference


def test_numpy_in_numpy_out_without_torch():
    code = """
import sys
import numpy as np
from rotorfmu.vehicles.multirotor import BatchedMultirotor, BatchedMultirotorParams
from rotorfmu.controllers.quadrotor_control import BatchedSE3Control
from rotorfmu.vehicles.crazyflie_params import quad_params
n = 3
params = BatchedMultirotorParams([quad_params] * n, n, "cpu")
state = {"x": np.zeros((n, 3)), "v": np.zeros((n, 3)), "q": np.tile([0, 0, 0, 1.0], (n, 1)),
         "w": np.zeros((n, 3)), "wind": np.zeros((n, 3)), "rotor_speeds": np.full((n, 4), 1788.53)}
vehicle = BatchedMultirotor(params, n, state, "cpu")
controller = BatchedSE3Control(params, n, "cpu")
flat = {"x": np.tile([0, 0, 0.5], (n, 1)), "x_dot": np.zeros((n, 3)), "x_ddot": np.zeros((n, 3)),
        "yaw": np.zeros(n), "yaw_dot": np.zeros(n)}
from rotorfmu.wind.dryden_winds import BatchedDrydenGust
gust = BatchedDrydenGust(0.01, np.zeros((n, 3)), np.full((n, 3), 10.0), seed=1)
for _ in range(100):
    state["wind"] = gust.update(0, state["x"])
    state = vehicle.step(state, controller.update(0, state, flat), 0.01)
assert isinstance(state["x"], np.ndarray) and "torch" not in sys.modules
print(state["x"][:, 2].min())
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert float(done.stdout) > 0.3  # climbing to its 0.5 m reference


def test_bad_input_names_the_vehicle_and_the_bound():
    _, vehicle, controller, state = _batch("rotorfmu")
    control = controller.update(0.0, state, _circle(_modules("rotorfmu")["batched_traj"], N).update(np.zeros(N)))
    with pytest.raises(UserError, match=r"state\['x'\]: shape \(3, 3\), expected \(4, 3\) for 4 vehicles"):
        vehicle.step({**state, "x": state["x"][:3]}, control, T_STEP)
    bad = control["cmd_motor_speeds"].clone()
    bad[2, 1] = float("nan")
    with pytest.raises(UserError, match=r"BatchedMultirotor.step vehicle 2: control\['cmd_motor_speeds'\]"):
        vehicle.step(state, {**control, "cmd_motor_speeds": bad}, T_STEP)
    vehicle.step(state, {**control, "cmd_motor_speeds": bad}, T_STEP, idxs=[0, 1, 3])  # vehicle 2 not stepped
    masked = vehicle.step(state, control, T_STEP, idxs=torch.tensor([True, False, True, True]))
    assert torch.isnan(masked["x"][1]).all() and not torch.isnan(masked["x"][0]).any()
    with pytest.raises(UserError, match=r"idxs\[1\] = 4: a vehicle index in 0 .. 3"):
        vehicle.step(state, control, T_STEP, idxs=[0, 4])
    with pytest.raises(UserError, match=r"t_step = -0.01: must be a positive"):
        vehicle.step(state, control, -0.01)
    flat = {"x": np.zeros((N, 3)), "x_dot": np.zeros((N, 3)), "x_ddot": np.zeros((N, 3)), "yaw": np.zeros(N)}
    with pytest.raises(UserError, match=r"BatchedSE3Control.update: flat_outputs lacks 'yaw_dot'"):
        controller.update(0.0, state, flat)
    flat["yaw_dot"] = np.array([0, 0, 0, np.inf])
    with pytest.raises(UserError, match=r"BatchedSE3Control.update vehicle 3: flat_outputs\['yaw_dot'\] = inf"):
        controller.update(0.0, state, flat)
