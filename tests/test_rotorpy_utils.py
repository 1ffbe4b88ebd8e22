"""RotorPy's utilities and sensor helpers a script calls directly, against RotorPy 3.0.0.

``utils.numpy_encoding`` (the same JSON text, the same arrays back), ``utils.shapes``
(the same polygons and shaded colours), ``OccupancyMap.get_local_2d_occupancy_map`` (the
same slice), and the IMU's and the mocap's ``rate_scale`` and ``measurement``.
"""

import copy
import json

import matplotlib
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

matplotlib.use("Agg")

# RotorPy's test world (its test of the utilities): seven blocks, numpy arrays among plain values
WORLD = {
    "bounds": {"extents": [0, 5.0, 0, 2.0, 0, 13.0]},
    "blocks": [{"extents": [2, 3, 0.0, 2, 0.0, 10.0], "color": [1, 0, 0]}] * 4
    + [{"extents": [2, 3, 0.0, 2, 0.0, 10.0]}] * 3,
    "start": np.array([0, 0, 1]),
    "goal": np.array([4, 0, 2]),
    "resolution": np.array([0.25, 0.25, 0.5]),
    "margin": 0.1,
    "expected_path_length": 20.52,
}


@pytest.mark.parametrize("indent", [None, 2, 4])
def test_numpy_json_is_rotorpys_text_and_round_trips(indent):
    from rotorpy.utils.numpy_encoding import NumpyJSONEncoder as Theirs
    from rotorpy.utils.numpy_encoding import to_ndarray as their_to_ndarray

    from rotorfmu.utils.numpy_encoding import NumpyJSONEncoder, to_ndarray

    data = dict(copy.deepcopy(WORLD), grid=np.arange(6.0).reshape(2, 3), ragged=[[1, 2], [3, 4, 5]], names=["a", "b"])
    text = json.dumps(data, cls=NumpyJSONEncoder, indent=indent)
    assert text == json.dumps(data, cls=Theirs, indent=indent)
    assert max(len(line) for line in text.splitlines()) <= 80 + 8  # short values stay on one line
    ours, theirs = to_ndarray(json.loads(text)), their_to_ndarray(json.loads(text))
    for key in ("start", "goal", "resolution", "grid"):
        assert isinstance(ours[key], np.ndarray) and ours[key].dtype == np.float64
        np.testing.assert_array_equal(ours[key], data[key])
        np.testing.assert_array_equal(ours[key], theirs[key])
    np.testing.assert_array_equal(ours["bounds"]["extents"], WORLD["bounds"]["extents"])
    assert [list(r) for r in ours["ragged"]] == [[1, 2], [3, 4, 5]] and ours["names"] == theirs["names"] == ["a", "b"]
    assert ours["margin"] == 0.1 and ours["expected_path_length"] == 20.52


def _faces_and_colours(shape):
    return np.array(shape.polyc._faces), np.asarray(shape.polyc.get_facecolor())


