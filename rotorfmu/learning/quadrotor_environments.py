"""``QuadrotorEnv``: RotorPy's reinforcement-learning environment as a gymnasium ``Env`` on FMUs.

RotorPy 3.0.0's ``rotorpy.learning.quadrotor_environments.QuadrotorEnv`` is a
torch-batched stable-baselines3 ``VecEnv``. This one is a single ``gymnasium.Env``
(vectorise it with ``gymnasium.vector.AsyncVectorEnv``, one process per copy) whose
vehicle is the FMU system of :mod:`rotorfmu.learning.system`, run by
:class:`rotorfmu.cosim.Master`. RotorPy's arguments, spaces, scaling and ends:

**Observation** (``Box(-inf, inf, (13,), float32)``): ``(x, v, q, w)``, the position
(m), velocity (m/s), attitude quaternion (qx, qy, qz, qw) and body rates (rad/s).

**Action** (``Box(-1, 1, (4,), float32)``, ``(3,)`` for ``cmd_vel``), scaled as RotorPy
scales it (clipped to the range), with T_min/max = n k_eta omega_min/max^2:

===================== =====================================================================
``cmd_motor_speeds``  rotor speeds in [rotor_speed_min, rotor_speed_max]
``cmd_motor_thrusts`` rotor thrusts in [k_eta omega_min^2, k_eta omega_max^2]
``cmd_ctbm``          thrust in [T_min, T_max]; moments within +-(f_max |r1_y|, f_max |r1_x|,
                      k_m omega_max^2)
``cmd_ctbr``          thrust in [T_min, T_max]; body rates within +-(7, 7, 3) rad/s
``cmd_ctatt``         thrust in [T_min, T_max]; attitude from xyz Euler angles in +-pi
``cmd_vel``           world velocity within +-2 m/s per axis
===================== =====================================================================

**Reward**: ``reward_fn(observation, action)``, default RotorPy's :func:`hover_reward`.

**Ends**: ``terminated`` when RotorPy's environment stops a vehicle - any velocity
component above 100 m/s, any body rate above 100 rad/s, the position outside the
world's bounds (default world: +-4 m, RotorPy's) - or the state is not finite;
``truncated`` at ``max_time``. ``info`` holds ``t`` and, when terminated, ``exit``.

**Reset** restores a saved FMU state (:meth:`Master.save_state`) instead of
instantiating the FMUs again: the system is saved once right after initialisation, per
vehicle. It then sets every state RotorPy's reset sets - position, velocity, attitude,
body rates, rotor speeds (and the wind, which the wind FMU computes at the new position):
it writes them into the vehicle's and the motors' FMU states (:mod:`.placement`), so
the observation after a reset is RotorPy's, ``(x, v, q, w)`` of the start as float32.
RotorPy's ``reset_options``: ``initial_states`` ``'random'`` (position uniform in
+-``pos_bound``, velocity uniform in +-``vel_bound``, level, no body rates, rotors at the
hover speed), ``'deterministic'`` (the ``initial_state`` argument) or a state dict (used
as given; RotorPy 3.0.0 checks the dict's keys but then copies its own initial states);
``params`` ``'fixed'`` or ``'random'`` (RotorPy's domain randomisation over
``randomization_ranges``, :mod:`.learning_utils`; the action scaling follows the drawn
vehicle, and each drawn vehicle is a new saved system, at most :data:`SAVED_SYSTEMS`).
The stochastic components (motor noise, Dryden gusts) restart from their saved generator
state, so every episode from the same start sees the same noise. On the native FMUs,
whose FMU state is a C struct, a start is the saved hover translated to its position
(exact: the dynamics do not depend on position unless the wind is spatial), and another
velocity, attitude, body rate or rotor speed gets its own saved system.

``render_mode="console"`` prints the time, the position and the reward at each step,
as RotorPy does; ``render_mode="3D"`` draws the vehicle and the wind arrow in the
world with the animation code's shapes (:class:`rotorfmu.utils.shapes.Quadrotor`),
``render_fps`` times per simulated second, into :attr:`QuadrotorEnv.fig`.
"""

import math
from collections import OrderedDict
from typing import ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..errors import UserError
from ..frontend.vehicle import Multirotor, rotor_positions
from ..parameters import crazyflie
from .learning_utils import crazyflie_randomizations, randomized_params
from .placement import Placer
from .quadrotor_reward_functions import hover_reward
from .system import command_inputs, learning_system, recorded

