"""RotorPy's pinhole camera as the Camera FMU: against RotorPy 3.0.0's PinholeCamera."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rotorfmu.errors import UserError
from rotorfmu.sensors.camera import PinholeCamera
from rotorfmu.world import World

# two pillars, the nearer hiding part of the farther; features on both
DATA = {
    "bounds": {"extents": [-4, 4, -4, 4, 0, 3]},
    "blocks": [
        {"extents": [1.5, 1.9, -0.3, 0.3, 0, 1.6], "color": [1, 0, 0]},
        {"extents": [3.0, 3.6, -1.0, 1.0, 0, 2.0], "color": [0, 0, 1]},
    ],
}
INTRINSICS = {
    "fx": 80.0,
    "fy": 80.0,
    "width": 96,
    "height": 64,
    "cx": 48.0,
    "cy": 32.0,
    "dist_coeffs": np.array([-0.05, 0.01, 0.001, -0.002, 0.0]),
}
# camera looking along body +x (camera z = body x, camera x = -body y, camera y = -body z), 5 cm ahead
EXTRINSICS = {
    "position": np.array([0.05, 0.0, 0.0]),
    "orientation": Rotation.from_matrix([[0, -1, 0], [0, 0, -1], [1, 0, 0]]).as_quat(),
}


def worlds():
    from rotorpy.world import World as TheirWorld

    theirs = TheirWorld(DATA, add_features=True, feature_spacing=0.35, seed=1)
    return World.from_rotorpy(theirs), theirs


def test_one_frame_is_rotorpys():
    from rotorpy.sensors.camera import PinholeCamera as TheirCamera

    ours_world, their_world = worlds()
    ours, theirs = PinholeCamera(INTRINSICS, EXTRINSICS), TheirCamera(INTRINSICS, EXTRINSICS)
    rng = np.random.default_rng(2)
    seen = 0
    for _ in range(20):
        state = {
            "x": np.array([rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(0.5, 1.5)]),
            "q": Rotation.from_euler("zyx", rng.normal(0, [0.3, 0.1, 0.1])).as_quat(),
        }
        a, b = ours.measurement(state, ours_world), theirs.measurement(state, their_world)
        np.testing.assert_allclose(a["projected"], b["projected"], rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(a["depth"], b["depth"], rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(a["visible_mask"], b["visible_mask"])
        np.testing.assert_allclose(a["keypoints"], b["keypoints"], atol=1e-9)
        seen += b["visible_mask"].sum()
        hidden = (b["depth"] > 0.05) & ~b["visible_mask"]
        assert hidden.any()  # some in front of the camera are out of the image or occluded
    assert seen > 100


def test_an_environment_records_rotorpys_camera_measurements():
    from rotorpy.sensors.camera import PinholeCamera as TheirCamera

    from rotorfmu.controllers.quadrotor_control import SE3Control
    from rotorfmu.environments import Environment
    from rotorfmu.trajectories.lissajous_traj import TwoDLissajous
    from rotorfmu.vehicles.crazyflie_params import quad_params
    from rotorfmu.vehicles.multirotor import Multirotor

    ours_world, their_world = worlds()
    camera = PinholeCamera(INTRINSICS, EXTRINSICS, frame_rate=20)
    x0 = {
        "x": np.array([0, 0, 1.0]),
        "v": np.zeros(3),
        "q": np.array([0, 0, 0, 1.0]),
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(4, 1788.53),
    }
    env = Environment(
        vehicle=Multirotor(quad_params, initial_state=x0),
        controller=SE3Control(quad_params),
        trajectory=TwoDLissajous(A=0.5, B=0.5, height=1.0, yaw_bool=True),
        world=ours_world,
        camera=camera,
        safety_margin=0.05,
    )
    results = env.run(t_final=1.0)
    frames = results["camera_measurements"]
    n = len(ours_world.get_surface_features())
    assert frames["time"].shape == (21,) and frames["projected"].shape == (21, n, 2)
    assert frames["image"].shape == (21, 64, 96, 3) and frames["image"].dtype == np.uint8
    theirs = TheirCamera(INTRINSICS, EXTRINSICS)
    index = np.searchsorted(results["time"], frames["time"])
    for k, i in enumerate(index):
        b = theirs.measurement({"x": results["state"]["x"][i], "q": results["state"]["q"][i]}, their_world)
        np.testing.assert_allclose(frames["projected"][k], b["projected"], atol=1e-9)
        np.testing.assert_array_equal(frames["visible_mask"][k], b["visible_mask"])
        assert len(frames["keypoints"][k]) == b["visible_mask"].sum()
    assert frames["visible_mask"].any(axis=1).all()
    red = (frames["image"][..., 0] > 200) & (frames["image"][..., 2] < 80)
    assert red.any()  # the near pillar's features are drawn in its colour


def test_bad_camera_input_is_named():
    with pytest.raises(UserError, match="noise_params"):
        PinholeCamera(noise_params={"feature_rate": 3})
    with pytest.raises(UserError, match="dist_coeffs"):
        PinholeCamera({**INTRINSICS, "dist_coeffs": [0, 0]})


def test_more_features_than_the_stock_fmu_holds_run_on_a_sized_camera_fmu():
    """372 features (the stock Camera FMU holds 256) in an Environment: a Camera FMU built for 372."""
    from rotorpy.sensors.camera import PinholeCamera as TheirCamera
    from rotorpy.world import World as TheirWorld

    from rotorfmu.controllers.quadrotor_control import SE3Control
    from rotorfmu.environments import Environment
    from rotorfmu.trajectories.hover_traj import HoverTraj
    from rotorfmu.vehicles.crazyflie_params import quad_params
    from rotorfmu.vehicles.multirotor import Multirotor

    theirs_world = TheirWorld(DATA, add_features=True, feature_spacing=0.25, seed=3)
    world = World.from_rotorpy(theirs_world)
    n = len(world.get_surface_features())
    camera = PinholeCamera(INTRINSICS, EXTRINSICS, frame_rate=10)
    assert n == 372 and camera.sensor.fmu == "camera"  # no world bound yet: the stock FMU
    env = Environment(
        vehicle=Multirotor(quad_params),
        controller=SE3Control(quad_params),
        trajectory=HoverTraj(x0=[0, 0.1, 1.0]),
        world=world,
        camera=camera,
        safety_margin=0.05,
    )
    assert camera.sensor.fmu == "camera[MAX_FEATURES=372]"
    results = env.run(t_final=0.3)
    frames = results["camera_measurements"]
    assert frames["projected"].shape == (4, n, 2)
    theirs = TheirCamera(INTRINSICS, EXTRINSICS)
    for k, i in enumerate(np.searchsorted(results["time"], frames["time"])):
        b = theirs.measurement({"x": results["state"]["x"][i], "q": results["state"]["q"][i]}, theirs_world)
        np.testing.assert_allclose(frames["projected"][k], b["projected"], atol=1e-9)
        np.testing.assert_array_equal(frames["visible_mask"][k], b["visible_mask"])
    assert 20 < frames["visible_mask"][-1].sum() < n


def test_features_are_rotorpys_regular_grid():
    from rotorpy.world import World as TheirWorld

    data = {**DATA, "blocks": [*DATA["blocks"], {"extents": [0, 0.05, 0, 1, 0, 1], "color": "tab:orange"}]}
    for spacing, noise, seed in ((0.2, 0.1, 3), (0.05, 0.0, None), (0.33, 0.05, 7)):
        theirs, ours = TheirWorld(data), World(data)
        their_points, their_meta = theirs.generate_surface_features(spacing=spacing, descriptor_noise=noise, seed=seed)
        points, meta = ours.generate_surface_features(spacing=spacing, descriptor_noise=noise, seed=seed)
        np.testing.assert_array_equal(points, their_points)
        np.testing.assert_allclose(ours.get_feature_colors(), theirs.get_feature_colors(), atol=1e-15)
        assert meta == their_meta
    ours, theirs = World(DATA, add_features=True, seed=4), TheirWorld(DATA, add_features=True, seed=4)
    np.testing.assert_array_equal(ours.get_surface_features(), theirs.get_surface_features())
    np.testing.assert_allclose(ours.get_feature_colors(), theirs.get_feature_colors(), atol=1e-15)  # jitter 0.05


def test_render_any_number_of_features_and_the_camera_pose_are_rotorpys():
    from rotorpy.sensors.camera import PinholeCamera as TheirCamera
    from rotorpy.world import World as TheirWorld

    theirs_world = TheirWorld(DATA)
    theirs_world.generate_surface_features(spacing=0.05, seed=2)
    ours_world = World(DATA)
    ours_world.generate_surface_features(spacing=0.05, seed=2)
    assert len(ours_world.get_surface_features()) > 1000  # beyond the FMU's 256
    ours, theirs = PinholeCamera(INTRINSICS, EXTRINSICS), TheirCamera(INTRINSICS, EXTRINSICS)
    state = {"x": np.array([0.1, -0.2, 1.0]), "q": Rotation.from_euler("zyx", [0.2, 0.05, -0.03]).as_quat()}
    pose, their_pose = ours.compute_camera_pose(state), theirs.compute_camera_pose(state)
    np.testing.assert_allclose(pose["x"], their_pose["x"], atol=1e-15)
    np.testing.assert_allclose(
        Rotation.from_quat(pose["q"]).as_matrix(), Rotation.from_quat(their_pose["q"]).as_matrix(), atol=1e-14
    )
    for with_distortion in (True, False):
        a = ours.render(ours_world, state, splat_radius=2, with_distortion=with_distortion)
        b = theirs.render(theirs_world, state, splat_radius=2, with_distortion=with_distortion)
        np.testing.assert_allclose(a["projected"], b["projected"], rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(a["depth"], b["depth"], rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(a["visible_mask"], b["visible_mask"])
        assert a["image"].dtype == np.float32 and a["image"].shape == b["image"].shape
        assert 100 < a["visible_mask"].sum() < len(a["visible_mask"])


def test_camera_plotter_draws_rotorpys_frustum():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from rotorpy.utils import camera_plotter as theirs

    from rotorfmu.utils import camera_plotter as ours

    pose = {"x": np.array([0.3, -0.4, 1.2]), "q": Rotation.from_rotvec([0.4, -1.1, 0.2]).as_quat()}
    for scale in (1.0, 0.3):
        np.testing.assert_allclose(
            ours.frustum_ray_directions(INTRINSICS, scale), theirs.frustum_ray_directions(INTRINSICS, scale), atol=1e-15
        )
        np.testing.assert_allclose(
            ours.camera_frustum_segments(pose, INTRINSICS, scale),
            theirs.camera_frustum_segments(pose, INTRINSICS, scale),
            atol=1e-14,
        )
        np.testing.assert_allclose(
            ours.camera_triad_segments(pose, scale), theirs.camera_triad_segments(pose, scale), atol=1e-14
        )
    world = World(DATA, add_features=True, feature_spacing=0.3)
    np.testing.assert_array_equal(
        ours.feature_colors(world, len(world.get_surface_features())), world.get_feature_colors()
    )
    np.testing.assert_array_equal(ours.feature_colors(World(DATA), 3), np.full((3, 3), 0.6))
    camera = PinholeCamera(INTRINSICS, EXTRINSICS)
    state = {"x": np.array([0.0, 0.0, 1.0]), "q": np.array([0, 0, 0, 1.0])}
    fig, (ax3d, ax_img) = ours.plot_camera_view(camera, world, state, show_keypoints=True, show_drone=True)
    frame = camera.render(world, state)
    np.testing.assert_array_equal(ax_img.get_images()[0].get_array(), frame["image"])
    assert len(ax3d.lines) >= 8 + 3 and ax_img.get_title() == "Camera View"
    plt.close(fig)
