"""Reinforcement learning on rotorfmu's FMU systems (RotorPy's ``rotorpy.learning``).

:class:`QuadrotorEnv` is a ``gymnasium.Env`` with RotorPy's arguments, spaces, action
scaling, rewards and ends; the modules mirror RotorPy's names
(:mod:`.quadrotor_environments`, :mod:`.quadrotor_reward_functions`, :mod:`.learning_utils`).
``QuadrotorEnv(num_envs, initial_states, ...)`` and :func:`make_default_vec_env` are RotorPy's
vectorised environment, a stable-baselines3 ``VecEnv`` on a fleet of FMU systems
(:mod:`.vec_env`, also a gymnasium ``VectorEnv``: :class:`.vec_env.QuadrotorVectorEnv`).
"""

from .learning_utils import crazyflie_randomizations, randomized_params
from .quadrotor_environments import (
    DEFAULT_RESET_OPTIONS,
    QuadrotorEnv,
    make_default_env,
    make_default_vec_env,
)
from .quadrotor_reward_functions import (
    hover_reward,
    hover_reward_positive,
    vec_hover_reward,
    vec_hover_reward_positive,
)

__all__ = [
    "DEFAULT_RESET_OPTIONS",
    "QuadrotorEnv",
    "crazyflie_randomizations",
    "hover_reward",
    "hover_reward_positive",
    "make_default_env",
    "make_default_vec_env",
    "randomized_params",
    "vec_hover_reward",
    "vec_hover_reward_positive",
]
