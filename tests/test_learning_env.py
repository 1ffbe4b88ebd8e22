"""rotorfmu.learning.QuadrotorEnv: gymnasium's checker, seeded rollouts, AsyncVectorEnv, RotorPy's vehicle as truth."""

import copy

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from rotorfmu.errors import UserError
from rotorfmu.learning import QuadrotorEnv, hover_reward, vec_hover_reward
from rotorfmu.vehicles import crazyflie


def rollout(env, seed, steps=200):
    observation, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    observations, rewards = [observation], []
    for _ in range(steps):
        observation, reward, terminated, truncated, _ = env.step(env.action_space.sample())
        observations.append(observation)
        rewards.append(reward)
        if terminated or truncated:
            observation, _ = env.reset()
            observations.append(observation)
    return np.array(observations), np.array(rewards)


@pytest.fixture(scope="module")
def env():
    e = QuadrotorEnv(control_mode="cmd_ctbr", max_time=1.0)
    yield e
    e.close()


@pytest.mark.filterwarnings("ignore:.*Box observation space m:UserWarning")  # RotorPy's unbounded layout
def test_gymnasiums_environment_checker_passes():
    for mode in ("cmd_ctbr", "cmd_vel"):
        e = QuadrotorEnv(control_mode=mode)
        check_env(e, skip_render_check=True)
        assert e.observation_space.shape == (13,) and e.observation_space.dtype == np.float32
        assert e.action_space.shape == ((3,) if mode == "cmd_vel" else (4,))
        e.close()


def test_two_rollouts_with_one_seed_are_identical_and_resets_reuse_the_saved_system(env):
    first, rewards = rollout(env, seed=5)
    master = env._master
    second, rewards_again = rollout(env, seed=5)
    np.testing.assert_array_equal(first, second)
    np.testing.assert_array_equal(rewards, rewards_again)
    other, _ = rollout(env, seed=6)
    assert not np.array_equal(first[0], other[0])
    # 200 steps of 1 s episodes: resets restored one saved FMU state, never new instances
    assert env._master is master and len(env._saved) == 1
    fresh = QuadrotorEnv(control_mode="cmd_ctbr", max_time=1.0)
    np.testing.assert_array_equal(rollout(fresh, seed=5)[0], first)
    fresh.close()


def test_random_starts_follow_rotorpys_reset_options(env):
    observation, _ = env.reset(seed=1)
    assert np.all(np.abs(observation[:3]) <= 2) and np.any(observation[:3] != 0)
    np.testing.assert_array_equal(observation[3:], [0, 0, 0, 0, 0, 0, 1, 0, 0, 0])
    observation, _ = env.reset(seed=1, options={"pos_bound": 0.5, "vel_bound": 1.0})
    assert np.all(np.abs(observation[:6]) <= 1.0) and np.any(observation[3:6] != 0)
    observation, _ = env.reset(options={"initial_states": "deterministic"})
    np.testing.assert_array_equal(observation[:3], [0, 0, 0])
    with pytest.raises(UserError, match="initial_states 'sideways'"):
        env.reset(options={"initial_states": "sideways"})


def test_random_vehicle_parameters_reach_the_fmus():
    """RotorPy's params='random': the drawn mass and k_eta hover with the thrust that hovers them, not the nominal."""
    # a random start within 0 m: level, at rest, the rotors at the drawn vehicle's hover speed
    env = QuadrotorEnv(control_mode="cmd_ctbr", reset_options={"params": "random", "pos_bound": 0})
    env.reset(seed=11)
    drawn = dict(env.quad_params)
    assert 0.027 <= drawn["mass"] <= 0.033 and 2.1e-8 <= drawn["k_eta"] <= 2.5e-8
    assert drawn["mass"] != crazyflie["mass"] and env.max_thrust == drawn["k_eta"] * drawn["rotor_speed_max"] ** 2
    hover = 2 * (drawn["mass"] * 9.81 - 4 * env.min_thrust) / (4 * env.max_thrust - 4 * env.min_thrust) - 1
    for _ in range(100):
        observation, *_ = env.step(np.array([hover, 0, 0, 0], dtype=np.float32))
    assert np.max(np.abs(observation[:6])) < 1e-6  # 1 s of hover: the FMUs fly the drawn vehicle
    env.reset(seed=11)
    assert all(env.quad_params[k] == drawn[k] for k in ("mass", "k_eta")) and len(env._saved) == 1
    env.reset(seed=12)
    assert env.quad_params["mass"] != drawn["mass"] and len(env._saved) == 2
    with pytest.raises(UserError, match="unknown parameter 'wingspan'"):
        env.reset(options={"params": "random", "randomization_ranges": {"wingspan": [1, 2]}})
    env.close()


