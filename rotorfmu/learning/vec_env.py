"""RotorPy's vectorised ``QuadrotorEnv(num_envs, ...)``: a stable-baselines3 ``VecEnv`` on a fleet of FMU systems.

Each environment is one vehicle system of :mod:`rotorfmu.batch.system` without a
controller (ControlAbstraction for anything but motor speeds, Motors, Multirotor; native C
FMUs by default); all of them step in one foreign call per step
(:class:`rotorfmu.cosim.fleet.Fleet`). The action is set into each abstraction and its
motor command carried to the motors before the step, so an action taken at t_k acts over
[t_k, t_k+1], as in RotorPy. RotorPy 3.0.0's arguments, spaces, action scaling
(``cmd_vel`` within +-2 m/s, ``cmd_ctbr`` +-7, +-7, +-3 rad/s, thrusts from the rotor range,
...), rewards (:func:`~rotorfmu.learning.quadrotor_reward_functions.vec_hover_reward`),
ends (any |v_i| or |w_i| above 100, outside the world's bounds, ``max_time``) and reset
options (``'random'`` starts uniform in +-``pos_bound`` / +-``vel_bound``, level, rotors at
hover speed; ``'deterministic'``; a state dict; ``params`` ``'random'``: RotorPy's domain
randomisation). An environment that ends is reset at once: its system is replaced by a
fresh one at the new start (:meth:`Fleet.renew`), the others untouched.

Deliberate differences from RotorPy 3.0.0: ``infos[i]["terminal_observation"]`` is
environment i's observation (RotorPy's holds the whole batch); random starts and
randomised parameters come from numpy's generator (``reset(seed=...)``), not torch's;
``reset(options=...)`` uses the options given (RotorPy ignores them); ``render_mode``
``"3D"`` is not drawn. :class:`QuadrotorVectorEnv` is the same engine as a gymnasium
``VectorEnv`` (``terminated`` and ``truncated`` apart, autoreset in the same step).

The class derives from stable-baselines3's ``VecEnv`` when stable-baselines3 is
installed (which imports torch), else from a stand-in with the same methods.
"""

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from scipy.spatial.transform import Rotation

from ..batch.arrays import to_numpy
from ..batch.simulate import make_fleet
from ..batch.system import batch_system, command_inputs, rotor_outputs, state_outputs, wind_inputs
from ..batch.vehicle import BatchedMultirotor, BatchedMultirotorParams, initial_state_arrays
from ..batch.wind import BatchedNoWind
from ..errors import UserError
from ..parameters import crazyflie
from .learning_utils import crazyflie_randomizations, randomized_params
from .quadrotor_reward_functions import vec_hover_reward

CONTROL_MODES = ("cmd_motor_speeds", "cmd_motor_thrusts", "cmd_ctbr", "cmd_ctbm", "cmd_vel", "cmd_ctatt")
DEFAULT_RESET_OPTIONS = {
    "initial_states": "random",
    "pos_bound": 2,
    "vel_bound": 0,
    "params": "fixed",
    "randomization_ranges": crazyflie_randomizations,
}
ROTORPY_HOVER_SPEED = 1788.53
# the commands an action sets, in the order of rescale_action's dict
MODE_COMMANDS = {
    "cmd_motor_speeds": ("cmd_motor_speeds",),
    "cmd_motor_thrusts": ("cmd_motor_thrusts",),
    "cmd_ctbr": ("cmd_thrust", "cmd_w"),
    "cmd_ctbm": ("cmd_thrust", "cmd_moment"),
    "cmd_vel": ("cmd_v",),
    "cmd_ctatt": ("cmd_thrust", "cmd_q"),
}


def _base():
    try:
        from stable_baselines3.common.vec_env import VecEnv
    except ImportError:
        return object
    return VecEnv


def _minmax_scale(x, low, high):
    return np.clip((x + 1) / 2, 0, 1) * (high - low) + low