DEFAULT_RESET_OPTIONS = {
    "initial_states": "random",
    "pos_bound": 2,
    "vel_bound": 0,
    "params": "fixed",
    "randomization_ranges": crazyflie_randomizations,
}
CONTROL_MODES = ("cmd_motor_speeds", "cmd_motor_thrusts", "cmd_ctbr", "cmd_ctbm", "cmd_vel", "cmd_ctatt")
MAX_BODY_RATES = np.array([7.0, 7.0, 3.0])  # rad/s, RotorPy's hand-picked limits
MAX_VELOCITY = 2.0  # m/s per axis (RotorPy's 4 / sqrt(4))
SPEED_LIMIT, SPIN_LIMIT = 100.0, 100.0  # RotorPy's environment: m/s, rad/s per component
WORLD_BOUND = 4.0  # m, RotorPy's default free-space world
SAVED_SYSTEMS = 8
STATE_KEYS = (("x", 3), ("v", 3), ("q", 4), ("w", 3))


def minmax_scale(action, low, high):
    """``action`` in [-1, 1] mapped linearly onto [low, high] and clipped there (RotorPy's ``_minmax_scale``)."""
    return np.clip((np.asarray(action, dtype=float) + 1) / 2 * (high - low) + low, low, high)


def euler_xyz_to_quaternion(angles):
    """The quaternion (qx, qy, qz, qw) of extrinsic x-y-z Euler angles (scipy's ``from_euler('xyz')``)."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_euler("xyz", angles).as_quat()


class QuadrotorEnv(gym.Env):
    """A multirotor on rotorfmu's FMUs as a gymnasium environment (see the module docstring).

    Parameters
    ----------
    initial_state : dict, optional
        ``x``, ``v``, ``q``, ``w``, ``rotor_speeds`` (and an ignored ``wind``), the
        state of ``reset_options={'initial_states': 'deterministic'}``; default hover at
        the origin at the hover speed.
    control_mode : str
        What the action commands: one of :data:`CONTROL_MODES` (default ``cmd_vel``, RotorPy's).
    reward_fn : callable
        ``reward_fn(observation, action) -> float``; default :func:`hover_reward`.
    quad_params : dict
        RotorPy's vehicle parameters; default the Crazyflie.
    max_time : float
        Episode length, s (truncation).
    wind_profile : a :mod:`rotorfmu.wind` object, optional
        Default no wind.
    world : rotorfmu.world.World, optional
        Its bounds end an episode; default +-4 m free space.
    sim_rate : float
        Steps per second, Hz.
    aero : bool
        The aerodynamic wrench (rotor drag, parasitic drag, ...).
    render_mode : {None, "console", "3D"}
    render_fps : int
        Frames per second of the 3D rendering.
    reset_options : dict
        RotorPy's (see the module docstring); ``reset(options=...)`` overrides them per call.
    fmus : {"pythonfmu", "native"}
        rotorfmu's own: the pythonfmu FMUs (default) or their native C twins
        (:mod:`rotorfmu.native`, built on demand; the same equations, several times faster).
    """

    metadata: ClassVar[dict] = {
        "render_modes": ["console", "3D"],
        "render_fps": 30,
        "control_modes": list(CONTROL_MODES),
    }

    def __new__(cls, *args, **kwargs):
        # RotorPy 3.0.0's QuadrotorEnv(num_envs, initial_states, ...) is a vectorised environment
        if "num_envs" in kwargs or (args and isinstance(args[0], (int, np.integer)) and not isinstance(args[0], bool)):
            from .vec_env import VecQuadrotorEnv

            return VecQuadrotorEnv(*args, **kwargs)
        return super().__new__(cls)

    def __init__(
        self,
        initial_state=None,
        control_mode="cmd_vel",
        reward_fn=hover_reward,
        quad_params=crazyflie,
        max_time=10,
        wind_profile=None,
        world=None,
        sim_rate=100,
        aero=True,
        render_mode=None,
        render_fps=30,
        reset_options=None,
        fmus="pythonfmu",
    ):
        from ..wind import NoWind, WindTunnel
        from ..world import World

        if control_mode not in CONTROL_MODES:
            raise UserError(f"QuadrotorEnv control_mode {control_mode!r}: choose one of {', '.join(CONTROL_MODES)}")
        if fmus not in ("pythonfmu", "native"):
            raise UserError(f"QuadrotorEnv fmus {fmus!r}: choose 'pythonfmu' or 'native'")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise UserError(f"QuadrotorEnv render_mode {render_mode!r}: choose None, 'console' or '3D'")
        if not (isinstance(sim_rate, (int, float)) and sim_rate > 0 and math.isfinite(sim_rate)):
            raise UserError(f"QuadrotorEnv sim_rate = {sim_rate!r}: must be a positive number (Hz)")
        if not (isinstance(max_time, (int, float)) and max_time > 0 and math.isfinite(max_time)):
            raise UserError(f"QuadrotorEnv max_time = {max_time!r}: must be a positive number of seconds")
        self.control_mode = control_mode
        self.reward_fn = reward_fn
        self.sim_rate = float(sim_rate)
        self.t_step = 1.0 / self.sim_rate
        self.max_time = float(max_time)
        self.max_steps = max(1, round(self.max_time * self.sim_rate))
        self.aero = bool(aero)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": render_fps}
        self.wind_profile = NoWind() if wind_profile is None else wind_profile
        self.world = World.empty([-WORLD_BOUND, WORLD_BOUND] * 3) if world is None else world
        self.reset_options = {**DEFAULT_RESET_OPTIONS, **(reset_options or {})}
        self._translatable = not isinstance(self.wind_profile, WindTunnel)

        self.vehicle = Multirotor(quad_params, control_abstraction=control_mode, aero=self.aero)
        self.nominal_params = self.vehicle.quad_params
        self.num_rotors = n = self.vehicle.num_rotors
        self._use_params(self.nominal_params)
        if initial_state is None:
            initial_state = self._hover([0.0, 0.0, 0.0])
        self.initial_state = self._checked(initial_state)

        self.observation_space = spaces.Box(low=-np.inf, high=np.inf, shape=(13,), dtype=np.float32)
        self.action_space = spaces.Box(low=-1, high=1, shape=(self._action_size(control_mode, n),), dtype=np.float32)
        self.fmus = fmus
        self._system = learning_system(n, self.sim_rate, self.max_time, native=fmus == "native")
        self._inputs = self._action_inputs()
        rotors = range(1, n + 1)
        self._carry = [(f"abstraction.motor_speeds_command[{i}]", f"motors.cmd_motor_speeds[{i}]") for i in rotors]
        self._carry += [(f"motors.rotor_speeds_dot[{i}]", f"vehicle.rotor_speeds_dot[{i}]") for i in rotors]
        # the same as two batched stages (the motors' rate follows from the command set first)
        self._carry_stages = [
            ([source for source, _ in stage], [target for _, target in stage])
            for stage in (self._carry[:n], self._carry[n:])
        ]
        self._saved = OrderedDict()  # start key -> (master, state, first recorded row)
        # None: untried; True: reset writes each start into the one saved system of the vehicle
        # (rotorfmu.learning.placement); False: a saved system per start (the native FMUs' states)
        self._placing = None if fmus == "pythonfmu" else False
        self._placer = Placer(n)
        self._master = None
        self._row = None
        self._offset = np.zeros(3)
        self.t = 0.0
        self.k = 0
        self.reward = 0.0
        self.fig = self.ax = self._drawing = None

    # ------------------------------------------------------------------ set-up

    def _use_params(self, p):
        """Make ``p`` the vehicle of the coming episode: RotorPy's action scaling follows it."""
        self.quad_params = p
        self.hover_speed = math.sqrt(p["mass"] * 9.81 / (self.num_rotors * p["k_eta"]))
        self.rotor_speed_min, self.rotor_speed_max = float(p["rotor_speed_min"]), float(p["rotor_speed_max"])
        self.min_thrust = p["k_eta"] * self.rotor_speed_min**2
        self.max_thrust = p["k_eta"] * self.rotor_speed_max**2
        r1 = rotor_positions(p)[0]
        self.max_moment = np.array(
            [self.max_thrust * abs(r1[1]), self.max_thrust * abs(r1[0]), p["k_m"] * self.rotor_speed_max**2]
        )

    @staticmethod
    def _action_size(mode, rotors):
        """3 for a velocity, one per rotor for motor speeds or thrusts, else 4 (thrust and a 3-vector)."""
        if mode == "cmd_vel":
            return 3
        if mode in ("cmd_motor_speeds", "cmd_motor_thrusts"):
            return rotors
        return 4

    def _action(self, action):
        """``action`` as a float array of the action space's shape, or a UserError naming the expected shape."""
        shape = self.action_space.shape
        expected = f"expected shape {shape} of numbers in [-1, 1] ({self.control_mode})"
        try:
            given = np.asarray(action)
        except (TypeError, ValueError):
            raise UserError(f"QuadrotorEnv.step: action {action!r} is not an array; {expected}") from None
        if given.dtype.kind not in "fiu":
            raise UserError(f"QuadrotorEnv.step: action of dtype {given.dtype}; {expected}")
        if given.shape != shape:
            raise UserError(f"QuadrotorEnv.step: action of shape {given.shape}; {expected}")
        a = given.astype(float)
        if not np.all(np.isfinite(a)):
            raise UserError(f"QuadrotorEnv.step: action {a.tolist()} is not finite; {expected}")
        return a

    def _checked(self, state):
        """``state`` as arrays, checked as :class:`~rotorfmu.Multirotor` checks an initial state."""
        return Multirotor(self.quad_params, initial_state=state).initial_state

    def _hover(self, position):
        return {
            "x": np.asarray(position, dtype=float),
            "v": np.zeros(3),
            "q": np.array([0.0, 0.0, 0.0, 1.0]),
            "w": np.zeros(3),
            "wind": np.zeros(3),
            "rotor_speeds": np.full(self.num_rotors, self.hover_speed),
        }

    def _action_inputs(self):
        n, mode = self.num_rotors, self.control_mode
        if mode in ("cmd_motor_speeds", "cmd_motor_thrusts"):
            names = command_inputs(mode, n)
        elif mode == "cmd_ctbm":
            names = command_inputs("cmd_thrust", n) + command_inputs("cmd_moment", n)
        elif mode == "cmd_ctbr":
            names = command_inputs("cmd_thrust", n) + command_inputs("cmd_w", n)
        elif mode == "cmd_ctatt":
            names = command_inputs("cmd_thrust", n) + command_inputs("cmd_q", n)
        else:
            names = command_inputs("cmd_v", n)
        return [f"abstraction.{name}" for name in names]

    def _parameters(self, state):
        vehicle = Multirotor(
            self.quad_params, initial_state=state, control_abstraction=self.vehicle.control_abstraction, aero=self.aero
        )
        values = {
            "vehicle": vehicle.vehicle_parameters(self.t_step, vehicle.loop_rate()),
            "motors": vehicle.motors_parameters(),
            "abstraction": vehicle.abstraction_parameters(),
            "wind": {**self.wind_profile.fmu_parameters(), "lead_time": 0.0},
        }
        values["motors"]["seed"] = 0
        values["wind"]["seed"] = 1
        return {f"{c}.{name}": v for c, group in values.items() for name, v in group.items()}

    def _start(self, state):
        """The saved system for ``state`` (made on first use) and the position offset to add."""
        from ..cosim.master import Master

        drawn = [
            float(self.quad_params[k])
            for k in ("mass", "k_eta", "k_m", "Ixx", "Iyy", "Izz", "tau_m", "motor_noise_std")
        ]
        if self._placing is not False:  # one saved system per vehicle; reset writes the start into it
            offset, base = np.zeros(3), self._hover([0.0, 0.0, 0.0])
            key = ("placed", *np.round(drawn, 15))
        else:
            offset = state["x"] if self._translatable else np.zeros(3)
            base = dict(state, x=state["x"] - offset)
            key = tuple(np.concatenate([base[k] for k, _ in STATE_KEYS] + [base["rotor_speeds"], drawn]).round(15))
        entry = self._saved.get(key)
        if entry is None:
            master = Master(self._system, parameters=self._parameters(base), record=recorded(self.num_rotors))
            master.initialize()
            saved = master.save_state()
            entry = self._saved[key] = (master, saved, master.results().values[-1].copy())
            while len(self._saved) > SAVED_SYSTEMS:
                _, (old, _, _) = self._saved.popitem(last=False)
                if old is not self._master:
                    old.close()
        else:
            self._saved.move_to_end(key)
        return entry, np.array(offset, dtype=float)

    # ------------------------------------------------------------------ gymnasium API

    def reset(self, seed=None, options=None):
        """Restore the saved system at the episode's start; ``(observation, info)``.

        ``options`` overrides :attr:`reset_options` for this call (RotorPy's keys).
        """
        super().reset(seed=seed)
        options = {**self.reset_options, **(options or {})}
        self._use_params(self._params_of(options))
        state = self._initial_of(options)
        (master, saved, row), self._offset = self._start(state)
        master.restore_state(saved)
        if self._placing is not False:
            placed = self._placer.place(master, state, recorded(self.num_rotors))
            self._placing = placed is not None
            if placed is None:  # not rotorfmu's runtime FMU state: a saved system per start from now on
                master.restore_state(saved)
                (master, saved, row), self._offset = self._start(state)
                master.restore_state(saved)
            else:
                row = np.array(placed)
        self._master = master
        self._row = row.copy()
        self.t, self.k, self.reward = 0.0, 0, 0.0
        if self.render_mode is not None:
            self.render()
        return self._observation(), {"t": 0.0}

    def _params_of(self, options):
        kind = options.get("params", "fixed")
        if kind == "fixed":
            return self.nominal_params
        if kind != "random":
            raise UserError(f"QuadrotorEnv reset: params {kind!r}: expected 'fixed' or 'random'")
        try:
            params = randomized_params(
                self.nominal_params, options.get("randomization_ranges", crazyflie_randomizations), self.np_random
            )
        except ValueError as error:
            raise UserError(f"QuadrotorEnv reset: {error}") from None
        return Multirotor(params).quad_params  # checked as any vehicle's

    def _initial_of(self, options):
        kind = options.get("initial_states", "random")
        if isinstance(kind, dict):
            return self._checked(kind)
        if kind == "deterministic":
            return self.initial_state
        if kind != "random":
            raise UserError(
                f"QuadrotorEnv reset: initial_states {kind!r}: expected 'random', 'deterministic' or a state dict"
            )
        bounds = {}
        for name, default in (("pos_bound", 2), ("vel_bound", 0)):
            value = options.get(name, default)
            try:
                bounds[name] = float(value) if not isinstance(value, (bool, str)) else math.nan
            except (TypeError, ValueError):
                bounds[name] = math.nan
            if not (bounds[name] >= 0 and math.isfinite(bounds[name])):
                raise UserError(f"QuadrotorEnv reset: {name} = {value!r} must be a finite number >= 0 (m or m/s)")
        pos_bound, vel_bound = bounds["pos_bound"], bounds["vel_bound"]
        state = self._hover(self.np_random.uniform(-pos_bound, pos_bound, 3))
        state["v"] = self.np_random.uniform(-vel_bound, vel_bound, 3) if vel_bound > 0 else np.zeros(3)
        return state

    def rescale_action(self, action):
        """The abstraction's command values for ``action`` (RotorPy's scaling), in :attr:`_inputs` order."""
        a = np.asarray(action, dtype=float).reshape(-1)
        mode, n = self.control_mode, self.num_rotors
        if mode == "cmd_motor_speeds":
            return minmax_scale(a, self.rotor_speed_min, self.rotor_speed_max)
        if mode == "cmd_motor_thrusts":
            return minmax_scale(a, self.min_thrust, self.max_thrust)
        if mode == "cmd_vel":
            return minmax_scale(a, -MAX_VELOCITY, MAX_VELOCITY)
        thrust = minmax_scale(a[0], n * self.min_thrust, n * self.max_thrust)
        if mode == "cmd_ctbm":
            rest = minmax_scale(a[1:4], -self.max_moment, self.max_moment)
        elif mode == "cmd_ctbr":
            rest = minmax_scale(a[1:4], -MAX_BODY_RATES, MAX_BODY_RATES)
        else:  # cmd_ctatt
            rest = euler_xyz_to_quaternion(minmax_scale(a[1:4], -np.pi, np.pi))
        return np.concatenate([[thrust], rest])

    def step(self, action):
        """Apply ``action`` over one step of 1/sim_rate; ``(observation, reward, terminated, truncated, info)``."""
        if self._master is None:
            raise UserError("QuadrotorEnv.step before reset(): call reset() first")
        master = self._master
        action = self._action(action)
        master.accessor(self._inputs).set(self.rescale_action(action))
        # The master read the command chain at t_k before the action was known; carry the
        # new command on by hand, so that the action taken at t_k drives [t_k, t_k+1]:
        # abstraction -> motors' command -> motors' rate -> the vehicle's rotor model.
        # (Batched accessors: one FMI call per component and type, kept by the master.)
        for sources, targets in self._carry_stages:
            master.accessor(targets).set(master.accessor(sources).get())
        master.step(1, until=self._capture)
        self.k += 1
        self.t = self.k * self.t_step
        observation = self._observation()
        self.reward = float(self.reward_fn(observation, np.asarray(action)))
        status = self._exit()
        terminated = status is not None
        truncated = not terminated and self.k >= self.max_steps
        info = {"t": self.t}
        if terminated:
            info["exit"] = status
        if self.render_mode is not None:
            self.render()
        return observation, self.reward, terminated, truncated, info

    def _capture(self, k, values):
        self._row = values.copy()
        return False

    def _observation(self):
        row = self._row[:13].copy()
        row[:3] += self._offset
        return row.astype(np.float32)

    def _exit(self):
        row = self._row
        if not np.all(np.isfinite(row[:13])):
            return "NAN_VALUE" if np.isnan(row[:13]).any() else "INF_VALUE"
        if np.any(np.abs(row[3:6]) > SPEED_LIMIT):
            return "OVER_SPEED"
        if np.any(np.abs(row[10:13]) > SPIN_LIMIT):
            return "OVER_SPIN"
        extents = np.asarray(self.world.world["bounds"]["extents"], dtype=float)
        x = row[:3] + self._offset
        if np.any(x < extents[0::2]) or np.any(x > extents[1::2]):
            return "OUT_OF_BOUNDS"
        return None

    @property
    def state(self):
        """The vehicle's state now: ``x``, ``v``, ``q``, ``w``, ``wind``, ``rotor_speeds`` (arrays)."""
        row = self._row
        out, i = {}, 0
        for key, size in STATE_KEYS + (("wind", 3), ("rotor_speeds", self.num_rotors)):
            out[key] = row[i : i + size].copy()
            i += size
        out["x"] += self._offset
        return out

    def render(self):
        """Draw the current state.

        ``console``: one line of time, position and reward (RotorPy's format). ``3D``: the
        vehicle (:class:`rotorfmu.utils.shapes.Quadrotor`, with the wind as an arrow) in
        the world, in :attr:`fig`, redrawn ``render_fps`` times per simulated second, as
        RotorPy's environment draws it; with an interactive matplotlib backend the figure
        is shown as it goes.
        """
        if self.render_mode == "console":
            x = self.state["x"]
            print(
                f"Time: {self.t:3.2f} \t Position: ({x[0]:3.2f}, {x[1]:3.2f}, {x[2]:3.2f}) \t "
                f"Reward: {self.reward:3.2f}"
            )
        elif self.render_mode == "3D":
            self._draw()

    def _draw(self):
        import matplotlib
        import matplotlib.pyplot as plt
        from scipy.spatial.transform import Rotation

        from ..utils.shapes import Quadrotor

        frame = self.k * self.metadata["render_fps"] / self.sim_rate
        if self.k and abs(frame - round(frame)) > 1e-9:
            return
        if self.fig is None:
            self.fig = plt.figure("QuadrotorEnv")
            self.ax = self.fig.add_subplot(projection="3d")
            self.world.draw(self.ax)
            extents = np.asarray(self.world.world["bounds"]["extents"], dtype=float)
            self.ax.set_xlim(*extents[0:2])
            self.ax.set_ylim(*extents[2:4])
            self.ax.set_zlim(*extents[4:6])
            size = 0.04 * float(np.max(extents[1::2] - extents[0::2]))
            self._drawing = Quadrotor(
                self.ax, arm_length=size, rotor_radius=0.6 * size, n_rotors=self.num_rotors, wind=True
            )
            self._title = self.ax.set_title("")
        state = self.state
        self._drawing.transform(state["x"], Rotation.from_quat(state["q"]).as_matrix(), state["wind"])
        self._title.set_text(f"t = {self.t:.2f} s")
        if matplotlib.get_backend().lower() != "agg":
            plt.pause(1e-9)

    def close(self):
        """Free the FMU systems (and the 3D figure)."""
        for master, _, _ in self._saved.values():
            master.close()
        self._saved.clear()
        self._master = None
        if self.fig is not None:
            import matplotlib.pyplot as plt

            plt.close(self.fig)
            self.fig = None


def make_default_env(control_mode="cmd_ctbr", quad_params=crazyflie, **kwargs):
    """A :class:`QuadrotorEnv` with RotorPy's ``make_default_vec_env`` settings for one vehicle (max_time 5 s)."""
    return QuadrotorEnv(
        control_mode=control_mode, quad_params=quad_params, max_time=kwargs.pop("max_time", 5), **kwargs
    )


def make_default_vec_env(num_envs, quad_params=crazyflie, control_mode="cmd_vel", device="cpu", **kwargs):
    """RotorPy's ``make_default_vec_env``: :func:`rotorfmu.learning.vec_env.make_default_vec_env`."""
    from .vec_env import make_default_vec_env as make

    return make(num_envs, quad_params, control_mode, device, **kwargs)