def test_a_2_process_async_vector_env_steps_like_the_single_env():
    def make():
        return QuadrotorEnv(control_mode="cmd_ctbr", max_time=1.0)

    vector = gym.vector.AsyncVectorEnv([make, make])
    try:
        observations, _ = vector.reset(seed=[3, 4])
        assert observations.shape == (2, 13)
        actions = np.random.default_rng(0).uniform(-1, 1, (20, 2, 4)).astype(np.float32)
        for a in actions:
            observations, rewards, *_ = vector.step(a)
        assert observations.shape == (2, 13) and rewards.shape == (2,)
    finally:
        vector.close()
    single = make()
    single.reset(seed=3)
    for a in actions:
        observation = single.step(a[0])[0]
    np.testing.assert_array_equal(observation, observations[0])
    single.close()


ROTORPY_STATE = {
    "x": np.zeros(3),
    "v": np.zeros(3),
    "q": np.array([0.0, 0, 0, 1]),
    "w": np.zeros(3),
    "wind": np.zeros(3),
}


@pytest.mark.parametrize(
    "mode, control",
    [
        (
            "cmd_motor_speeds",
            lambda env, a: {
                "cmd_motor_speeds": env.rotor_speed_min + (a + 1) / 2 * (env.rotor_speed_max - env.rotor_speed_min)
            },
        ),
        (
            "cmd_ctbr",
            lambda env, a: {
                "cmd_thrust": 4 * (env.min_thrust + (a[0] + 1) / 2 * (env.max_thrust - env.min_thrust)),
                "cmd_w": np.array([7, 7, 3]) * a[1:],
            },
        ),
        ("cmd_vel", lambda env, a: {"cmd_v": 2.0 * a}),
    ],
)
def test_the_vehicle_flies_as_rotorpys_multirotor_under_the_same_scaled_actions(mode, control):
    """RotorPy's own vehicle (scipy RK45 at rtol 1e-10) stepped with RotorPy's scaling of the same actions."""
    from rotorpy.vehicles.multirotor import Multirotor

    env = QuadrotorEnv(control_mode=mode, max_time=2.0)
    observation, _ = env.reset(options={"initial_states": "deterministic"})
    hover = np.full(4, env.hover_speed)
    truth = Multirotor(
        copy.deepcopy(crazyflie),
        initial_state={**ROTORPY_STATE, "rotor_speeds": hover},
        control_abstraction=mode,
        integrator_kwargs={"method": "RK45", "rtol": 1e-10, "atol": 1e-12},
    )
    state = {**copy.deepcopy(ROTORPY_STATE), "rotor_speeds": hover.copy()}
    rng = np.random.default_rng(2)
    size = env.action_space.shape[0]
    for _ in range(100):
        a = np.clip(0.2 * rng.normal(size=size) + (0.1 if mode == "cmd_motor_speeds" else 0.0), -1, 1)
        a = a.astype(np.float32)
        np.testing.assert_allclose(
            env.rescale_action(a), np.concatenate(list(control(env, a.astype(float)).values()), axis=None), rtol=1e-12
        )
        observation, *_ = env.step(a)
        state = truth.step(state, control(env, a.astype(float)), env.t_step)
    env.close()
    assert np.max(np.abs(observation[:3] - state["x"])) < 2e-6  # float32 observations: 2.4e-7 m at 3 m
    assert np.max(np.abs(observation[3:6] - state["v"])) < 5e-6
    assert np.max(np.abs(observation[6:10] - state["q"])) < 1e-5


def tilted_start():
    """A start with every state off hover: position, velocity, attitude, body rates, rotor speeds."""
    from scipy.spatial.transform import Rotation

    return {
        "x": np.array([0.5, -1.0, 0.3]),
        "v": np.array([0.4, -0.2, 0.1]),
        "q": Rotation.from_euler("xyz", [0.2, -0.1, 0.7]).as_quat(),
        "w": np.array([0.3, -0.5, 0.2]),
        "wind": np.zeros(3),
        "rotor_speeds": np.array([1700.0, 1800.0, 1900.0, 2000.0]),
    }


