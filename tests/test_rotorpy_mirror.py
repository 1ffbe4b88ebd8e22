"""RotorPy 3.0.0's module tree under rotorfmu: the names a script imports, and the helpers it calls, against RotorPy."""

import importlib

import numpy as np
import pytest

from support.rotorpy_gusts import rotorpy_dryden_gust

# RotorPy module -> names a script imports from it
TREE = {
    "environments": ["Environment"],
    "simulate": ["ExitStatus", "merge_dicts"],
    "world": ["World"],
    "vehicles.multirotor": ["Multirotor"],
    "vehicles.crazyflie_params": ["quad_params"],
    "vehicles.crazyfliebrushless_params": ["quad_params"],
    "vehicles.hummingbird_params": ["quad_params"],
    "vehicles.px4_sihsim_quadx_params": ["quad_params"],
    "controllers.quadrotor_control": ["SE3Control"],
    "trajectories.hover_traj": ["HoverTraj"],
    "trajectories.circular_traj": ["ThreeDCircularTraj"],
    "trajectories.lissajous_traj": ["TwoDLissajous"],
    "trajectories.speed_traj": ["ConstantSpeed"],
    "trajectories.minsnap": ["MinSnap"],
    "trajectories.yaw_controllers": ["ForwardYaw"],
    "wind.default_winds": ["NoWind", "ConstantWind", "SinusoidWind", "LadderWind"],
    "wind.spatial_winds": ["WindTunnel"],
    "sensors.imu": ["Imu"],
    "sensors.external_mocap": ["MotionCapture"],
    "sensors.camera": ["PinholeCamera"],
    "sensors.range_sensors": ["TwoDRangeSensor"],
    "estimators.nullestimator": ["NullEstimator"],
    "estimators.wind_ukf": ["WindUKF"],
    "estimators.wind_ekf": ["WindEKF"],
    "utils.postprocessing": ["unpack_sim_data"],
    "utils.occupancy_map": ["OccupancyMap"],
    "utils.plotter": ["Plotter", "plot_map"],
    "utils.animate": ["animate"],
    "utils.shapes": ["Quadrotor", "Cuboid", "Cylinder", "Face"],
    "utils.numpy_encoding": ["NumpyJSONEncoder", "to_ndarray"],
    "utils.camera_plotter": ["plot_camera_view", "draw_camera_frustum", "draw_camera_triad"],
    "utils.trajgen_utils": ["generate_random_minsnap_traj", "sample_waypoints", "sample_trajectory"],
    "wind.dryden_winds": ["DrydenGust", "DrydenGustLP"],
}


def test_the_px4_parameters_are_rotorpys():
    from rotorpy.vehicles.px4_sihsim_quadx_params import quad_params as theirs

    from rotorfmu.vehicles.px4_sihsim_quadx_params import quad_params as ours

    assert set(ours) == set(theirs)
    for key, value in theirs.items():
        if isinstance(value, dict):
            for k in value:
                np.testing.assert_array_equal(ours[key][k], value[k])
        else:
            np.testing.assert_array_equal(ours[key], value)


@pytest.mark.parametrize("module", list(TREE))
def test_rotorpy_module_tree_is_mirrored(module):
    ours = importlib.import_module(f"rotorfmu.{module}")
    if module == "wind.dryden_winds":  # RotorPy's module imports torch, which may be missing here
        theirs = importlib.import_module(rotorpy_dryden_gust().__module__)
    else:
        theirs = importlib.import_module(f"rotorpy.{module}")
    for name in TREE[module]:
        assert hasattr(theirs, name), (module, name)  # the table lists RotorPy's own names
        assert hasattr(ours, name), (module, name)


def test_todays_names_keep_working():
    import rotorfmu
    from rotorfmu.estimators import NullEstimator, WindUKF  # noqa: F401
    from rotorfmu.frontend.vehicle import Multirotor as Described
    from rotorfmu.sensors import Imu, MotionCapture  # noqa: F401
    from rotorfmu.trajectories import ForwardYaw, HoverTraj, MinSnap, ThreeDCircularTraj  # noqa: F401
    from rotorfmu.wind import ConstantWind, DrydenGust, NoWind, WindTunnel  # noqa: F401

    assert issubclass(rotorfmu.Multirotor, Described)


def _state(x, wind=(0.0, 0.0, 0.0), speeds=469.2):
    return {
        "x": np.array(x, dtype=float),
        "v": np.zeros(3),
        "q": np.array([0, 0, 0, 1.0]),
        "w": np.zeros(3),
        "wind": np.array(wind, dtype=float),
        "rotor_speeds": np.full(4, speeds),
    }


