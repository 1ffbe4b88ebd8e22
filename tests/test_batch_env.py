"""RotorPy's vectorised QuadrotorEnv on a fleet of FMU systems, against RotorPy 3.0.0's own (torch, rk4)."""

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")
pytest.importorskip("torchdiffeq")

from rotorfmu.errors import UserError  # noqa: E402

N = 3
DETERMINISTIC = {"initial_states": "deterministic", "pos_bound": 2, "vel_bound": 0, "params": "fixed"}


def _states():
    return {
        "x": torch.tensor([[0.0, 0, 0], [0.5, -0.5, 0.2], [1, 1, 1]]).double(),
        "v": torch.tensor([[0.0, 0, 0], [0.3, 0, 0], [0, 0, -0.2]]).double(),
        "q": torch.tensor([0, 0, 0, 1.0]).repeat(N, 1).double(),
        "w": torch.zeros(N, 3).double(),
        "wind": torch.zeros(N, 3).double(),
        "rotor_speeds": torch.full((N, 4), 1788.53).double(),
    }


def _pair(mode, **options):
    from rotorpy.learning.quadrotor_environments import QuadrotorEnv as Theirs

    from rotorfmu.learning.quadrotor_environments import QuadrotorEnv
    from rotorfmu.vehicles.crazyflie_params import quad_params

    quad = dict(quad_params, motor_noise_std=0)
    kwargs = dict(control_mode=mode, quad_params=quad, reset_options=DETERMINISTIC, max_time=2, **options)
    return QuadrotorEnv(num_envs=N, initial_states=_states(), **kwargs), Theirs(N, _states(), **kwargs)


@pytest.mark.parametrize("mode", ["cmd_ctbr", "cmd_motor_speeds"])
def test_renamed_vec_env_agrees_with_rotorpys(mode):
    from stable_baselines3.common.vec_env import VecEnv

    ours, theirs = _pair(mode)
    assert isinstance(ours, VecEnv) and ours.num_envs == N
    assert ours.observation_space == theirs.observation_space and ours.action_space == theirs.action_space
    np.testing.assert_array_equal(ours.reset(), theirs.reset())
    rng = np.random.default_rng(0)
    for _ in range(60):
        action = np.clip(0.1 * rng.normal(size=(N, 4)), -1, 1).astype(np.float32)
        if mode == "cmd_ctbr":
            action[:, 0] -= 0.5  # below hover thrust: the vehicles sink and drift
        a, b = ours.step(action), theirs.step(action)
        # float32 observations, RotorPy's float32 derivative: x, v, q to 1e-4, body rates to 1e-3 rad/s
        np.testing.assert_allclose(a[0][:, :10], b[0][:, :10], rtol=0, atol=1e-4)
        np.testing.assert_allclose(a[0][:, 10:], b[0][:, 10:], rtol=0, atol=1e-3)
        np.testing.assert_allclose(a[1], b[1], rtol=0, atol=1e-4)
        np.testing.assert_array_equal(a[2], b[2])
    assert np.all(a[0][:, 2] < _states()["x"][:, 2].numpy() - 0.05) or mode == "cmd_motor_speeds"
    ours.close()


def test_an_env_that_leaves_the_world_is_reset_alone():
    ours, _ = _pair("cmd_vel", world=None)
    ours.reset()
    action = np.zeros((N, 3), dtype=np.float32)
    action[2] = [1.0, 1.0, 1.0]  # env 2 flies out of the +-4 m world at 2 m/s per axis
    seen = None
    for _ in range(300):
        obs, reward, dones, infos = ours.step(action)
        if dones[2]:
            seen = obs, infos
            break
        assert not dones[:2].any()
    assert seen is not None, "env 2 never left the world"
    obs, infos = seen
    assert np.max(infos[2]["terminal_observation"][:3]) > 4.0 and infos[2]["TimeLimit.truncated"] is False
    np.testing.assert_allclose(obs[2, :3], [1, 1, 1], atol=1e-6)  # back at its deterministic start
    assert np.all(np.abs(obs[:2, :3]) < 1.5)  # the others flew on
    ours.close()


def test_nan_action_and_mismatched_batch_name_the_env():
    from rotorfmu.learning.quadrotor_environments import QuadrotorEnv

    env = QuadrotorEnv(num_envs=N, initial_states=_states(), control_mode="cmd_ctbr")
    env.reset(seed=1)
    action = np.zeros((N, 4), dtype=np.float32)
    action[1, 2] = np.nan
    with pytest.raises(UserError) as error:
        env.step(action)
    assert "env 1" in str(error.value) and "finite" in str(error.value) and "\n" not in str(error.value)
    with pytest.raises(UserError) as error:
        env.step(np.zeros((N + 1, 4), dtype=np.float32))
    assert "(4, 4)" in str(error.value) and "(3, 4)" in str(error.value)
    env.close()
    states = _states()
    states["x"] = states["x"][:2]
    with pytest.raises(UserError) as error:
        QuadrotorEnv(num_envs=N, initial_states=states)
    assert "(2, 3)" in str(error.value)


def test_ppo_trains_on_it_and_the_gymnasium_vector_env():
    from stable_baselines3 import PPO

    from rotorfmu.learning.vec_env import QuadrotorVectorEnv, make_default_vec_env

    env = make_default_vec_env(4, control_mode="cmd_ctbr", reset_options={**DETERMINISTIC, "params": "random"})
    env.reset(seed=0)
    masses = {round(env.quad_params.quad_params(i)["mass"], 6) for i in range(4)}
    assert len(masses) == 4 and all(0.027 <= m <= 0.033 for m in masses)  # domain randomisation per env
    model = PPO("MlpPolicy", env, n_steps=16, batch_size=32, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=64)
    env.close()
    vector = QuadrotorVectorEnv(2, control_mode="cmd_vel", max_time=0.05)
    obs, info = vector.reset(seed=3)
    assert obs.shape == (2, 13) and obs.dtype == np.float32
    for _ in range(5):
        obs, reward, terminated, truncated, info = vector.step(np.zeros((2, 3), dtype=np.float32))
    assert truncated.all() and not terminated.any() and "final_obs" in info  # 5 steps of 10 ms: max_time
    vector.close()