@pytest.mark.parametrize(
    "mode, control",
    [
        ("cmd_ctbr", lambda c: {"cmd_thrust": c[0], "cmd_w": c[1:]}),
        ("cmd_vel", lambda c: {"cmd_v": c}),  # the abstraction reads the start state at t_0
    ],
)
def test_a_reset_to_a_given_state_sets_every_state_and_flies_as_rotorpy(mode, control):
    """RotorPy's reset writes x, v, q, w, wind and rotor speeds; its observation is float32 (x, v, q, w)."""
    from rotorpy.vehicles.multirotor import Multirotor

    env = QuadrotorEnv(control_mode=mode, max_time=2.0)
    env.reset(seed=0)
    master = env._master
    start = tilted_start()
    observation, _ = env.reset(options={"initial_states": start})
    np.testing.assert_array_equal(observation, np.concatenate([start[k] for k in "xvqw"]).astype(np.float32))
    np.testing.assert_array_equal(env.state["rotor_speeds"], start["rotor_speeds"])
    assert env._master is master and len(env._saved) == 1  # the one saved system, the start written into it
    truth = Multirotor(
        copy.deepcopy(crazyflie),
        initial_state=copy.deepcopy(start),
        control_abstraction=mode,
        integrator_kwargs={"method": "RK45", "rtol": 1e-10, "atol": 1e-12},
    )
    state, rng, worst = copy.deepcopy(start), np.random.default_rng(0), np.zeros(4)
    for _ in range(10):
        a = np.clip(0.2 * rng.normal(size=env.action_space.shape[0]), -1, 1).astype(np.float32)
        observation, *_ = env.step(a)
        state = truth.step(state, control(env.rescale_action(a)), env.t_step)
        gaps = [
            np.abs(observation[i : i + n] - state[k]).max()
            for k, i, n in (("x", 0, 3), ("v", 3, 3), ("q", 6, 4), ("w", 10, 3))
        ]
        worst = np.maximum(worst, gaps)
    print(f"{mode}: 10 steps from a tilted, moving start, max |observation - RotorPy| (x, v, q, w) = {worst}")
    # float32 observations; left at hover, the start would be 1e-2 m off in x
    assert worst[0] < 2e-6 and worst[1] < 5e-6 and worst[2] < 1e-5 and worst[3] < 1e-4
    np.testing.assert_allclose(env.state["rotor_speeds"], state["rotor_speeds"], rtol=1e-5)
    env.close()


def test_a_state_it_cannot_edit_falls_back_to_a_saved_system_per_start(monkeypatch):
    """An FMU state that is not rotorfmu's runtime's (the native FMUs' C state): the start gets its own system."""
    from rotorfmu.learning import placement

    monkeypatch.setattr(placement, "_runtime_state", lambda data: None)
    env = QuadrotorEnv(control_mode="cmd_ctbr", max_time=1.0)
    start = tilted_start()
    observation, _ = env.reset(options={"initial_states": start})
    np.testing.assert_array_equal(observation, np.concatenate([start[k] for k in "xvqw"]).astype(np.float32))
    assert env._placing is False and len(env._saved) == 2  # the vehicle's saved hover, then the start's own
    env.close()


def test_random_starts_draw_rotorpys_distributions_into_one_saved_system(env):
    """'random': x and v uniform in +-pos_bound and +-vel_bound, level, no body rates, rotors at hover."""
    env.reset(seed=3)
    master = env._master
    starts = []
    for _ in range(200):
        observation, _ = env.reset(options={"pos_bound": 1.5, "vel_bound": 0.5})
        starts.append(observation)
        np.testing.assert_array_equal(env.state["rotor_speeds"], np.full(4, np.float64(env.hover_speed)))
    starts = np.array(starts, dtype=float)
    assert env._master is master and len(env._saved) == 1
    for columns, bound in ((slice(0, 3), 1.5), (slice(3, 6), 0.5)):
        block = starts[:, columns]
        assert np.all(np.abs(block) <= bound) and np.all(block.max(axis=0) > 0.9 * bound)
        assert np.all(block.min(axis=0) < -0.9 * bound) and np.all(np.abs(block.mean(axis=0)) < 0.15 * bound)
        assert np.all(np.abs(block.std(axis=0) - bound / np.sqrt(3)) < 0.1 * bound)  # uniform's deviation
    np.testing.assert_array_equal(starts[:, 6:], np.tile([0, 0, 0, 1, 0, 0, 0], (200, 1)))