def test_shapes_draw_rotorpys_polygons_and_shading():
    import matplotlib.pyplot as plt
    from rotorpy.utils import shapes as theirs

    from rotorfmu.utils import shapes as ours

    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    corners = np.array([(1, 1, 1), (-1, 1, 1), (-1, -1, 1), (1, -1, 1)])
    makers = [
        lambda m: m.Face(ax, corners, facecolors="r", alpha=0.5),
        lambda m: m.Cuboid(ax, 1, 2, 3, facecolors="b", alpha=0.3, linewidth=1, edgecolors="k"),
        lambda m: m.Cuboid(ax, 0.5, 0.5, 0.5, shade=False, facecolors="g"),
        lambda m: m.Cylinder(ax, 0.2, 0.05, color="m"),
        lambda m: m.Cylinder(ax, 0.1, 0.3, n_pts=5, color=(0.2, 0.4, 0.6)),
    ]
    rotation = Rotation.from_rotvec([0.3, -0.7, 0.4]).as_matrix()
    for make in makers:
        mine, rotorpys = make(ours), make(theirs)
        for position, R in ((np.zeros(3), np.eye(3)), (np.array([0.5, -1.0, 2.0]), rotation)):
            mine.transform(position.copy(), R)
            rotorpys.transform(position.copy(), R)
            (faces, colours), (their_faces, their_colours) = _faces_and_colours(mine), _faces_and_colours(rotorpys)
            np.testing.assert_allclose(faces, their_faces, atol=1e-12)
            np.testing.assert_allclose(colours, their_colours, atol=1e-12)
        assert mine.polyc.get_alpha() == rotorpys.polyc.get_alpha()
    shaded = np.asarray(ours.Cuboid(ax, 1, 1, 1, facecolors="b").polyc.get_facecolor())
    assert shaded[:, 2].max() == pytest.approx(1.0) and shaded[:, 2].min() == pytest.approx(0.5)  # lit to dark
    quad = ours.Quadrotor(ax)
    quad.transform(position=np.array([[0.8, 0.8, 0.8]]), rotation=rotation)  # RotorPy passes (1, 3)
    tip = np.array(quad.arms[0].get_data_3d())[:, 1]
    assert np.linalg.norm(tip - 0.8) == pytest.approx(0.125)
    plt.close(fig)


def test_local_2d_occupancy_map_is_rotorpys():
    from rotorpy.utils.occupancy_map import OccupancyMap as TheirMap
    from rotorpy.world import World as TheirWorld

    from rotorfmu.utils.occupancy_map import OccupancyMap
    from rotorfmu.world import World

    data = {
        "bounds": {"extents": [0, 5.0, 0, 3.0, 0, 4.0]},
        "blocks": [{"extents": [2, 3, 0.0, 2, 0.0, 3.0]}, {"extents": [0.5, 1.2, 2.1, 2.9, 1.0, 4.0]}],
    }
    cases = [
        ((2.5, 2.5, 0.5), (1, 1)),
        ((1.3, 0.7, 3.3), (0.4, 10)),
        ((4.9, 0.1, 3.9), (2, 0.5)),
        ((0.3, 2.5, 1.5), (10, 10)),
    ]
    for resolution, margin in (((0.5, 0.5, 0.5), 0.0), ((0.1, 0.1, 0.1), 0.05), ((0.3, 0.2, 0.7), 0.2)):
        ours, theirs = OccupancyMap(World(data), resolution, margin), TheirMap(TheirWorld(data), resolution, margin)
        seen = 0
        for position, region in cases:
            (x, y, local), (their_x, their_y, their_local) = (
                m.get_local_2d_occupancy_map(np.array(position), region_size=region) for m in (ours, theirs)
            )
            assert x == their_x and y == their_y
            assert local.shape == their_local.shape and np.array_equal(local, their_local)
            assert local is ours.local_map
            seen += local.sum()
        assert seen > 0  # the slices cut the blocks


