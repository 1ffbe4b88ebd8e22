"""The RotorPy-compatible front end: results, exits, bad input, seeds, caching, export."""

import subprocess
import sys

import numpy as np
import pytest

from rotorfmu import Environment, ExitStatus, Multirotor, SE3Control, results_to_dataframe
from rotorfmu.errors import UserError
from rotorfmu.sensors import Imu, MotionCapture
from rotorfmu.trajectories import HoverTraj, MinSnap, ThreeDCircularTraj
from rotorfmu.vehicles import crazyflie, hummingbird
from rotorfmu.wind import ConstantWind, DrydenGust, LadderWind, SinusoidWind, WindTunnel
from rotorfmu.world import World

HOVER = np.sqrt(crazyflie["mass"] * 9.81 / (4 * crazyflie["k_eta"]))


def state(x=(0, 0, 0), v=(0, 0, 0), w=(0, 0, 0), speeds=HOVER):
    return {
        "x": np.array(x, float),
        "v": np.array(v, float),
        "q": np.array([0, 0, 0, 1.0]),
        "w": np.array(w, float),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(4, speeds),
    }


def environment(trajectory=None, initial_state=None, params=crazyflie, **kwargs):
    vehicle_kwargs = {k: kwargs.pop(k) for k in ("control_abstraction", "aero") if k in kwargs}
    return Environment(
        vehicle=Multirotor(params, initial_state=initial_state or state(), **vehicle_kwargs),
        controller=SE3Control(params),
        trajectory=trajectory or HoverTraj(),
        **kwargs,
    )