def test_the_native_fmus_give_the_same_episodes():
    """fmus='native': the C twins of the four FMUs, the same rollouts (float32 observations) and resets."""
    python, native = (
        QuadrotorEnv(control_mode="cmd_ctbr", max_time=1.0, fmus=kind) for kind in ("pythonfmu", "native")
    )
    assert "native" in str(native._system.component("vehicle").fmu)
    first, rewards = rollout(python, seed=8, steps=150)
    second, rewards_native = rollout(native, seed=8, steps=150)
    np.testing.assert_allclose(second, first, atol=1e-6)
    np.testing.assert_allclose(rewards_native, rewards, atol=1e-6)
    python.close()
    native.close()


def test_episodes_end_on_rotorpys_conditions():
    env = QuadrotorEnv(control_mode="cmd_motor_speeds", max_time=0.5)
    env.reset(options={"initial_states": "deterministic"})
    steps, truncated = 0, False
    while not truncated:
        _, _, terminated, truncated, info = env.step(np.zeros(4, dtype=np.float32) - 0.03)
        steps += 1
        assert not terminated
    assert steps == 50 and info["t"] == pytest.approx(0.5)
    env.close()
    env = QuadrotorEnv(control_mode="cmd_motor_speeds", max_time=5.0)
    env.reset(options={"initial_states": "deterministic"})
    steps, terminated, truncated = 0, False, False
    while not (terminated or truncated):  # full throttle: up through the world's ceiling at z = 4 m
        observation, _, terminated, truncated, info = env.step(np.ones(4, dtype=np.float32))
        steps += 1
    assert terminated and info["exit"] == "OUT_OF_BOUNDS" and observation[2] > 4.0 and steps < 200
    env.close()


def test_rewards_are_rotorpys():
    o = np.zeros(13)
    o[:3], o[3:6], o[10:13] = [3, 4, 0], [0, 0, 2], [1, 0, 0]
    a = np.array([0.6, 0.8, 0, 0])
    assert hover_reward(o, a) == pytest.approx(-(5 + 0.1 * 2 + 1e-5))
    np.testing.assert_allclose(vec_hover_reward(np.stack([o, o]), np.stack([a, a])), 2 - (5 + 0.2 + 1e-5))


def test_bad_arguments_name_the_culprit():
    with pytest.raises(UserError, match="control_mode 'cmd_warp'"):
        QuadrotorEnv(control_mode="cmd_warp")
    with pytest.raises(UserError, match="render_mode 'human'"):
        QuadrotorEnv(render_mode="human")
    with pytest.raises(UserError, match="sim_rate"):
        QuadrotorEnv(sim_rate=0)
    with pytest.raises(UserError, match="before reset"):
        QuadrotorEnv().step(np.zeros(3, dtype=np.float32))


def test_render_3d_draws_the_vehicle_where_it_is(monkeypatch, capsys):
    """RotorPy's shapes (rotorfmu.utils.shapes) in the world's axes, redrawn render_fps times per second."""
    import matplotlib

    matplotlib.use("Agg")
    from rotorfmu.wind import ConstantWind

    env = QuadrotorEnv(control_mode="cmd_vel", render_mode="3D", render_fps=10, wind_profile=ConstantWind(1, 0, 0))
    env.reset(seed=2)
    for _ in range(10):  # 10 fps at 100 Hz: a frame every 10 steps
        env.step(np.array([0.5, 0.2, 0.3], dtype=np.float32))
    arm = np.array(env._drawing.arms[0].get_data_3d())[:, 0]
    np.testing.assert_allclose(arm, env.state["x"], atol=1e-12)
    assert env.ax.get_title() == "t = 0.10 s" and env.ax.get_xlim() == (-4.0, 4.0)
    wind = np.array(env._drawing.arrow.get_data_3d())
    np.testing.assert_allclose(wind[:, 1] - wind[:, 0], [1, 0, 0], atol=1e-12)
    env.close()
    console = QuadrotorEnv(render_mode="console")
    console.reset(seed=0)
    console.step(np.zeros(3, dtype=np.float32))
    assert capsys.readouterr().out.splitlines()[-1].startswith("Time: 0.01 \t Position: (")
    console.close()
