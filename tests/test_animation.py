"""Animations of a flight: files that play, frames that show the vehicle, its path and the world."""

import numpy as np
import pytest

from rotorfmu.controllers.quadrotor_control import SE3Control
from rotorfmu.environments import Environment
from rotorfmu.errors import UserError
from rotorfmu.trajectories.circular_traj import ThreeDCircularTraj
from rotorfmu.utils.animate import animate, frame_indices
from rotorfmu.vehicles.crazyflie_params import quad_params
from rotorfmu.vehicles.multirotor import Multirotor
from rotorfmu.world import World

WORLD = World(
    {
        "bounds": {"extents": [-2, 2, -2, 2, -0.5, 1.5]},
        "blocks": [{"extents": [-0.3, 0.3, -0.3, 0.3, -0.5, 0.5], "color": [1, 0, 0]}],
    }
)


def circle_flight(t_final=0.6):
    x0 = {
        "x": np.array([1.5, 0, 0]),
        "v": np.array([0, 2.5, 0]),
        "q": np.array([0, 0, 0, 1.0]),
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(4, 1788.53),
    }
    f = 2.5 / (2 * np.pi * 1.5)
    return Environment(
        vehicle=Multirotor(quad_params, initial_state=x0),
        controller=SE3Control(quad_params),
        trajectory=ThreeDCircularTraj(radius=[1.5, 1.5, 0], freq=[f, f, 0]),
        world=WORLD,
    )


def test_frames_are_real_time_at_30_per_second():
    time = np.arange(1002) * 0.01
    index = frame_indices(time)
    assert index[0] == 0 and len(index) == 301 and np.allclose(np.diff(time[index]), 1 / 30, atol=0.01)


def test_animate_bool_saves_a_gif_that_shows_vehicle_path_and_world(tmp_path):
    from PIL import Image, ImageSequence

    env = circle_flight()
    env.run(t_final=0.6, animate_bool=True, animate_wind=True, fname=str(tmp_path / "circle.gif"))
    assert env.animation == str(tmp_path / "circle.gif")
    frames = [np.asarray(f.convert("RGB"), dtype=int) for f in ImageSequence.Iterator(Image.open(env.animation))]
    assert len(frames) == 19  # 0.6 s at 30 frames per second, both ends
    red = lambda f: (f[..., 0] > 200) & (f[..., 1] < 80) & (f[..., 2] < 80)  # noqa: E731 the block
    blue = lambda f: (f[..., 2] > 150) & (f[..., 0] < 100)  # noqa: E731 the path and the arms (C0)
    assert red(frames[0]).sum() > 1000 and red(frames[-1]).sum() > 1000
    assert blue(frames[-1]).sum() > blue(frames[0]).sum()  # the path grows
    assert np.abs(frames[-1] - frames[0]).sum() > 0


def test_mp4_plays_with_the_expected_frames(tmp_path):
    import imageio_ffmpeg
    from scipy.spatial.transform import Rotation

    results = circle_flight().run(t_final=0.5)
    path = tmp_path / "circle.mp4"
    animate(
        results["time"],
        results["state"]["x"],
        Rotation.from_quat(results["state"]["q"]).as_matrix(),
        results["state"]["wind"],
        False,
        WORLD,
        filename=path,
        close_on_finish=True,
    )
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    frames = list(reader)
    assert meta["fps"] == 30 and len(frames) == 16


def test_bad_animation_input_is_named():
    with pytest.raises(UserError, match="position"):
        animate(np.zeros(3), np.zeros((2, 3)), np.zeros((3, 3, 3)), np.zeros((3, 3)), False, None)
    with pytest.raises(UserError, match=r"\.mp4 or \.gif"):
        animate(np.zeros(1), np.zeros((1, 3)), np.eye(3)[None], np.zeros((1, 3)), False, None, filename="a.avi")


def test_rotorfmu_simulate_animate(tmp_path):
    import subprocess
    import sys

    from PIL import Image

    def run(*args):
        return subprocess.run(
            [sys.executable, "-m", "rotorfmu", "simulate", *args],
            capture_output=True,
            text=True,
            cwd=tmp_path,
            timeout=300,
        )

    done = run("--stop-time", "0.5", "--out", "r.csv", "--animate", "flight.gif")
    assert done.returncode == 0, done.stderr
    assert "flight.gif" in done.stdout and Image.open(tmp_path / "flight.gif").n_frames == 16
    refused = run("--stop-time", "0.5", "--animate", "flight.avi")
    assert refused.returncode == 2 and refused.stderr.strip().splitlines() == [
        "rotorfmu: error: --animate flight.avi: an animation is saved as .mp4 or .gif"
    ]
    assert not (tmp_path / "results.csv").exists()
