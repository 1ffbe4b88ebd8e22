"""RotorPy's reward functions for quadrotor tasks (``rotorpy.learning.quadrotor_reward_functions``).

The observation is RotorPy's: ``o = (x, v, q, w)``, 13 numbers (position, velocity,
attitude quaternion (qx, qy, qz, qw), body rates); ``a`` is the action in [-1, 1].
With weights ``k = {'x': 1, 'v': 0.1, 'w': 0, 'u': 1e-5}`` (RotorPy's defaults):

    hover_reward            r = -(k_x |x| + k_v |v| + k_w |w| + k_u |a|)
    hover_reward_positive   r = k_x/(1+|x|) + k_v/(1+|v|) + k_w/(1+|w|) + k_u/(1+|a|)
    vec_hover_reward        hover_reward per row of a batch, plus 2 (a survival bonus)
    vec_hover_reward_positive  hover_reward_positive per row of a batch

The vector forms take arrays of shape (..., 13) and (..., n_actions).
"""

import numpy as np

DEFAULT_WEIGHTS = {"x": 1, "v": 0.1, "w": 0, "u": 1e-5}


def _norms(observation, action):
    observation = np.asarray(observation)
    action = np.asarray(action)
    return (
        np.linalg.norm(observation[..., 0:3], axis=-1),
        np.linalg.norm(observation[..., 3:6], axis=-1),
        np.linalg.norm(observation[..., 10:13], axis=-1),
        np.linalg.norm(action, axis=-1),
    )


def hover_reward(observation, action, weights=DEFAULT_WEIGHTS):
    """Minus the weighted distance to hover at the origin (position, velocity, body rates, action)."""
    x, v, w, u = _norms(observation, action)
    return -(weights["x"] * x) - weights["v"] * v - weights["u"] * u - weights["w"] * w


def hover_reward_positive(observation, action, weights=DEFAULT_WEIGHTS):
    """A positive reward growing as position, velocity, body rates and action approach zero."""
    x, v, w, u = _norms(observation, action)
    return weights["x"] / (1 + x) + weights["v"] / (1 + v) + weights["u"] / (1 + u) + weights["w"] / (1 + w)


def vec_hover_reward(observation, action, weights=DEFAULT_WEIGHTS):
    """:func:`hover_reward` for each environment of a batch, plus a survival bonus of 2."""
    return hover_reward(observation, action, weights) + 2


def vec_hover_reward_positive(observation, action, weights=DEFAULT_WEIGHTS):
    """:func:`hover_reward_positive` for each environment of a batch."""
    return hover_reward_positive(observation, action, weights)