def test_imu_and_mocap_have_rotorpys_rate_scale_and_measurement():
    from rotorpy.sensors.external_mocap import MotionCapture as TheirMocap
    from rotorpy.sensors.imu import Imu as TheirImu

    from rotorfmu.sensors.external_mocap import MotionCapture
    from rotorfmu.sensors.imu import Imu

    state = {
        "x": np.array([1.0, 2.0, 3.0]),
        "v": np.array([0.3, -0.1, 0.2]),
        "q": Rotation.from_rotvec([0.4, -0.2, 1.0]).as_quat(),
        "w": np.array([0.5, -0.2, 0.1]),
    }
    acceleration = {"vdot": np.array([0.2, 1.0, -0.4]), "wdot": np.array([0.3, 0.1, -0.2])}
    for rate in (100, 500):
        ours, theirs = Imu(sampling_rate=rate), TheirImu(sampling_rate=rate)
        assert ours.rate_scale == theirs.rate_scale == np.sqrt(rate / 2)
        mine, rotorpys = (
            ours.measurement(state, acceleration, with_noise=False),
            theirs.measurement(state, acceleration, with_noise=False),
        )
        for key in ("accel", "gyro"):
            np.testing.assert_allclose(mine[key], rotorpys[key], rtol=1e-13, atol=1e-13)
    np.random.seed(0)
    noisy = np.array([Imu(sampling_rate=200).measurement(state, acceleration)["accel"] for _ in range(4000)])
    sigma = Imu().accel_variance * np.sqrt(100)  # density times rate_scale
    np.testing.assert_allclose(noisy.std(axis=0), sigma, rtol=0.06)

    params = {
        "pos_noise_density": 0.01 * np.ones(3),
        "vel_noise_density": 0.02 * np.ones(3),
        "att_noise_density": 0.01 * np.ones(3),
        "rate_noise_density": 0.03 * np.ones(3),
        "vel_artifact_max": 5,
        "vel_artifact_prob": 0,
        "rate_artifact_max": 1,
        "rate_artifact_prob": 0,
    }
    ours, theirs = MotionCapture(100, params), TheirMocap(100, params)
    assert ours.rate_scale == theirs.rate_scale and ours.initialized
    mine, rotorpys = ours.measurement(state), theirs.measurement(state)
    for key in ("x", "q", "v", "w"):
        np.testing.assert_allclose(mine[key], rotorpys[key], rtol=1e-13, atol=1e-15)
    np.random.seed(1)
    positions = np.array([ours.measurement(state, with_noise=True)["x"] for _ in range(4000)])
    np.testing.assert_allclose(positions.std(axis=0), 0.01 * np.sqrt(50), rtol=0.06)
    np.testing.assert_allclose(positions.mean(axis=0), state["x"], atol=3e-3)


def test_random_waypoints_and_minsnap_trajectories_are_rotorpys():
    from rotorpy.utils import trajgen_utils as theirs
    from rotorpy.world import World as TheirWorld

    from rotorfmu.errors import UserError
    from rotorfmu.utils import trajgen_utils as ours
    from rotorfmu.utils.occupancy_map import OccupancyMap
    from rotorfmu.world import World

    data = {"bounds": {"extents": [-5, 5, -5, 5, 0, 4]}, "blocks": [{"extents": [-1, 1, -1, 1, 0, 4]}]}
    options = [
        {},
        {"check_collision": True, "min_distance": 0.5, "max_distance": 4, "world_buffer": 0.5},
        {"end_waypoint": np.array([1.0, 2.0, 2.0]), "world_buffer": 1},
    ]
    for kwargs in options:
        np.random.seed(3)
        expected = theirs.sample_waypoints(6, TheirWorld(data), **kwargs)
        np.random.seed(3)
        waypoints = ours.sample_waypoints(6, World(data), **kwargs)
        np.testing.assert_array_equal(waypoints, expected)
    occupancy = OccupancyMap(World(data), [0.5] * 3, 0.1)
    np.random.seed(3)
    checked = ours.sample_waypoints(6, World(data), **options[1])
    assert not any(occupancy.is_occupied_metric(p) for p in checked)
    assert all(0.5 <= d <= 4 for d in np.linalg.norm(np.diff(checked, axis=0), axis=1))

    times = np.linspace(0, 2, 9)
    for seed in range(3):
        start = np.array([0.1, 0.2, 0.3])
        mine = ours.generate_random_minsnap_traj(World.empty([-10, 10] * 3), 3, 1.0, 1.0, 2.0, start, seed=seed)
        rotorpys = theirs.generate_random_minsnap_traj(
            TheirWorld.empty([-10, 10] * 3), 3, 1.0, 1.0, 2.0, start, seed=seed
        )
        np.testing.assert_allclose(mine.x_poly, rotorpys.x_poly, rtol=1e-8, atol=1e-8)
        for a, b in zip(ours.sample_trajectory(mine, times), theirs.sample_trajectory(rotorpys, times)):
            np.testing.assert_allclose(a, b, rtol=1e-8, atol=1e-8)
    with pytest.raises(UserError, match="min_distance = 2 violates"):
        ours.sample_waypoints(3, World(data), min_distance=2, max_distance=1)
