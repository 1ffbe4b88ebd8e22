"""RotorPy's 2-D range sensor as the RangeSensor FMU: against RotorPy 3.0.0's TwoDRangeSensor."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rotorfmu.errors import UserError
from rotorfmu.sensors.range_sensors import TwoDRangeSensor
from rotorfmu.world import World


def forest():
    np.random.seed(4)
    world = World.random_forest([8, 8, 3], 0.6, 3, 10)
    world.world["bounds"]["extents"] = [-1, 9, -1, 9, 0, 3]
    return World(world.world)


@pytest.mark.parametrize(
    "options", [{}, {"angular_resolution": 7, "angular_fov": 200, "fixed_heading": False, "Dmax": 4.0}]
)
def test_ranges_are_rotorpys(options):
    from rotorpy.sensors.range_sensors import TwoDRangeSensor as TheirSensor
    from rotorpy.world import World as TheirWorld

    world = forest()
    ours, theirs = TwoDRangeSensor(world, 100, **options), TheirSensor(TheirWorld(world.world), 100, **options)
    assert ours.N_rays == theirs.N_rays
    rng = np.random.default_rng(1)
    for _ in range(40):
        state = {
            "x": np.append(rng.uniform(0, 8, 2), 1.0),
            "q": Rotation.from_euler("zyx", [rng.uniform(-3, 3), 0.1, -0.05]).as_quat(),
        }
        np.testing.assert_allclose(
            ours.measurement(state, with_noise=False),
            theirs.measurement(state, with_noise=False),
            rtol=1e-12,
            atol=1e-12,
        )


def ranges_along_the_circle(world, t_final, **options):
    """The sensor (``options``, 100 Hz) on a Crazyflie flying RotorPy's circle, yawing, for ``t_final`` s in
    ``world``: (the sensor, its recorded ranges), the ranges checked against RotorPy's sensor at every
    recorded state."""
    from rotorpy.sensors.range_sensors import TwoDRangeSensor as TheirSensor
    from rotorpy.world import World as TheirWorld

    from rotorfmu.controllers.quadrotor_control import SE3Control
    from rotorfmu.environments import Environment
    from rotorfmu.trajectories.circular_traj import ThreeDCircularTraj
    from rotorfmu.vehicles.crazyflie_params import quad_params
    from rotorfmu.vehicles.multirotor import Multirotor

    sensor = TwoDRangeSensor(world, 100, **options)
    env = Environment(
        vehicle=Multirotor(quad_params),
        controller=SE3Control(quad_params),
        world=world,
        trajectory=ThreeDCircularTraj(yaw_bool=True),
        sensors=[sensor],
        safety_margin=0.05,
    )
    results = env.run(t_final=t_final)
    ranges = results["range_measurements"]["ranges"]
    assert ranges.shape == (len(results["time"]), sensor.N_rays)
    theirs = TheirSensor(TheirWorld(world.world), 100, **options)
    expected = [
        theirs.measurement({"x": x, "q": q}, with_noise=False)
        for x, q in zip(results["state"]["x"], results["state"]["q"])
    ]
    np.testing.assert_allclose(ranges, expected, rtol=1e-12, atol=1e-12)
    return sensor, ranges


def test_an_environment_records_rotorpys_ranges_along_the_flight():
    world = World(
        {
            "bounds": {"extents": [-3, 3, -3, 3, -1, 3]},
            "blocks": [{"extents": [1.5, 2.0, -0.5, 0.5, -1, 3]}, {"extents": [-2.5, -2.0, -2.5, 2.5, -1, 3]}],
        }
    )
    _, ranges = ranges_along_the_circle(world, 1.5, angular_resolution=15, fixed_heading=False, Dmax=5.0)
    assert ranges.shape == (151, 25)
    assert np.ptp(ranges, axis=0).max() > 0.1 and ranges.min() < 5.0


def test_noise_and_bad_input():
    from rotorfmu.controllers.quadrotor_control import SE3Control
    from rotorfmu.environments import Environment
    from rotorfmu.trajectories.hover_traj import HoverTraj
    from rotorfmu.vehicles.crazyflie_params import quad_params
    from rotorfmu.vehicles.multirotor import Multirotor

    world = World({"bounds": {"extents": [-3, 3, -3, 3, -1, 3]}, "blocks": [{"extents": [1, 2, -1, 1, -1, 3]}]})
    noisy = TwoDRangeSensor(world, 100, noise_density=0.01)
    env = Environment(
        vehicle=Multirotor(quad_params),
        controller=SE3Control(quad_params),
        trajectory=HoverTraj(),
        world=world,
        sensors=[noisy],
    )
    ranges = env.run(t_final=2, seed=3)["range_measurements"]["ranges"]
    ray = int(np.argmin(np.abs(noisy.ray_angles)))  # along +x: the block at 1 m
    assert np.std(ranges[:, ray]) == pytest.approx(0.01 * np.sqrt(50), rel=0.2)
    assert np.mean(ranges[:, ray]) == pytest.approx(1.0, abs=0.01)
    with pytest.raises(UserError, match="Dmax"):
        TwoDRangeSensor(world, 100, Dmin=2, Dmax=1)


def test_any_ray_and_block_count_runs_on_a_sized_fmu():
    """RotorPy's 1-degree sensor (361 rays) in a 70-block forest: beyond the stock FMU's 121 rays and
    64 blocks, it runs on a RangeSensor FMU built with that capacity and records RotorPy's ranges."""
    from rotorfmu.build import fmu_path
    from rotorfmu.cosim.fmu import load_model_description

    posts = [(x, y) for x in range(-8, 9, 2) for y in range(-8, 9, 2) if max(abs(x), abs(y)) > 2][:70]
    blocks = [{"extents": [x - 0.15, x + 0.15, y - 0.15, y + 0.15, -1, 3]} for x, y in posts]
    world = World({"bounds": {"extents": [-9, 9, -9, 9, -1, 3]}, "blocks": blocks})
    sensor, ranges = ranges_along_the_circle(world, 0.3, angular_resolution=1, fixed_heading=False, Dmax=8.0)
    assert sensor.N_rays == 361 and len(sensor.blocks) == 70
    assert sensor.sensor.fmu == "range_sensor[MAX_BLOCKS=70,MAX_RAYS=361]"
    assert ranges.shape == (31, 361)
    assert 0.5 < ranges.min() and (ranges < 8.0).mean() > 0.2  # the forest is seen, not only Dmax
    variables = load_model_description(str(fmu_path(sensor.sensor.fmu)))[1].modelVariables
    assert sum(v.name.startswith("ranges[") for v in variables) == 361
    assert sum(v.name.startswith("block_extents[") for v in variables) == 70 * 4


def test_sized_names_and_their_refusals():
    from rotorfmu.build import BuildError, content_hash, fmu_path, sized_name, split_sized

    name = sized_name("range_sensor", MAX_RAYS=361, MAX_BLOCKS=70)
    assert name == "range_sensor[MAX_BLOCKS=70,MAX_RAYS=361]" and sized_name("range_sensor") == "range_sensor"
    assert split_sized(name) == ("range_sensor", {"MAX_BLOCKS": 70, "MAX_RAYS": 361})
    assert fmu_path(name).parent.name == "RangeSensor.MAX_BLOCKS-70.MAX_RAYS-361"
    assert content_hash(name) != content_hash("range_sensor") != content_hash(sized_name("range_sensor", MAX_RAYS=362))
    with pytest.raises(BuildError, match="needs one line 'MAX_ROTORS = <integer>', found 0"):
        content_hash(sized_name("range_sensor", MAX_ROTORS=9))
    with pytest.raises(ValueError, match="integer >= 1"):
        sized_name("range_sensor", MAX_RAYS=0)
