"""RotorPy's batched API on a fleet of FMU systems, against RotorPy 3.0.0's own batch (torch, rk4).

The scripts below are RotorPy batched scripts; ``_script(package)`` runs one on ``rotorpy`` or
on ``rotorfmu`` with nothing else changed (the user-written trajectory class included).
RotorPy's batch packs its state derivative in float32, so the two agree to about 1e-6 m,
not to rounding; the bound asserted is the issue's 1e-4 m.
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

T_STEP = 0.01
RADIUS, SPEED = 1.5, 2.5


def _modules(package):
    names = {
        "multirotor": "vehicles.multirotor",
        "control": "controllers.quadrotor_control",
        "batched_traj": "trajectories.batched_traj",
        "winds": "wind.default_winds",
        "imu": "sensors.imu",
        "simulate": "simulate",
        "world": "world",
        "params": "vehicles.crazyflie_params",
    }
    return {k: importlib.import_module(f"{package}.{v}") for k, v in names.items()}


def _circle_class(batched_traj):
    class Circle(batched_traj.BatchedTrajectory):
        """User-written: a circle of its own per vehicle (centre offset by the index), torch tensors."""

        def __init__(self, n, first=0):
            self.n, self.r, self.w = n, RADIUS, SPEED / RADIUS
            self.offset = torch.arange(first, first + n, dtype=torch.double)

        def update(self, t):
            t = torch.as_tensor(np.asarray(t, dtype=float)).reshape(-1)
            r, w, zero = self.r, self.w, torch.zeros(self.n, dtype=torch.double)
            c, s = torch.cos(w * t), torch.sin(w * t)
            return {
                "x": torch.stack([-r + r * c + self.offset, r * s, zero + 1.0], 1),
                "x_dot": torch.stack([-r * w * s, r * w * c, zero], 1),
                "x_ddot": torch.stack([-r * w * w * c, -r * w * w * s, zero], 1),
                "x_dddot": torch.zeros(self.n, 3, dtype=torch.double),
                "x_ddddot": torch.zeros(self.n, 3, dtype=torch.double),
                "yaw": 0.1 * self.offset,
                "yaw_dot": zero,
                "yaw_ddot": zero,
            }

    return Circle


def _script(package, n=4, t_final=(0.6, 1.0, 0.8, 1.0), start=None, first=0, **options):
    """A RotorPy batched script: heterogeneous vehicles (mass, k_eta, drag), own start points, a user trajectory.

    Vehicle i is the (first + i)-th of one fixed list of vehicles, so a batch can be cut anywhere.
    """
    masses = (0.03, 0.027, 0.033, 0.031)
    m = _modules(package)
    device = torch.device("cpu")
    quad = dict(m["params"].quad_params, motor_noise_std=0)
    x0 = {
        "x": torch.tensor([[float(first + i), 0.0, 1.0] for i in range(n)]).double(),
        "v": torch.zeros(n, 3).double(),
        "q": torch.tensor([0, 0, 0, 1.0]).repeat(n, 1).double(),
        "w": torch.zeros(n, 3).double(),
        "wind": torch.zeros(n, 3).double(),
        "rotor_speeds": torch.full((n, 4), 1788.53).double(),
    }
    params = m["multirotor"].BatchedMultirotorParams([quad] * n, n, device)
    for i in range(n):
        j = first + i
        params.update_mass(i, masses[j % len(masses)])
        params.update_thrust_and_rotor_params(i, k_eta=quad["k_eta"] * (1 + 0.02 * j))
        params.update_drag(i, c_Dx=quad["c_Dx"] * (1 + 0.5 * j))
    vehicle = m["multirotor"].BatchedMultirotor(params, n, x0, device, integrator="rk4")
    kp = torch.tensor([6.5, 6.5, 15]).repeat(n, 1).double()
    controller = m["control"].BatchedSE3Control(params, n, device, kp_pos=kp)
    world = m["world"].World.empty([-10, 10, -10, 10, -10, 10])
    return m["simulate"].simulate_batch(
        world,
        x0,
        vehicle,
        controller,
        _circle_class(m["batched_traj"])(n, first),
        m["winds"].BatchedNoWind(n),
        m["imu"].BatchedImu(n),
        np.array(t_final[:n]),
        T_STEP,
        0.25,
        terminate=False,
        start_times=start,
        **options,
    )


@pytest.fixture(scope="module")
def theirs():
    torch.set_num_threads(1)
    return _script("rotorpy")


@pytest.fixture(scope="module")
def ours():
    return _script("rotorfmu")


def test_renamed_script_agrees_with_rotorpys_batch(ours, theirs):
    time, state, control, flat, imu, imu_gt, status, steps, camera = ours
    assert time.shape == theirs[0].shape
    np.testing.assert_allclose(time, theirs[0], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(steps, theirs[7])  # each vehicle stops at its own t_final
    assert [s.name for s in status] == [s.name for s in theirs[6]]
    for i, n in enumerate(steps):
        x, ref = state["x"][:n, i], theirs[1]["x"][:n, i]
        assert np.max(np.abs(x - ref)) < 1e-4, i
        assert np.all(np.isnan(state["x"][n:, i])) and np.all(np.isnan(theirs[1]["x"][n:, i]))
        np.testing.assert_allclose(state["rotor_speeds"][:n, i], theirs[1]["rotor_speeds"][:n, i], rtol=1e-5)
        # physically right: from rest it follows its circle (centre offset by i) at 1 m altitude, catching up
        error = np.linalg.norm(x - flat["x"][:n, i], axis=1)
        assert np.max(np.abs(x[:, 2] - 1.0)) < 0.05 and x[-1, 1] > 0.3 and error[-1] < error[30], i
    np.testing.assert_allclose(control["cmd_motor_speeds"], theirs[2]["cmd_motor_speeds"], rtol=1e-5, atol=1e-3)
    assert len(imu) == len(imu_gt) == len(time) and camera is None
    # the noise-free IMU is the specific force: hovering-ish, |accel| near g in the body z
    assert abs(np.nanmean(imu_gt[5]["accel"][:, 2]) - 9.81) < 1.5


def test_a_vehicle_does_not_depend_on_its_batch(ours):
    alone = _script("rotorfmu", n=1, t_final=(1.0,), first=1)  # vehicle 1 of the batch, in a batch of one
    pair = _script("rotorfmu", n=2, t_final=(0.8, 1.0), first=2)  # vehicles 2 and 3, in a batch of two
    for key in ("x", "v", "q", "w", "rotor_speeds"):
        np.testing.assert_allclose(alone[1][key][:, 0], ours[1][key][:, 1], rtol=0, atol=1e-12)
        np.testing.assert_allclose(pair[1][key][:81], ours[1][key][:81, 2:], rtol=0, atol=1e-12, equal_nan=True)


def test_start_times_and_the_python_fallback_on_pythonfmu_fmus():
    start = np.array([0.3, 0.0])
    native = _script("rotorfmu", n=2, t_final=(0.6, 0.3), start=start)
    python = _script("rotorfmu", n=2, t_final=(0.6, 0.3), start=start, fmus="python", sweep="python")
    np.testing.assert_allclose(native[0][:, 0], 0.3 + np.arange(len(native[0])) * T_STEP, atol=1e-12)
    np.testing.assert_array_equal(native[7], [31, 31])
    for key in ("x", "v", "q", "w", "rotor_speeds"):
        np.testing.assert_allclose(python[1][key], native[1][key], rtol=0, atol=1e-9, equal_nan=True)
    theirs = _script("rotorpy", n=2, t_final=(0.6, 0.3), start=start)
    assert np.nanmax(np.abs(native[1]["x"] - theirs[1]["x"])) < 1e-4


def test_numpy_inputs_run_without_torch():
    code = """