class VecQuadrotorEnv(_base()):
    """RotorPy's ``QuadrotorEnv(num_envs, initial_states, ...)``: ``num_envs`` vehicles, one FMU system each.

    Parameters
    ----------
    num_envs : int
    initial_states : dict
        ``x``, ``v``, ``q``, ``w``, ``wind``, ``rotor_speeds``: (num_envs, n) tensors or arrays
        (one row for all is repeated).
    control_mode : str
        One of :data:`CONTROL_MODES`.
    reward_fn : callable
        ``reward_fn(observation (B, 13), action (B, a))`` -> (B,).
    quad_params : dict or BatchedMultirotorParams
    device : str or torch.device
        Accepted for RotorPy's signature.
    max_time : float
        Episode length, s.
    wind_profile : object, optional
        A batched wind (``update(t, position)`` -> (B, 3)); default still air.
    world : World, optional
        Default RotorPy's: +-4 m, no blocks.
    sim_rate : float
        Hz.
    aero : bool
    render_mode : str
        ``"None"`` or ``"console"``.
    render_fps, fig, ax, color
        Accepted for RotorPy's signature.
    reset_options : dict, optional
        RotorPy's (:data:`DEFAULT_RESET_OPTIONS`).
    fmus : {"native", "python"}
        The FMUs the vehicles run on.
    """

    metadata = {
        "render_modes": ["None", "3D", "console", "debug"],
        "render_fps": 30,
        "control_modes": list(CONTROL_MODES),
    }

    def __init__(
        self,
        num_envs,
        initial_states=None,
        control_mode="cmd_vel",
        reward_fn=vec_hover_reward,
        quad_params=crazyflie,
        device="cpu",
        max_time=10,
        wind_profile=None,
        world=None,
        sim_rate=100,
        aero=True,
        render_mode="None",
        render_fps=30,
        fig=None,
        ax=None,
        color=None,
        reset_options=None,
        fmus="native",
    ):
        from ..world import World

        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise UserError(f"QuadrotorEnv num_envs = {num_envs!r}: a positive integer")
        if control_mode not in CONTROL_MODES:
            raise UserError(f"QuadrotorEnv control_mode {control_mode!r}: choose one of {', '.join(CONTROL_MODES)}")
        if not (isinstance(sim_rate, (int, float)) and sim_rate > 0 and math.isfinite(sim_rate)):
            raise UserError(f"QuadrotorEnv sim_rate = {sim_rate!r}: must be a positive number (Hz)")
        if not (isinstance(max_time, (int, float)) and max_time > 0 and math.isfinite(max_time)):
            raise UserError(f"QuadrotorEnv max_time = {max_time!r}: must be a positive number of seconds")
        n = self.num_envs = int(num_envs)
        self.device, self.control_mode, self.reward_fn = device, control_mode, reward_fn
        self.sim_rate, self.t_step, self.max_time = sim_rate, 1.0 / sim_rate, max_time
        self.aero, self.fmus = bool(aero), fmus
        self.render_mode = [str(render_mode)] * n
        if isinstance(quad_params, BatchedMultirotorParams):
            if quad_params.num_drones != n:
                raise UserError(f"QuadrotorEnv quad_params: {quad_params.num_drones} vehicles for num_envs = {n}")
            self.quad_params = quad_params
        elif isinstance(quad_params, dict):
            self.quad_params = BatchedMultirotorParams([quad_params] * n, n, device)
        else:
            raise UserError("QuadrotorEnv quad_params: a RotorPy quad_params dict or a BatchedMultirotorParams")
        self._nominal = [self.quad_params.quad_params(i) for i in range(n)]
        rotors = self.quad_params.num_rotors
        if initial_states is None:
            initial_states = _hover_states(n, rotors)
        self.initial_states = initial_state_arrays(initial_states, n, rotors, "QuadrotorEnv")
        self.vehicle_states = {k: v.copy() for k, v in self.initial_states.items()}
        self.observation_space = spaces.Box(low=-np.inf, high=np.inf, shape=(13,), dtype=np.float32)
        shape = (3,) if control_mode == "cmd_vel" else (4,)
        self.action_space = spaces.Box(low=-1, high=1, shape=shape, dtype=np.float32)
        self.world = world if world is not None else World.empty((-4, 4, -4, 4, -4, 4))
        self.wind_profile = wind_profile if wind_profile is not None else BatchedNoWind(n)
        self.reset_options = dict(DEFAULT_RESET_OPTIONS if reset_options is None else reset_options)
        self.t = np.zeros(n)
        self.reward = np.zeros(n)
        self.cum_rewards = np.zeros(n)
        self.reset_infos = [{} for _ in range(n)]
        self._rng = np.random.default_rng()
        self._scales()
        self._vehicles = BatchedMultirotor(
            self.quad_params,
            n,
            self.vehicle_states,
            device,
            control_abstraction=control_mode,
            aero=aero,
            integrator="rk4",
        )
        abstraction = control_mode != "cmd_motor_speeds"
        self._system = batch_system(rotors, abstraction, self.t_step, controller=False, native=fmus == "native")
        commands = MODE_COMMANDS[control_mode]
        self._inputs = [name for c in commands for name in command_inputs(c, rotors, abstraction)] + wind_inputs()
        # before the step: the abstraction's command to the motors, then the motors' response to the
        # command (rotor_speeds_dot) to the vehicle, whose RK4 follows the rotors' lag within the step
        slots = range(1, rotors + 1)
        self._carries = [
            ([f"motors.rotor_speeds_dot[{i}]" for i in slots], [f"vehicle.rotor_speeds_dot[{i}]" for i in slots])
        ]
        if abstraction:
            sources = [f"abstraction.motor_speeds_command[{i}]" for i in slots]
            self._carries.insert(0, (sources, [f"motors.cmd_motor_speeds[{i}]" for i in slots]))
        self._outputs = state_outputs() + rotor_outputs(rotors)
        self._fleet = None
        self._build()

    # ------------------------------------------------------------ the fleet

    def _values(self, index):
        state = {k: v[index] for k, v in self.vehicle_states.items()}
        values = self._vehicles.fmu_parameters(index, state, self.t_step, seed=index)
        command = self._inputs[:-3]
        values.update({name: 0.0 for name in command})
        if self.control_mode in ("cmd_ctatt",):
            values.update({name: v for name, v in zip(command[1:], (0.0, 0.0, 0.0, 1.0))})
        if self.control_mode == "cmd_motor_speeds":
            values.update({name: float(w) for name, w in zip(command, state["rotor_speeds"])})
        values.update({name: float(w) for name, w in zip(self._inputs[-3:], state["wind"])})
        return values

    def _build(self):
        if self._fleet is not None:
            self._fleet.close()
        values = [self._values(i) for i in range(self.num_envs)]
        self._fleet = make_fleet(self._system, values, self._inputs, self._outputs, label="env", carries=self._carries)

    def _renew(self, index):
        if self._fleet.compiled:
            self._fleet.renew(index, self._values(index))
        else:
            self._build()

    def _scales(self):
        p = self.quad_params
        self.rotor_speed_max, self.rotor_speed_min = p.rotor_speed_max.copy(), p.rotor_speed_min.copy()
        self.max_thrust = p.k_eta * self.rotor_speed_max**2
        self.min_thrust = p.k_eta * self.rotor_speed_min**2
        r1 = np.array([_first_rotor(p.quad_params(i)) for i in range(self.num_envs)])
        self.max_roll_moment = self.max_thrust * np.abs(r1[:, 1:2])
        self.max_pitch_moment = self.max_thrust * np.abs(r1[:, 0:1])
        self.max_yaw_moment = p.k_m * self.rotor_speed_max**2
        self.max_roll_br, self.max_pitch_br, self.max_yaw_br = 7.0, 7.0, 3.0
        self.max_vel = 4 / np.sqrt(4)
        self.default_rotor_speed = np.sqrt(p.mass * p.g / (p.num_rotors * p.k_eta))

    # ------------------------------------------------------------ RotorPy's API

    def reset_idx(self, env_idx, options):
        """Reset environment ``env_idx`` (RotorPy's ``reset_idx``): a new start and, if asked, new parameters."""
        mode = options.get("initial_states", "random")
        states = self.vehicle_states
        if isinstance(mode, str) and mode == "random":
            states["x"][env_idx] = self._rng.random(3) * 2 * options["pos_bound"] - options["pos_bound"]
            states["v"][env_idx] = self._rng.random(3) * 2 * options["vel_bound"] - options["vel_bound"]
            states["q"][env_idx] = (0, 0, 0, 1)
            states["w"][env_idx] = 0.0
            states["wind"][env_idx] = 0.0
            states["rotor_speeds"][env_idx] = self.default_rotor_speed[env_idx, 0]
        elif isinstance(mode, str) and mode == "deterministic":
            for key, value in self.initial_states.items():
                states[key][env_idx] = value[env_idx]
        elif isinstance(mode, dict):
            given = initial_state_arrays(mode, self.num_envs, self.quad_params.num_rotors, "reset initial_states")
            for key, value in given.items():
                states[key][env_idx] = value[env_idx]
        else:
            raise UserError(
                f"QuadrotorEnv reset initial_states = {mode!r}: 'random', 'deterministic' or a dict of states"
            )
        self.t[env_idx] = 0.0
        self.reward[env_idx] = 0.0
        self.cum_rewards[env_idx] = 0.0
        if options.get("params", "fixed") == "random":
            ranges = options.get("randomization_ranges", crazyflie_randomizations)
            drawn = randomized_params(self._nominal[env_idx], ranges, self._rng)
            keys = ("mass", "k_eta", "k_m", "Ixx", "Iyy", "Izz", "tau_m", "motor_noise_std")
            self.quad_params._update(env_idx, "randomized", **{k: drawn[k] for k in keys})
            self._scales()

    def reset(self, seed=None, options=None):
        """Reset every environment; returns the observations (num_envs, 13) float32."""
        options = dict(self.reset_options if options is None else options)
        options.setdefault("pos_bound", 2)
        options.setdefault("vel_bound", 0)
        options.setdefault("initial_states", "random")
        if options["pos_bound"] < 0 or options["vel_bound"] < 0:
            raise UserError(
                f"QuadrotorEnv reset: pos_bound = {options['pos_bound']}, vel_bound = "
                f"{options['vel_bound']} violate >= 0"
            )
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        for i in range(self.num_envs):
            self.reset_idx(i, options)
        self._reset_with = options
        self._build()
        self.t = np.zeros(self.num_envs)
        self.reward = np.zeros(self.num_envs)
        self.reset_infos = [{} for _ in range(self.num_envs)]
        self.render()
        return self._get_obs()

    def rescale_action(self, action):
        """RotorPy's action scaling: the control dict of arrays for ``action`` (num_envs, a) in [-1, 1]."""
        n = self.quad_params.num_rotors
        out = {}
        if self.control_mode in ("cmd_ctbm", "cmd_ctbr", "cmd_ctatt"):
            out["cmd_thrust"] = _minmax_scale(action[:, 0:1], n * self.min_thrust, n * self.max_thrust)
        if self.control_mode == "cmd_ctbm":
            out["cmd_moment"] = np.hstack(
                [
                    _minmax_scale(action[:, 1:2], -self.max_roll_moment, self.max_roll_moment),
                    _minmax_scale(action[:, 2:3], -self.max_pitch_moment, self.max_pitch_moment),
                    _minmax_scale(action[:, 3:4], -self.max_yaw_moment, self.max_yaw_moment),
                ]
            )
        elif self.control_mode == "cmd_ctbr":
            out["cmd_w"] = np.hstack(
                [
                    _minmax_scale(action[:, 1:2], -self.max_roll_br, self.max_roll_br),
                    _minmax_scale(action[:, 2:3], -self.max_pitch_br, self.max_pitch_br),
                    _minmax_scale(action[:, 3:4], -self.max_yaw_br, self.max_yaw_br),
                ]
            )
        elif self.control_mode == "cmd_motor_speeds":
            out["cmd_motor_speeds"] = _minmax_scale(action, self.rotor_speed_min, self.rotor_speed_max)
        elif self.control_mode == "cmd_motor_thrusts":
            out["cmd_motor_thrusts"] = _minmax_scale(action, self.min_thrust, self.max_thrust)
        elif self.control_mode == "cmd_vel":
            out["cmd_v"] = _minmax_scale(action, -self.max_vel, self.max_vel)
        elif self.control_mode == "cmd_ctatt":
            angles = _minmax_scale(action[:, 1:4], -np.pi, np.pi)
            out["cmd_q"] = Rotation.from_euler("xyz", angles).as_quat()
        return out

    def _checked_action(self, action):
        action = to_numpy(action)
        width = self.action_space.shape[0]
        if action.ndim == 1 and self.num_envs == 1:
            action = action[None, :]
        if action.shape != (self.num_envs, width):
            raise UserError(f"QuadrotorEnv action: shape {tuple(action.shape)}, expected ({self.num_envs}, {width})")
        bad = np.argwhere(~np.isfinite(action))
        if bad.size:
            env, column = bad[0]
            raise UserError(
                f"QuadrotorEnv action: env {env} has {action[env, column]} at index {column} "
                "(actions must be finite, in [-1, 1])"
            )
        return action

    def step(self, action):
        """One step of every environment: ``(observations, rewards, dones, infos)`` (RotorPy's, SB3's)."""
        action = self._checked_action(action)
        control = self.rescale_action(action)
        command = np.hstack([np.asarray(v, dtype=float).reshape(self.num_envs, -1) for v in control.values()])
        fleet = self._fleet
        wind = np.array(to_numpy(self.wind_profile.update(self.t.copy(), self.vehicle_states["x"])), dtype=float)
        fleet.inputs[:, : command.shape[1]] = command
        fleet.inputs[:, -3:] = wind
        fleet.step(np.arange(self.num_envs))
        self._read(wind)
        observation = self._get_obs()
        self.t += self.t_step
        oob = self._is_out_of_bounds()
        time_done = self.t >= self.max_time
        dones = oob | time_done
        self.reward = np.asarray(self.reward_fn(observation, action), dtype=float)
        self.cum_rewards += self.reward
        infos = [{} for _ in range(self.num_envs)]
        self._terminated, self._truncated = oob & ~time_done, time_done
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = observation[i]
            infos[i]["TimeLimit.truncated"] = bool(time_done[i])
            self.reset_idx(i, self._reset_with if hasattr(self, "_reset_with") else self.reset_options)
            self._renew(i)
        if dones.any():
            self._read(self.vehicle_states["wind"], only=np.flatnonzero(dones))
        self.render()
        return self._get_obs(), self.reward, dones, infos

    def _read(self, wind, only=None):
        out = self._fleet.outputs
        rows = slice(None) if only is None else only
        s = self.vehicle_states
        s["x"][rows], s["v"][rows], s["q"][rows], s["w"][rows] = (
            out[rows, 0:3],
            out[rows, 3:6],
            out[rows, 6:10],
            out[rows, 10:13],
        )
        s["rotor_speeds"][rows] = out[rows, 19 : 19 + self.quad_params.num_rotors]
        if only is None:
            s["wind"] = np.array(wind, dtype=float)

    def _is_out_of_bounds(self):
        s, bounds = self.vehicle_states, self.world.world["bounds"]["extents"]
        out = (np.abs(s["v"]) > 100).any(axis=1) | (np.abs(s["w"]) > 100).any(axis=1)
        for axis in range(3):
            out |= (s["x"][:, axis] < bounds[2 * axis]) | (s["x"][:, axis] > bounds[2 * axis + 1])
        return out | ~np.isfinite(s["x"]).all(axis=1)

    def _get_obs(self):
        s = self.vehicle_states
        return np.hstack([s["x"], s["v"], s["q"], s["w"]]).astype(np.float32)

    def _get_reward(self, observation, action):
        return self.reward_fn(observation, action)

    def seed(self, seed=None):
        """Seed the generator of random starts and parameters."""
        self._rng = np.random.default_rng(seed)
        return [seed] * self.num_envs

    def render(self, mode=None):
        """``render_mode="console"``: print the first environments' time, position and reward (RotorPy's)."""
        if self.render_mode[0] == "console":
            for i in range(min(self.num_envs, 10)):
                x = self.vehicle_states["x"][i]
                print(
                    f"env_idx: {i} Time: {self.t[i]:3.2f} \t Position: ({x[0]:3.2f}, {x[1]:3.2f}, {x[2]:3.2f}) "
                    f"\t Reward: {self.reward[i]:3.2f}"
                )

    def close(self):
        """Free every environment's FMUs."""
        if self._fleet is not None:
            self._fleet.close()
            self._fleet = None

    # stable-baselines3's VecEnv API
    def set_attr(self, attr_name, value, indices=None):
        setattr(self, attr_name, value)

    def get_attr(self, attr_name, indices=None):
        return getattr(self, attr_name)

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False] * self.num_envs

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        return None

    def step_async(self, actions):
        self.async_action = actions

    def step_wait(self):
        results = self.step(self.async_action)
        self.async_action = None
        return results