@pytest.mark.parametrize("mode", ["cmd_motor_speeds", "cmd_ctbr", "cmd_vel"])
def test_multirotor_step_and_statedot_match_rotorpy(mode):
    """A script's own loop (RotorPy's multi-vehicle example style) on the hummingbird in a steady wind."""
    from rotorpy.controllers.quadrotor_control import SE3Control as TheirController
    from rotorpy.trajectories.circular_traj import ThreeDCircularTraj as TheirCircle
    from rotorpy.vehicles.multirotor import Multirotor as TheirVehicle

    from rotorfmu.controllers.quadrotor_control import SE3Control
    from rotorfmu.vehicles.hummingbird_params import quad_params
    from rotorfmu.vehicles.multirotor import Multirotor

    tight = {"method": "RK45", "rtol": 1e-10, "atol": 1e-12}
    vehicles = (
        Multirotor(quad_params, control_abstraction=mode),
        TheirVehicle(quad_params, control_abstraction=mode, integrator_kwargs=tight),
    )
    controllers = SE3Control(quad_params), TheirController(quad_params)
    circle = TheirCircle()
    states = [_state([1.0, 0, 0], wind=(0.5, -0.2, 0)), _state([1.0, 0, 0], wind=(0.5, -0.2, 0))]
    dt, worst, worst_accel = 0.01, 0.0, 0.0
    for k in range(150):
        flat = circle.update(k * dt)
        controls = [c.update(k * dt, s, flat) for c, s in zip(controllers, states)]
        accels = [v.statedot(states[1], controls[1], dt) for v in vehicles]  # the same state and command
        states = [v.step(s, u, dt) for v, s, u in zip(vehicles, states, controls)]
        worst = max(worst, np.abs(states[0]["x"] - states[1]["x"]).max())
        worst_accel = max(
            worst_accel,
            np.abs(accels[0]["vdot"] - accels[1]["vdot"]).max(),
            np.abs(accels[0]["wdot"] - accels[1]["wdot"]).max(),
        )
    assert set(states[0]) == set(states[1])
    assert worst < 1e-6 and worst_accel < 1e-9
    np.testing.assert_allclose(states[0]["rotor_speeds"], states[1]["rotor_speeds"], atol=1e-4)
    np.testing.assert_allclose(np.linalg.norm(states[0]["q"]), 1.0, atol=1e-12)


def test_minsnap_polynomials_are_rotorpys():
    from rotorpy.trajectories.minsnap import MinSnap as TheirMinSnap

    from rotorfmu.trajectories.minsnap import MinSnap

    points = np.array([[0, 0, 0], [1, 2, 1], [3, 1, 0.5], [2, -1, 1.0]])
    yaws = [0, 0.5, 1, 0.2]
    ours, theirs = (
        MinSnap(points, yaw_angles=yaws, v_avg=1.2),
        TheirMinSnap(points, yaw_angles=yaws, v_avg=1.2, verbose=False),
    )
    assert ours.x_poly.shape == theirs.x_poly.shape == (3, 3, 8) and ours.yaw_poly.shape == (3, 1, 8)
    np.testing.assert_allclose(ours.x_poly, theirs.x_poly, atol=1e-9)
    np.testing.assert_allclose(ours.yaw_poly, theirs.yaw_poly, atol=1e-9)
    t = 0.3 + ours.t_keyframes[1]
    np.testing.assert_allclose(np.polyval(ours.x_poly[1, 0], t - ours.t_keyframes[1]), ours.update(t)["x"][0])


def test_occupancy_map_is_rotorpys():
    from rotorpy.utils.occupancy_map import OccupancyMap as TheirMap
    from rotorpy.world import World as TheirWorld

    from rotorfmu.utils.occupancy_map import OccupancyMap
    from rotorfmu.world import World

    np.random.seed(3)
    world = World.random_forest([10, 10, 4], 0.5, 3, 8)
    for resolution, margin in (([0.5, 0.5, 0.5], 0.1), ([0.2, 0.3, 0.25], 0.3)):
        ours, theirs = OccupancyMap(world, resolution, margin), TheirMap(TheirWorld(world.world), resolution, margin)
        assert ours.map.shape == theirs.map.shape and ours.map.any()
        assert np.array_equal(ours.map, theirs.map)
        for point in ([1.0, 1.0, 1.0], [5.2, 3.3, 0.5], [-1.0, 0, 0]):
            assert ours.is_occupied_metric(point) == theirs.is_occupied_metric(point)