import sys, numpy as np
from rotorfmu.vehicles.multirotor import BatchedMultirotorParams, BatchedMultirotor
from rotorfmu.controllers.quadrotor_control import BatchedSE3Control
from rotorfmu.trajectories.hover_traj import BatchedHoverTraj
from rotorfmu.simulate import simulate_batch
from rotorfmu.vehicles.crazyflie_params import quad_params
from rotorfmu.world import World
n = 3
x0 = {"x": np.zeros((n, 3)), "v": np.zeros((n, 3)), "q": np.tile([0, 0, 0, 1.0], (n, 1)), "w": np.zeros((n, 3)),
      "wind": np.zeros((n, 3)), "rotor_speeds": np.full((n, 4), 1788.53)}
p = BatchedMultirotorParams([dict(quad_params, motor_noise_std=0)] * n, n, "cpu")
world, hover = World.empty([-5, 5, -5, 5, -5, 5]), BatchedHoverTraj(n, np.array([[0, 0, 0.5]] * n))
vehicles, controller = BatchedMultirotor(p, n, x0, "cpu"), BatchedSE3Control(p, n, "cpu")
r = simulate_batch(world, x0, vehicles, controller, hover, None, None, np.full(n, 0.5), 0.01, 0.25, terminate=False)
assert "torch" not in sys.modules, "torch imported"
assert isinstance(r[1]["x"], np.ndarray) and r[1]["x"].shape == (51, n, 3)
assert np.all(r[1]["x"][-1, :, 2] > 0.05), r[1]["x"][-1]  # climbing to the hover point
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]


