"""The native Trajectory's constant speed, minimum snap and forward yaw: against its twin and RotorPy 3.0.0."""

import shutil
import subprocess
import warnings
import zipfile

import fmpy
import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu
from rotorpy.trajectories.minsnap import MinSnap as RotorPyMinSnap
from rotorpy.trajectories.speed_traj import ConstantSpeed as RotorPyConstantSpeed

from rotorfmu import build
from rotorfmu.models.minsnap import MinSnapTrajectory
from rotorfmu.native import build as native_build
from rotorfmu.native.coverage import unsupported
from support.fmi import Instance
from test_environment_fidelity import CASES, TOLERANCE, rotorfmu_namespace, rotorpy_namespace, scenario

MAX_WAYPOINTS = 32
FLAT = (("x", 3), ("x_dot", 3), ("x_ddot", 3), ("x_dddot", 3), ("x_ddddot", 3))
YAW = ("yaw", "yaw_dot", "yaw_ddot")
H = 0.01


@pytest.fixture(scope="module")
def fmus():
    return native_build.build_native_fmu("Trajectory"), build.build_fmu("Trajectory")


def outputs(inst):
    """The 18 flat outputs at the instance's communication point."""
    return [v for name, n in FLAT for v in inst.get(name, n)] + [inst.get(name) for name in YAW]


def series(fmu, steps, **parameters):
    """The flat outputs at t = 0, H, ..., steps H, one row each."""
    inst = Instance(fmu, **parameters).init()
    rows = [outputs(inst)]
    for _ in range(steps):
        rows.append(outputs(inst.step(H)))
    inst.free()
    return np.array(rows)


def waypoints(points, yaws=None, **options):
    """The minimum-snap parameters of ``points`` (and ``yaws``), padded to the table's 32 rows."""
    n = len(points)
    parameters = dict(
        kind=4, num_waypoints=n, waypoints=[float(c) for p in points for c in p] + [0.0] * (3 * (MAX_WAYPOINTS - n))
    )
    if yaws is not None:
        parameters["yaw_angles"] = list(yaws) + [0.0] * (MAX_WAYPOINTS - n)
    return {**parameters, **options}