def _first_rotor(quad_params):
    positions = quad_params["rotor_pos"]
    rows = list(positions.values()) if isinstance(positions, dict) else list(positions)
    return np.asarray(rows[0], dtype=float)


def _hover_states(n, rotors):
    return {
        "x": np.zeros((n, 3)),
        "v": np.zeros((n, 3)),
        "q": np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)),
        "w": np.zeros((n, 3)),
        "wind": np.zeros((n, 3)),
        "rotor_speeds": np.full((n, rotors), ROTORPY_HOVER_SPEED),
    }


def make_default_vec_env(num_envs, quad_params=crazyflie, control_mode="cmd_vel", device="cpu", **kwargs):
    """RotorPy's ``make_default_vec_env``: ``num_envs`` vehicles at rest at the origin, rotors at 1788.53 rad/s."""
    states = _hover_states(int(num_envs), 4)
    return VecQuadrotorEnv(
        num_envs, states, control_mode=control_mode, quad_params=quad_params, device=device, **kwargs
    )


class QuadrotorVectorEnv(gym.vector.VectorEnv):
    """The same environments as a gymnasium ``VectorEnv`` (``terminated``/``truncated`` apart, same-step autoreset).

    Parameters are those of :class:`VecQuadrotorEnv`. ``infos["final_obs"]`` holds the last
    observation of an environment that ended at this step (None for the others).
    """

    metadata = {"autoreset_mode": gym.vector.AutoresetMode.SAME_STEP}

    def __init__(self, num_envs, initial_states=None, **kwargs):
        self.env = VecQuadrotorEnv(num_envs, initial_states, **kwargs)
        self.num_envs = self.env.num_envs
        self.single_observation_space = self.env.observation_space
        self.single_action_space = self.env.action_space
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, self.num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, self.num_envs)

    def reset(self, *, seed=None, options=None):
        """Reset every environment: ``(observations, infos)``."""
        return self.env.reset(seed=seed, options=options), {}

    def step(self, actions):
        """``(observations, rewards, terminated, truncated, infos)``; ended environments are reset in the step."""
        observation, reward, dones, infos = self.env.step(actions)
        final = np.empty(self.num_envs, dtype=object)
        for i, info in enumerate(infos):
            final[i] = info.get("terminal_observation")
        extra = {"final_obs": final, "_final_obs": dones.copy()} if dones.any() else {}
        return observation, reward, self.env._terminated.copy(), self.env._truncated.copy(), extra

    def close(self, **kwargs):
        """Free every environment's FMUs."""
        self.env.close()


__all__ = ["VecQuadrotorEnv", "QuadrotorVectorEnv", "make_default_vec_env", "DEFAULT_RESET_OPTIONS"]