def _one_line(error):
    text = str(error)
    assert "\n" not in text
    return text


def test_bad_input_names_the_vehicle_and_the_bound():
    from rotorfmu.vehicles.crazyflie_params import quad_params
    from rotorfmu.vehicles.multirotor import BatchedMultirotor, BatchedMultirotorParams

    n = 3
    good = {"x": np.zeros((n, 3)), "v": np.zeros((n, 3)), "q": np.tile([0, 0, 0, 1.0], (n, 1)), "w": np.zeros((n, 3))}
    good["rotor_speeds"] = np.full((n, 4), 1788.53)
    with pytest.raises(UserError) as error:
        BatchedMultirotorParams([quad_params, quad_params, dict(quad_params, mass=-0.03)], n)
    assert "vehicle 2" in _one_line(error.value) and "mass" in str(error.value) and "> 0" in str(error.value)
    params = BatchedMultirotorParams([quad_params] * n, n)
    with pytest.raises(UserError) as error:
        params.update_mass(1, 0.0)
    assert "vehicle 1" in _one_line(error.value) and "mass" in str(error.value)
    with pytest.raises(UserError) as error:
        BatchedMultirotor(params, n, {**good, "x": np.zeros((n - 1, 3))})
    assert "(2, 3)" in _one_line(error.value) and "(3, 3)" in str(error.value)
    with pytest.raises(UserError) as error:
        BatchedMultirotor(params, n + 1, good)
    assert "num_drones = 4" in _one_line(error.value)
    with pytest.raises(UserError) as error:
        BatchedMultirotor(params, n, {**good, "v": np.array([[0, 0, 0], [0, np.nan, 0], [0, 0, 0]])})
    assert "vehicle 1" in _one_line(error.value) and "not finite" in str(error.value)


def test_a_parameter_the_fmu_refuses_names_the_vehicle():
    from rotorfmu.controllers.quadrotor_control import BatchedSE3Control
    from rotorfmu.simulate import simulate_batch
    from rotorfmu.trajectories.hover_traj import BatchedHoverTraj
    from rotorfmu.vehicles.crazyflie_params import quad_params
    from rotorfmu.vehicles.multirotor import BatchedMultirotor, BatchedMultirotorParams

    n = 3
    x0 = {"x": np.zeros((n, 3)), "v": np.zeros((n, 3)), "q": np.tile([0, 0, 0, 1.0], (n, 1)), "w": np.zeros((n, 3))}
    x0["rotor_speeds"] = np.full((n, 4), 1788.53)
    params = BatchedMultirotorParams([quad_params] * n, n)
    vehicles = BatchedMultirotor(params, n, x0)
    kp_att = np.array([[310.0], [310.0], [-1.0]])  # below the SE3Controller's bound for vehicle 2
    controller = BatchedSE3Control(params, n, kp_att=kp_att)
    with pytest.raises(UserError) as error:
        simulate_batch(None, x0, vehicles, controller, BatchedHoverTraj(n), None, None, 0.1, 0.01, 0.25)
    text = _one_line(error.value)
    assert text.startswith("vehicle 2:") and "kp_att" in text and ">= 0" in text, text