def test_merge_dicts_stacks_like_rotorpys():
    from rotorpy.simulate import merge_dicts as theirs

    from rotorfmu.simulate import merge_dicts

    dicts = [{"x": np.arange(3) + k, "t": float(k)} for k in range(4)]
    ours = merge_dicts(dicts)
    for key, value in theirs(dicts).items():
        np.testing.assert_array_equal(ours[key], value)


def _rotorpy_loop_times(t_final, dt):
    """RotorPy's loop, as simulate() runs it: check, then t += dt."""
    times = [0]
    while not times[-1] >= t_final:
        times.append(times[-1] + dt)
    return np.array(times, dtype=float)


@pytest.mark.parametrize("t_final", [10.0, 1.234, 0.0])
def test_rotorpy_time_grid(t_final):
    from rotorfmu.environment import rotorpy_times

    times = rotorpy_times(t_final, 100)
    np.testing.assert_array_equal(times, _rotorpy_loop_times(t_final, 1 / 100))
    if t_final == 10.0:
        assert len(times) == 1002


def test_run_accepts_any_t_final_with_rotorpys_samples():
    from rotorfmu.controllers.quadrotor_control import SE3Control
    from rotorfmu.environments import Environment
    from rotorfmu.trajectories.minsnap import MinSnap
    from rotorfmu.vehicles.crazyflie_params import quad_params
    from rotorfmu.vehicles.multirotor import Multirotor

    trajectory = MinSnap(np.array([[0, 0, 0], [0.7, 0.2, 0.1]]), v_avg=1.0)
    env = Environment(vehicle=Multirotor(quad_params), controller=SE3Control(quad_params), trajectory=trajectory)
    results = env.run(t_final=trajectory.t_keyframes[-1])
    np.testing.assert_array_equal(results["time"], _rotorpy_loop_times(trajectory.t_keyframes[-1], 0.01))
    assert results["state"]["x"].shape == (len(results["time"]), 3)
    assert len(env.run(t_final=1, time_grid="exact")["time"]) == 101


ROTORPY_ATTRIBUTES = [
    "mass", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz", "c_Dx", "c_Dy", "c_Dz", "num_rotors", "rotor_speed_min",
    "rotor_speed_max", "k_eta", "k_m", "k_d", "k_z", "k_h", "k_flap", "tau_m", "motor_noise", "k_w", "k_v",
    "kp_att", "kd_att", "g", "rotor_dir", "inertia", "inv_inertia", "weight", "rotor_drag_matrix",
    "drag_matrix", "rotor_geometry", "f_to_TM", "TM_to_f",
]  # fmt: skip


@pytest.mark.parametrize("vehicle", ["crazyflie", "hummingbird", "crazyfliebrushless"])
def test_the_multirotors_parameter_attributes_are_rotorpys(vehicle):
    from rotorpy.vehicles.multirotor import Multirotor as TheirMultirotor

    from rotorfmu.vehicles.multirotor import Multirotor

    params = importlib.import_module(f"rotorpy.vehicles.{vehicle}_params").quad_params
    ours, theirs = Multirotor(params), TheirMultirotor(params)
    for name in ROTORPY_ATTRIBUTES:
        np.testing.assert_allclose(getattr(ours, name), getattr(theirs, name), rtol=1e-14, atol=0, err_msg=name)
    assert set(ours.rotor_pos) == set(theirs.rotor_pos)
    for key, position in theirs.rotor_pos.items():
        np.testing.assert_array_equal(ours.rotor_pos[key], position)


def test_setting_a_parameter_attribute_changes_the_dynamics():
    from rotorpy.vehicles.crazyflie_params import quad_params

    from rotorfmu.vehicles.multirotor import Multirotor

    vehicle = Multirotor(quad_params)
    state = {
        "x": np.zeros(3),
        "v": np.zeros(3),
        "q": np.array([0, 0, 0, 1.0]),
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(4, 2000.0),
    }
    control = {"cmd_motor_speeds": np.full(4, 2000.0)}
    before = vehicle.statedot(state, control, 0.01)["vdot"][2]
    vehicle.mass = 2 * quad_params["mass"]
    assert (
        vehicle.quad_params["mass"] == 2 * quad_params["mass"] and vehicle.weight[2] == -2 * quad_params["mass"] * 9.81
    )
    after = vehicle.statedot(state, control, 0.01)["vdot"][2]
    thrust = 4 * quad_params["k_eta"] * 2000.0**2  # hover-free rotors: thrust / m - g
    assert before == pytest.approx(thrust / quad_params["mass"] - 9.81, rel=1e-9)
    assert after == pytest.approx(thrust / (2 * quad_params["mass"]) - 9.81, rel=1e-9)
    assert vehicle.vehicle_parameters()["mass"] == 2 * quad_params["mass"]