def test_import_rotorfmu_is_cheap():
    code = (
        "import sys, rotorfmu\nprint(sorted(m for m in ('numpy', 'rotorfmu.environment', 'fmpy') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_results_have_rotorpy_keys_shapes_and_exact_times():
    results = environment(ThreeDCircularTraj()).run(t_final=2, time_grid="exact")
    n = 201
    assert np.array_equal(results["time"], np.arange(n) / 100.0)
    shapes = {
        "state": dict(x=3, v=3, q=4, w=3, wind=3, rotor_speeds=4),
        "control": dict(
            cmd_motor_speeds=4, cmd_motor_thrusts=4, cmd_thrust=None, cmd_moment=3, cmd_q=4, cmd_w=3, cmd_v=3, cmd_acc=3
        ),
        "flat": dict(x=3, x_dot=3, x_ddot=3, x_dddot=3, x_ddddot=3, yaw=None, yaw_dot=None, yaw_ddot=None),
        "imu_measurements": dict(accel=3, gyro=3),
        "imu_gt": dict(accel=3, gyro=3),
        "mocap_measurements": dict(x=3, q=4, v=3, w=3),
    }
    for group, keys in shapes.items():
        assert set(results[group]) == set(keys), group
        for key, width in keys.items():
            assert results[group][key].shape == ((n,) if width is None else (n, width)), (group, key)
    assert results["state_estimate"]["filter_state"].shape == (n, 0)
    assert results["exit"] is ExitStatus.TIMEOUT
    np.testing.assert_allclose(results["imu_gt"]["accel"][0], [0, 0, 9.81], atol=0.5)  # specific force, near hover


def test_exit_status_is_rotorpys():
    from rotorpy.simulate import ExitStatus as RotorPyExitStatus

    assert [(s.name, s.value) for s in ExitStatus] == [(s.name, s.value) for s in RotorPyExitStatus]


def test_dataframe_and_csv_match_rotorpys_unpack_sim_data(tmp_path):
    from rotorpy.utils.postprocessing import unpack_sim_data

    env = environment(ThreeDCircularTraj())
    results = env.run(t_final=1)
    ours, theirs = results_to_dataframe(results), unpack_sim_data(results)
    assert list(ours.columns) == list(theirs.columns)
    np.testing.assert_array_equal(ours.values, theirs.values)
    path = env.save_to_csv(str(tmp_path / "flight"))
    assert path.endswith("flight.csv")
    assert (tmp_path / "flight.csv").read_text().splitlines()[0].startswith(",time,x,y,z")


def test_hummingbird_without_aero_and_the_hexarotor_run():
    from rotorfmu.vehicles import hexarotor

    results = environment(
        HoverTraj(x0=[0, 0, 0.2]), params=hummingbird, aero=False, initial_state=state(speeds=469.2)
    ).run(t_final=1)
    assert abs(results["state"]["x"][-1, 2] - 0.2) < 0.1
    n = hexarotor["num_rotors"]
    s = state(speeds=np.sqrt(hexarotor["mass"] * 9.81 / (n * hexarotor["k_eta"])))
    s["rotor_speeds"] = np.full(n, s["rotor_speeds"][0])
    results = environment(HoverTraj(), params=hexarotor, initial_state=s).run(t_final=1)
    assert results["state"]["rotor_speeds"].shape == results["control"]["cmd_motor_speeds"].shape == (101, n)
    assert np.linalg.norm(results["state"]["x"][-1]) < 1e-3


# ------------------------------------------------------------------ exits


def test_collision_with_a_block_ends_the_run_where_rotorpy_does():
    from rotorpy.controllers.quadrotor_control import SE3Control as RSE3Control
    from rotorpy.environments import Environment as REnvironment
    from rotorpy.trajectories.speed_traj import ConstantSpeed as RConstantSpeed
    from rotorpy.vehicles.crazyflie_params import quad_params
    from rotorpy.vehicles.multirotor import Multirotor as RMultirotor
    from rotorpy.world import World as RWorld

    from rotorfmu.trajectories import ConstantSpeed

    data = {
        "bounds": {"extents": [-3, 3, -3, 3, -3, 3]},
        "blocks": [{"extents": [1, 1.2, -1, 1, -1, 1], "color": [1, 0, 0]}],
    }
    theirs = REnvironment(
        vehicle=RMultirotor(quad_params, initial_state=state()),
        controller=RSE3Control(quad_params),
        trajectory=RConstantSpeed(init_pos=np.zeros(3), dist=2, speed=1),
        world=RWorld(data),
        sim_rate=100,
    ).run(t_final=3)
    ours = environment(ConstantSpeed(init_pos=np.zeros(3), dist=2, speed=1), world=World(data)).run(t_final=3)
    assert ours["exit"] is ExitStatus.COLLISION and theirs["exit"].name == "COLLISION"
    assert len(ours["time"]) == len(theirs["time"])
    assert np.all(ours["state"]["x"][-1, 0] > 1 - 0.25 - 0.03)


def test_bounds_of_a_given_world_are_checked(tmp_path):
    world = World.empty([-0.5, 0.5, -0.5, 0.5, -0.5, 0.5])
    world.to_file(tmp_path / "box.json")
    results = environment(ThreeDCircularTraj(), world=World.from_file(tmp_path / "box.json")).run(t_final=3)
    assert results["exit"] is ExitStatus.COLLISION
    assert np.abs(results["state"]["x"][-2]).max() <= 0.5 < np.abs(results["state"]["x"][-1]).max()
    assert environment(ThreeDCircularTraj()).run(t_final=3)["exit"] is ExitStatus.TIMEOUT  # default: unbounded


@pytest.mark.parametrize(
    "initial, status", [(dict(v=(25, 0, 0)), ExitStatus.OVER_SPEED), (dict(w=(0, 0, 150)), ExitStatus.OVER_SPIN)]
)
def test_safety_exits_at_the_first_point(initial, status):
    results = environment(initial_state=state(**initial)).run(t_final=1)
    assert results["exit"] is status and results["time"].shape == (1,) and results["state"]["x"].shape == (1, 3)


def test_over_speed_mid_flight_keeps_partial_results():
    results = environment(HoverTraj(x0=[0, 0, -1000]), initial_state=state(v=(0, 0, -19.5))).run(t_final=1)
    assert results["exit"] is ExitStatus.OVER_SPEED and 1 < len(results["time"]) < 101
    assert np.abs(results["state"]["v"][-1]).max() > 20 >= np.abs(results["state"]["v"][-2]).max()


def test_terminate_none_is_rotorpys_hover_at_the_end():
    results = environment(HoverTraj()).run(t_final=5, terminate=None)
    # it starts there: at least 1 s
    assert results["exit"] is ExitStatus.COMPLETE and results["time"][-1] == pytest.approx(1.0)
    results = environment(HoverTraj(x0=[0.1, 0, 0])).run(t_final=5, terminate=None)
    assert results["exit"] is ExitStatus.COMPLETE and 0.5 < results["time"][-1] < 5
    assert np.linalg.norm(results["state"]["x"][-1] - [0.1, 0, 0]) < 0.02


def test_terminate_callable_and_false():
    seen = []

    def stop(t, s):
        seen.append((t, set(s)))
        return ExitStatus.COMPLETE if t >= 0.5 else None

    results = environment().run(t_final=2, terminate=stop)
    assert results["exit"] is ExitStatus.COMPLETE and len(results["time"]) == 51
    assert seen[0] == (0.0, {"x", "v", "q", "w", "wind", "rotor_speeds"})
    assert len(environment().run(t_final=2, terminate=False, time_grid="exact")["time"]) == 201


def test_a_controller_returning_nan_exits_with_nan_value():
    controller = SE3Control(crazyflie)
    controller.kp_pos = np.full(3, 1e300)
    env = Environment(vehicle=Multirotor(crazyflie), controller=controller, trajectory=HoverTraj(x0=[1e10, 0, 0]))
    results = env.run(t_final=1)
    assert results["exit"] is ExitStatus.NAN_VALUE and len(results["time"]) == 1


def test_non_finite_values_exit_as_nan_and_inf():
    from rotorfmu.frontend.exits import ExitMonitor

    index = {
        "x": slice(0, 3),
        "v": slice(3, 6),
        "q": slice(6, 10),
        "w": slice(10, 13),
        "wind": slice(13, 16),
        "rotor_speeds": slice(16, 20),
        "cmd": slice(20, 24),
    }
    row = np.zeros(24)
    row[9] = 1
    monitor = ExitMonitor(index, 10, 100, None, 0.25, False, HoverTraj(), np.zeros(3))
    assert not monitor(0, row)
    row[21] = np.nan
    assert monitor(1, row) and monitor.status is ExitStatus.NAN_VALUE and monitor.k == 1
    row[21] = np.inf
    assert monitor(2, row) and monitor.status is ExitStatus.INF_VALUE


# ------------------------------------------------------------------ bad input


@pytest.mark.parametrize(
    "make, culprit",
    [
        (lambda: Multirotor(crazyflie, control_abstraction="cmd_warp"), "control_abstraction"),
        (lambda: environment(sim_rate=0), "sim_rate"),
        (lambda: environment(sim_rate=-100), "sim_rate"),
        (lambda: environment().run(t_final=0.015, time_grid="exact"), "t_final"),
        (lambda: environment().run(t_final=1, time_grid="rotorfmu"), "time_grid"),
        (lambda: environment().run(t_final=-1), "t_final"),
        (lambda: environment().run(terminate="soon"), "terminate"),
        (lambda: environment(estimator=object()), "estimator"),
        (lambda: environment(camera=object()), "camera"),
        (lambda: Multirotor({**crazyflie, "mass": -1.0}), "mass"),
        (lambda: Multirotor(crazyflie, initial_state={**state(), "rotor_speeds": np.ones(3)}), "rotor_speeds"),
        (lambda: Multirotor(crazyflie, initial_state={"x": np.zeros(3)}), "'v'"),
        (lambda: HoverTraj(x0=[0, 0]), "x0"),
        (lambda: ThreeDCircularTraj(yaw_traj="backward"), "yaw_traj='backward'; expected None, 'forward'"),
        (lambda: MinSnap(np.zeros((40, 3)) + np.arange(40)[:, None]), "waypoints"),
        (lambda: ConstantWind(1, np.nan, 0), "ConstantWind"),
        (lambda: LadderWind(Nstep=[0, 1, 1]), "Nstep"),
        (lambda: DrydenGust(altitude=0), "altitude"),
        (lambda: Imu(sampling_rate=0), "sampling_rate"),
        (lambda: MotionCapture(100, mocap_params={"pos_noise_density": np.ones(3)}), "vel_noise_density"),
        (lambda: World({"bounds": {"extents": [0, 1, 0, 1]}}), "extents"),
    ],
)
def test_bad_input_names_the_culprit(make, culprit):
    with pytest.raises(UserError, match=culprit):
        make()


def test_objects_without_the_template_method_are_refused_by_name():
    with pytest.raises(
        UserError,
        match="trajectory: expected a rotorfmu.trajectories object or one with "
        r"update\(t\), got builtins.object",
    ):
        environment(object())
    with pytest.raises(UserError, match="wind_profile: expected .* got builtins.int"):
        environment(wind_profile=3)


def test_rotorpys_null_estimator():
    from rotorpy.estimators.nullestimator import NullEstimator

    results = environment(estimator=NullEstimator()).run(t_final=0.1, time_grid="exact")
    assert results["state_estimate"]["covariance"].shape == (11, 0)


# ------------------------------------------------------------------ noise, seeds, wiring


def test_seeds_reproduce_and_differ_and_follow_numpys_global_seed():
    def run(**kwargs):
        return environment(ThreeDCircularTraj(), wind_profile=DrydenGust(avg_wind=[1, 0, 0], sig_wind=[0.5] * 3)).run(
            t_final=1, use_mocap=True, **kwargs
        )

    a, b, c = run(seed=3), run(seed=3), run(seed=4)
    for group, key in (("state", "x"), ("state", "wind"), ("imu_measurements", "accel"), ("mocap_measurements", "q")):
        assert np.array_equal(a[group][key], b[group][key])
        assert not np.array_equal(a[group][key], c[group][key])
    np.random.seed(11)
    d = run()
    np.random.seed(11)
    assert np.array_equal(d["state"]["x"], run()["state"]["x"])


def test_use_mocap_feeds_the_controller_the_measurements():
    quiet = {
        "pos_noise_density": np.zeros(3),
        "vel_noise_density": np.zeros(3),
        "att_noise_density": np.zeros(3),
        "rate_noise_density": np.zeros(3),
        "vel_artifact_max": 5,
        "vel_artifact_prob": 0.001,
        "rate_artifact_max": 1,
        "rate_artifact_prob": 0.0002,
    }
    truth = environment(ThreeDCircularTraj()).run(t_final=1, seed=1)
    noisy = environment(ThreeDCircularTraj()).run(t_final=1, seed=1, use_mocap=True)
    exact = environment(ThreeDCircularTraj(), mocap=MotionCapture(100, quiet)).run(t_final=1, seed=1, use_mocap=True)
    assert not np.array_equal(noisy["control"]["cmd_motor_speeds"], truth["control"]["cmd_motor_speeds"])
    np.testing.assert_array_equal(exact["control"]["cmd_motor_speeds"], truth["control"]["cmd_motor_speeds"])
    np.testing.assert_array_equal(exact["mocap_measurements"]["x"], truth["state"]["x"])


@pytest.mark.parametrize(
    "wind",
    [
        SinusoidWind(amplitudes=[1, 0.5, 0], frequencies=[0.5, 1, 1]),
        WindTunnel(mag=2, dir=np.array([0, 1, 0]), radius=0.5),
        ConstantWind(1, -1, 0.5),
    ],
)
def test_deterministic_winds_are_sampled_at_the_points(wind):
    results = environment(HoverTraj(x0=[0.3, 0, 0]), wind_profile=wind).run(t_final=1)
    expected = [wind.update(t, x) for t, x in zip(results["time"], results["state"]["x"])]
    np.testing.assert_allclose(results["state"]["wind"], expected, atol=1e-12)


def test_ladder_and_dryden_winds_run():
    for wind in (LadderWind(duration=[0.2, 0.3, 0.5], Nstep=[3, 2, 1]), DrydenGust(sig_wind=[1, 1, 0.5])):
        w = environment(wind_profile=wind).run(t_final=1, seed=2)["state"]["wind"]
        assert w.shape == (101, 3) and len(np.unique(w[:, 0])) > 1


# ------------------------------------------------------------------ system, caching, export


def test_environments_of_one_structure_share_one_loaded_system():
    from rotorfmu.frontend import system

    environment(ThreeDCircularTraj()).run(t_final=0.1)
    before = len(system._SYSTEMS)
    environment(HoverTraj(x0=[1, 2, 3]), params=crazyflie).run(t_final=0.2)
    assert len(system._SYSTEMS) == before


def test_exported_ssp_reproduces_the_run(tmp_path):
    from rotorfmu.cosim.archive import pack
    from rotorfmu.cosim.master import simulate

    env = environment(ThreeDCircularTraj(), wind_profile=DrydenGust(sig_wind=[0.3] * 3))
    results = env.run(t_final=1, seed=5)
    archive = pack(env.system_structure(t_final=1, seed=5), tmp_path / "flight.ssp")
    replay = simulate(archive)
    assert len(replay) == 101
    for i in range(3):
        np.testing.assert_array_equal(replay[f"vehicle.x[{i + 1}]"], results["state"]["x"][:, i])


def test_plot_saves_figures(tmp_path):
    env = environment(ThreeDCircularTraj(), world=World.grid_forest(2, 2, 0.2, 1, 2))
    env.run(t_final=0.5, plot=True, fname=str(tmp_path / "flight"))
    assert [p.name for p in env.figures] == [
        f"flight_{n}.png" for n in ("position", "attitude", "commands", "mocap", "imu", "path")
    ]
    assert all(p.stat().st_size > 10000 for p in env.figures)


def test_master_until_hook_stops_and_includes_the_point():
    from rotorfmu.cosim.master import Master
    from rotorfmu.frontend.system import Layout, cached_system, recorded

    system = cached_system(Layout(4, False, False), 100, 1)
    names = [n for _, group in recorded(Layout(4, False, False)) for n in group]
    calls = []
    with Master(system, record=names) as master:
        results = master.run(until=lambda k, values: calls.append((k, len(values))) or k == 7)
    assert calls[0] == (0, len(names)) and calls[-1][0] == 7 and len(results) == 8
    with Master(system, record=names) as master:
        assert len(master.run(until=lambda k, values: True)) == 1


def test_python_side_objects_evaluate_like_rotorpys(rng):
    from rotorpy.controllers.quadrotor_control import SE3Control as RSE3Control
    from rotorpy.trajectories.minsnap import MinSnap as RMinSnap
    from rotorpy.vehicles.crazyflie_params import quad_params

    state_ = {
        "x": rng.normal(size=3),
        "v": rng.normal(size=3),
        "w": rng.normal(size=3),
        "q": (lambda q: q / np.linalg.norm(q))(rng.normal(size=4)),
    }
    points = np.array([[0, 0, 0], [1, 0, 0.5], [1, 1, 1]])
    ours, theirs = MinSnap(points, v_avg=1.2), RMinSnap(points, v_avg=1.2, verbose=False)
    flat = ThreeDCircularTraj(radius=[1, 0.5, 0.2]).update(0.7)
    expected = RSE3Control(quad_params).update(0.7, state_, flat)
    for key, value in SE3Control(crazyflie).update(0.7, state_, flat).items():
        np.testing.assert_allclose(value, expected[key], rtol=1e-9, atol=1e-12, err_msg=key)
    for t in (0.3, 1.1, 5.0):
        np.testing.assert_allclose(ours.update(t)["x"], theirs.update(t)["x"], atol=1e-6)


def test_verbose_prints_rotorpys_summary(capsys):
    environment().run(t_final=0.2, verbose=True)
    out = capsys.readouterr().out
    assert "SIM TIME -- 0.20 seconds" in out and "EXIT STATUS -- Timeout" in out


def test_a_rotorpy_world_is_taken_as_data():
    from rotorpy.world import World as RWorld

    results = environment(ThreeDCircularTraj(), world=RWorld.empty((-0.5, 0.5, -0.5, 0.5, -0.5, 0.5))).run(t_final=3)
    assert results["exit"] is ExitStatus.COLLISION


def test_attributes_replaced_after_construction_are_used_and_checked():
    env = environment(HoverTraj())
    env.vehicle.initial_state = state(x=(0.2, 0, 0))  # RotorPy's examples set it this way
    env.trajectory = ThreeDCircularTraj(radius=[0.2, 0.2, 0])
    results = env.run(t_final=0.5)
    assert np.array_equal(results["state"]["x"][0], [0.2, 0, 0])
    np.testing.assert_allclose(results["flat"]["x"][0], [0.2, 0, 0])
    with pytest.raises(UserError, match="rotor_speeds"):
        env.vehicle.initial_state = {**state(), "rotor_speeds": np.ones(2)}
    env.sim_rate = -1
    with pytest.raises(UserError, match="sim_rate"):
        env.run(t_final=0.5)


def test_wind_sampling_end_is_rotorpys_timing():
    wind = SinusoidWind(amplitudes=[1, 0.5, 0.2], frequencies=[0.5, 1, 0.3])
    start = environment(wind_profile=wind).run(t_final=0.5)["state"]["wind"]
    end = environment(wind_profile=wind, wind_sampling="end").run(t_final=0.5)["state"]["wind"]
    t = np.arange(51) / 100
    np.testing.assert_allclose(start, [wind.update(s, None) for s in t], atol=1e-12)
    np.testing.assert_allclose(end, [wind.update(s + 0.01, None) for s in t], atol=1e-12)
    with pytest.raises(UserError, match="wind_sampling"):
        environment(wind_sampling="middle")