def test_batched_trajectories_and_winds_are_rotorpys():
    from rotorpy.trajectories.lissajous_traj import BatchedTwoDLissajous as TheirLissajous
    from rotorpy.trajectories.minsnap import BatchedMinSnap as TheirMinSnap
    from rotorpy.trajectories.minsnap import MinSnap as TheirSnap
    from rotorpy.wind.default_winds import BatchedSinusoidWind as TheirSinusoid

    from rotorfmu.trajectories.lissajous_traj import BatchedTwoDLissajous
    from rotorfmu.trajectories.minsnap import BatchedMinSnap, MinSnap
    from rotorfmu.wind.default_winds import BatchedSinusoidWind

    args = ([1.0, 2.0], [0.5, 1.0], [1.0, 2.0], [2.0, 1.0], [0.0, 0.3], [0.0, 1.0], [1.0, 0.0], [1.0, 2.0], [0, 1])
    ours, theirs = BatchedTwoDLissajous(*args), TheirLissajous(*args)
    for t in (0.0, 0.37, 2.5):
        a, b = ours.update(t), theirs.update(t)
        for key in ("x", "x_dot", "x_ddot", "x_dddot", "x_ddddot", "yaw", "yaw_dot"):
            # theirs: float32 tensors (torch.tensor of a list of floats)
            np.testing.assert_allclose(np.asarray(a[key]), np.asarray(b[key]), rtol=1e-6, atol=1e-6)
    points = [np.array([[0, 0, 0], [1, 0, 0], [1, 1, 1]]), np.array([[0, 0, 0], [0, 2, 0], [1, 2, 0]])]
    ours = BatchedMinSnap([MinSnap(p, v_avg=1.0) for p in points], "cpu")
    theirs = TheirMinSnap([TheirSnap(p, v_avg=1.0, verbose=False) for p in points], torch.device("cpu"))
    for t in (np.array([0.1, 0.2]), np.array([1.3, 0.7]), np.array([10.0, 10.0])):
        a, b = ours.update(t), theirs.update(t)
        for key in ("x", "x_dot", "x_ddot", "yaw", "yaw_dot"):
            np.testing.assert_allclose(np.asarray(a[key]), b[key].numpy(), rtol=0, atol=2e-5)  # theirs: float32 times
    amplitudes = np.array([[1.0, 2.0, 0.5], [0.0, 1.0, 1.0]])
    frequencies, phases = np.array([[0.5, 1.0, 2.0], [1.0, 1.0, 1.0]]), np.array([[0.0, 0.1, 0.2], [0.3, 0.0, 0.0]])
    wind = BatchedSinusoidWind(amplitudes, frequencies, phases).update(0.7, np.zeros((2, 3)))
    expected = TheirSinusoid(*(torch.tensor(a) for a in (amplitudes, frequencies, phases))).update(0.7, None)
    np.testing.assert_allclose(wind, expected.numpy(), rtol=1e-12)


BATCHED = {
    "vehicles.multirotor": ["BatchedMultirotorParams", "BatchedMultirotor"],
    "controllers.quadrotor_control": ["BatchedSE3Control"],
    "trajectories.batched_traj": ["BatchedTrajectory"],
    "trajectories.hover_traj": ["BatchedHoverTraj"],
    "trajectories.circular_traj": ["BatchedThreeDCircularTraj"],
    "trajectories.lissajous_traj": ["BatchedTwoDLissajous"],
    "trajectories.minsnap": ["BatchedMinSnap"],
    "wind.default_winds": ["BatchedNoWind", "BatchedConstantWind", "BatchedSinusoidWind", "BatchedLadderWind"],
    "wind.batched_wind": ["BatchedWind"],
    "wind.dryden_winds": ["BatchedDrydenGust", "DrydenGustLP"],
    "wind.dryden_utils": ["GustModelBase", "DrydenWind", "BatchedGustModel", "BatchedDrydenWind"],
    "sensors.imu": ["BatchedImu"],
    "simulate": ["simulate", "simulate_batch", "merge_dicts_batch", "time_exit_batch"],
}


@pytest.mark.parametrize("module", list(BATCHED))
def test_rotorpys_batched_names_are_mirrored(module):
    ours, theirs = importlib.import_module(f"rotorfmu.{module}"), importlib.import_module(f"rotorpy.{module}")
    for name in BATCHED[module]:
        assert hasattr(theirs, name) and hasattr(ours, name), (module, name)