SQUARE = [(0, 0, 0), (1, 0, 0.5), (1, 1, 1), (0, 1, 0.5)]
BOUNDED = dict(v_max=0.3, yaw_rate_max=0.5, v_avg=1.7, v_start=[0.2, 0.0, 0.0], v_end=[0.0, 0.1, 0.0])
SPIRAL = [(2 * np.cos(0.7 * k), 2 * np.sin(0.5 * k), 0.1 * k) for k in range(MAX_WAYPOINTS)]
MINIMUM_SNAP = {
    "square with yaw": waypoints(SQUARE, [0.0, 0.3, -0.2, 0.5]),
    "two waypoints": waypoints([(0, 0, 0), (1, 2, 0.5)]),
    "one waypoint": waypoints([(0.3, 0.2, 0.1)], [0.4]),
    "repeated and close waypoints dropped": waypoints(
        [(0, 0, 0), (1, 0, 0), (1, 0, 0), (1.05, 0, 0), (2, 1, 0), (2, 1, 0)], [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
    ),
    "all within 0.1 m: hold the first": waypoints([(0, 0, 0), (0.05, 0, 0), (0.02, 0.03, 0)], [0.2, 1.0, 2.0]),
    "active rate bounds, moving ends": waypoints([*SQUARE, (2, 3, 1)], [0.0, 3.0, -3.0, 5.0, 1.0], **BOUNDED),
    "32 waypoints": waypoints(SPIRAL, [0.1 * k for k in range(MAX_WAYPOINTS)], v_avg=2.5),
}


def assert_flat_close(ours, theirs, atol=1e-9):
    """Positions to atol, each derivative to atol relative to its own size (snap reaches 1e3 here)."""
    np.testing.assert_allclose(ours[:, :3], theirs[:, :3], rtol=0, atol=atol, err_msg="x")
    for k, name in enumerate(["x_dot", "x_ddot", "x_dddot", "x_ddddot"], start=1):
        part = slice(3 * k, 3 * k + 3)
        scale = 1 + np.abs(theirs[:, part]).max()
        np.testing.assert_allclose(ours[:, part], theirs[:, part], rtol=0, atol=atol * scale, err_msg=name)
    for k, name in enumerate(YAW):
        scale = 1 + np.abs(theirs[:, 15 + k]).max()
        np.testing.assert_allclose(ours[:, 15 + k], theirs[:, 15 + k], rtol=0, atol=atol * scale, err_msg=name)


@pytest.mark.parametrize("case", list(MINIMUM_SNAP))
def test_minimum_snap_equals_the_twin(fmus, case):
    """Over the whole trajectory and 0.5 s past its end (held at the last waypoint)."""
    parameters = MINIMUM_SNAP[case]
    n = parameters["num_waypoints"]
    points = np.reshape(parameters["waypoints"][: 3 * n], (n, 3))
    truth = MinSnapTrajectory(points.tolist(), parameters.get("yaw_angles", [0.0] * n)[:n])
    steps = int((truth.duration / parameters.get("v_avg", 1.0) + 0.5) / H)
    ours, theirs = series(fmus[0], steps, **parameters), series(fmus[1], steps, **parameters)
    assert_flat_close(ours, theirs)
    end = truth.points[-1]  # the last kept waypoint
    np.testing.assert_allclose(ours[-1, :3], end, rtol=0, atol=1e-12)


def test_active_bounds_change_the_trajectory(fmus):
    """The bounded case of the table exercises the active-set loop: unbounded it is another trajectory."""
    parameters = MINIMUM_SNAP["active rate bounds, moving ends"]
    points = np.reshape(parameters["waypoints"][:15], (5, 3)).tolist()
    yaws = parameters["yaw_angles"][:5]
    options = dict(v_avg=1.7, v_start=(0.2, 0.0, 0.0), v_end=(0.0, 0.1, 0.0))
    free = MinSnapTrajectory(points, yaws, v_max=None, yaw_rate_max=None, **options)
    bounded = MinSnapTrajectory(points, yaws, v_max=0.3, yaw_rate_max=0.5, **options)
    mids = [free.t_keyframes[i] + free.delta_t[i] / 2 for i in range(free.num_segments)]
    assert max(free.evaluate(t).x_dot[0] for t in mids) > 0.3 + 0.1
    ours = series(fmus[0], int(mids[-1] / H) + 1, **parameters)
    k = [round(t / H) for t in mids]
    np.testing.assert_allclose(ours[k, :3], [bounded.evaluate(i * H).x for i in k], rtol=0, atol=1e-9)
    assert np.abs(ours[k, :3] - [free.evaluate(i * H).x for i in k]).max() > 1e-2


def test_minimum_snap_equals_rotorpy(fmus):
    """RotorPy 3.0.0's MinSnap (a cvxopt QP) to its solver's tolerance, as the twin (tests/test_minsnap.py)."""
    points = np.array([[0.0, 0.0, 0.0], [1.0, 0.5, 0.5], [2.0, -0.5, 1.0], [2.5, 1.0, 1.2], [0.5, 1.5, 0.3]])
    yaws = np.array([0.0, 0.5, 1.0, 0.2, -0.4])
    oracle = RotorPyMinSnap(points, yaws, v_avg=1.5, verbose=False)
    steps = int(oracle.t_keyframes[-1] / H)
    ours = series(fmus[0], steps, **waypoints(points, yaws, v_avg=1.5))
    for k in range(0, steps + 1, 7):
        expected = oracle.update(k * H)
        got = np.concatenate([ours[k, :15], ours[k, 15:]])
        want = np.concatenate([np.ravel(expected[name]) for name, _ in FLAT] + [[expected[name]] for name in YAW])
        for part in (slice(0, 3), slice(3, 6), slice(6, 9), slice(15, 17)):  # x, x_dot, x_ddot, yaw, yaw_dot
            scale = 1 + np.abs(want[part]).max()
            np.testing.assert_allclose(got[part], want[part], rtol=0, atol=2e-5 * scale, err_msg=f"t={k * H}")


def test_constant_speed_equals_the_twin_and_rotorpy(fmus):
    parameters = dict(kind=3, init_pos=[0.5, 1.0, 2.0], dist=1.3, speed=0.9, axis=2)
    ours, theirs = series(fmus[0], 200, **parameters), series(fmus[1], 200, **parameters)
    np.testing.assert_array_equal(ours, theirs)
    oracle = RotorPyConstantSpeed(init_pos=np.array([0.5, 1.0, 2.0]), dist=1.3, speed=0.9, axis=2)
    for k in range(201):
        expected = oracle.update(k * H)
        np.testing.assert_allclose(ours[k, :6], np.r_[expected["x"], expected["x_dot"]], rtol=0, atol=1e-12)
    assert ours[-1, 2] == pytest.approx(3.3) and ours[-1, 5] == 0.0  # arrived, stopped


YAW_CASES = {
    "circle, backward difference": dict(kind=1, yaw_mode=1, radius=[1.5, 1.5, 0.0], freq=[0.3, 0.3, 0.0]),
    "circle, exact": dict(kind=1, yaw_mode=2, radius=[1.5, 1.5, 0.0], freq=[0.3, 0.3, 0.0]),
    "minimum snap, backward difference": waypoints(SQUARE, yaw_mode=1),
    "minimum snap, exact, heading held below 0.2 m/s": waypoints(SQUARE, yaw_mode=2, yaw_speed_threshold=0.2),
    "constant speed along y, exact": dict(kind=3, yaw_mode=2, dist=2.0, speed=1.5, axis=1),
}


@pytest.mark.parametrize("case", list(YAW_CASES))
def test_forward_yaw_equals_the_twin(fmus, case):
    parameters = YAW_CASES[case]
    ours, theirs = series(fmus[0], 400, **parameters), series(fmus[1], 400, **parameters)
    assert_flat_close(ours, theirs)
    speed = np.hypot(theirs[:, 3], theirs[:, 4])
    moving = speed > parameters.get("yaw_speed_threshold", 1e-2)
    np.testing.assert_allclose(ours[moving, 15], np.arctan2(theirs[moving, 4], theirs[moving, 3]), atol=1e-12)
    if not moving.all():  # the heading is held while slow
        held = np.flatnonzero(~moving & np.r_[False, moving[:-1]])
        assert held.size and ours[held[0], 15] == ours[held[0] - 1, 15]


def test_fmu_state_restores_the_held_heading_and_the_previous_call(fmus):
    inst = Instance(fmus[0], **YAW_CASES["circle, backward difference"]).init()
    inst.step(H, 30)
    state = inst.slave.getFMUstate()
    first = [outputs(inst.step(H)) for _ in range(10)]
    inst.slave.setFMUstate(state)
    inst.k -= 10
    second = [outputs(inst.step(H)) for _ in range(10)]
    inst.slave.freeFMUstate(state)
    inst.free()
    assert first == second and first[0][16] != 0.0


NAN, INF = float("nan"), float("inf")
BAD = [
    dict(kind=4, num_waypoints=0),
    dict(kind=4, num_waypoints=33),
    dict(kind=4, num_waypoints=3, waypoints=[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, NAN, 0.0]),
    dict(kind=4, num_waypoints=2, yaw_angles=[0.0, INF]),
    dict(kind=4, v_start=[0.0, NAN]),
    dict(kind=4, v_end=[0.0, 0.0, INF]),
    dict(kind=4, v_avg=0.0),
    dict(kind=4, v_max=-1.0),
    dict(kind=4, yaw_rate_max=0.0),
    dict(kind=3, dist=0.0),
    dict(kind=3, speed=-1.0),
    dict(kind=3, axis=3),
    dict(kind=3, init_pos=[NAN]),
    dict(yaw_mode=3),
    dict(yaw_mode=1, yaw_speed_threshold=-1.0),
]


@pytest.mark.parametrize("bad", BAD, ids=[",".join(f"{k}={v}" for k, v in b.items())[:60] for b in BAD])
def test_parameter_errors_are_the_twins(fmus, bad):
    messages = []
    for fmu in fmus:
        inst = Instance(fmu, **bad)
        with pytest.raises(FMICallException):
            inst.init()
        messages.append(inst.errors())
        inst.free()
    assert messages[0] == messages[1] and len(messages[0]) == 1


def test_a_nan_beyond_num_waypoints_is_ignored_as_by_the_twin(fmus):
    parameters = dict(kind=4, num_waypoints=2, waypoints=[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, NAN, 0.0])
    np.testing.assert_array_equal(series(fmus[0], 150, **parameters), series(fmus[1], 150, **parameters))


def test_fmi3_build_validates_and_runs_as_the_fmi2_one(tmp_path):
    fmu3 = native_build.build_native_fmu("Trajectory", fmi_version=3)
    fmu2 = native_build.build_native_fmu("Trajectory")
    assert validate_fmu(str(fmu3)) == [] and validate_fmu(str(fmu2)) == []
    with zipfile.ZipFile(fmu3) as z:
        assert {"sources/trajectory_model.c", "sources/buildDescription.xml"} <= set(z.namelist())
    parameters = waypoints(SQUARE, [0.0, 0.3, -0.2, 0.5], yaw_mode=2)
    start = {}
    for name, value in parameters.items():
        if isinstance(value, list):
            columns = 3 if name == "waypoints" else None
            for i, v in enumerate(value):
                start[f"{name}[{i // 3 + 1},{i % 3 + 1}]" if columns else f"{name}[{i + 1}]"] = v
        else:
            start[name] = value
    names = ["x[1]", "x[2]", "x[3]", "x_dddot[2]", "yaw", "yaw_dot"]
    runs = [
        fmpy.simulate_fmu(str(f), stop_time=4.0, output_interval=H, start_values=start, output=names)
        for f in (fmu2, fmu3)
    ]
    assert len(runs[0]) == len(runs[1]) == 401
    for name in names:
        np.testing.assert_array_equal(runs[1][name], runs[0][name], err_msg=name)
    np.testing.assert_allclose([runs[1][f"x[{i}]"][-1] for i in (1, 2, 3)], SQUARE[-1], atol=1e-12)
    # with arrays: waypoints a (32, 3) Float64 matrix, yaw_angles a vector, x a 3-vector
    fmu3a = native_build.build_native_fmu("Trajectory", fmi_version=3, arrays=True)
    assert validate_fmu(str(fmu3a)) == []
    shapes = {v.name: v.shape for v in fmpy.read_model_description(str(fmu3a)).modelVariables}
    assert shapes["waypoints"] == (MAX_WAYPOINTS, 3) and shapes["x"] == (3,)
    arrays = fmpy.simulate_fmu(
        str(fmu3a), stop_time=4.0, output_interval=H, start_values=parameters, output=["x", "x_dddot", "yaw", "yaw_dot"]
    )
    for i in range(3):
        np.testing.assert_array_equal(arrays["x"][:, i], runs[1][f"x[{i + 1}]"])
    np.testing.assert_array_equal(arrays["x_dddot"][:, 1], runs[1]["x_dddot[2]"])
    np.testing.assert_array_equal(arrays["yaw_dot"], runs[1]["yaw_dot"])


@pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler")
def test_model_source_compiles_without_warnings(fmus, tmp_path):
    """The archive's trajectory_model.c under -Wall -Wextra -pedantic -Werror, as a foreign toolchain sees it."""
    with zipfile.ZipFile(fmus[0]) as z:
        z.extractall(tmp_path)
    sources = tmp_path / "sources"
    command = ["cc", "-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-fsyntax-only", "-I", str(sources)]
    result = subprocess.run(
        [*command, "-I", str(native_build.fmi_headers()), str(sources / "trajectory_model.c")],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr


# --- closed loop: Environment(fmus="native") --------------------------------------------


def flight(case, t_final=None, ns=None, **options):
    """Vehicle positions of a fidelity case (tests/test_environment_fidelity.py), on rotorfmu's or RotorPy's."""
    kwargs = {**CASES[case], **({} if t_final is None else {"t_final": t_final})}
    if ns is not None:
        return np.asarray(scenario(ns, **kwargs)["state"]["x"])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no component falls back to its pythonfmu FMU
        return np.asarray(scenario(rotorfmu_namespace(), environment_options=options, **kwargs)["state"]["x"])


@pytest.mark.parametrize("case", ["minsnap", "constant speed", "lissajous facing forward"])
def test_native_environment_flies_as_the_pythonfmu_one(case):
    ours, theirs = flight(case, fmus="native"), flight(case)
    assert np.ptp(theirs, axis=0).max() > 0.5  # it flew
    assert np.max(np.linalg.norm(ours - theirs, axis=1)) < 1e-9


def test_native_minimum_snap_flight_agrees_with_rotorpy():
    """3 s of the square (RotorPy's RK45 at rtol 1e-10 is the slow part); over the whole 5 s: 3.3e-8 m."""
    ours = flight("minsnap", t_final=3.0, fmus="native")
    theirs = flight("minsnap", t_final=3.0, ns=rotorpy_namespace())
    assert ours.shape == theirs.shape and len(ours) > 300
    assert np.max(np.linalg.norm(ours - theirs, axis=1)) < TOLERANCE


def test_no_trajectory_parameter_is_left_to_the_pythonfmu_twin():
    for parameters in (dict(kind=4, yaw_mode=1), dict(kind=3, yaw_mode=2), dict(kind=1)):
        assert unsupported("Trajectory", parameters) is None
