"""``Environment``: RotorPy's simulation front end, running an SSP system on rotorfmu's master.

A RotorPy 3.0.0 script runs after changing its imports::

    from rotorfmu import Environment, Multirotor, SE3Control
    from rotorfmu.vehicles import crazyflie
    from rotorfmu.trajectories import ThreeDCircularTraj

    env = Environment(vehicle=Multirotor(crazyflie), controller=SE3Control(crazyflie),
                      trajectory=ThreeDCircularTraj(), sim_rate=100)
    results = env.run(t_final=10)
    results["state"]["x"]          # (1001, 3)

The Environment's objects describe FMU components and their parameters; ``run`` wires
them into an SSP system (:mod:`rotorfmu.frontend.system`) and runs it on the master
(:class:`rotorfmu.cosim.Master`) with the exit checks as its per-point hook
(:mod:`rotorfmu.frontend.exits`). There is one engine: no Python-side simulation loop.
Systems of the same structure are loaded once per process; a new Environment only
sets start values. See ``docs/porting-from-rotorpy.md`` for what differs from RotorPy.
"""

import inspect
import math
import time as _clock
from dataclasses import replace

import numpy as np

from .errors import SimulationError, UserError
from .estimators import resolve as _resolve_estimator
from .frontend.arguments import choice, flag, number
from .frontend.controller import SE3Control
from .frontend.convert import rotorpy_results
from .frontend.exits import ExitMonitor, ExitStatus
from .frontend.system import Layout, cached_system, column_index, recorded
from .frontend.system import structure as _structure
from .frontend.user_components import adapter as user_adapter
from .frontend.user_components import is_user_component
from .frontend.vehicle import Multirotor
from .sensors import Imu, MotionCapture
from .systems.components import ComponentDescription, Sensor
from .systems.ports import ports
from .systems.quadrotor import DEFAULT_SENSORS, MOCAP_DEFAULTS
from .wind import NoWind
from .world import World

# RotorPy's Environment mocap: the densities of the default system (rotorfmu.systems.quadrotor)
DEFAULT_MOCAP_PARAMS = {
    **{key: density * np.ones((3,)) for key, density in MOCAP_DEFAULTS.items()},
    "vel_artifact_max": 5,
    "vel_artifact_prob": 0.001,
    "rate_artifact_max": 1,
    "rate_artifact_prob": 0.0002,
}
SEEDED = ("motors", "wind", "imu", "mocap")


def _state_feedback(controller):
    """True for a :class:`rotorfmu.linear.LinearStateFeedback` (the LinearController FMU)."""
    return getattr(controller, "fmu", None) == "linear_controller" and hasattr(controller, "fmu_parameters")


def _expect(obj, component, what, where):
    if getattr(obj, "component", None) != component or not hasattr(obj, "fmu_parameters"):
        raise UserError(f"Environment {where}: expected {what}, got {type(obj).__module__}.{type(obj).__name__}")
    return obj


TIME_GRIDS = ("rotorpy", "exact")
FMU_KINDS = ("pythonfmu", "native")


def rotorpy_times(t_final, sim_rate):
    """RotorPy's sample times for a run to ``t_final``: 0, dt, dt + dt, ... (accumulated in floating point,
    dt = 1/sim_rate) up to and including the first that reaches ``t_final``.

    For 10 s at 100 Hz that is 1002 samples, the 1001st at 9.999999999999831 s.
    """
    dt = 1.0 / sim_rate
    n = int(math.ceil(t_final * sim_rate)) + 2
    times = np.concatenate(([0.0], np.cumsum(np.full(n, dt))))  # cumsum adds one after another, as RotorPy's loop
    return times[: int(np.argmax(times >= t_final)) + 1]


def steps(t_final, sim_rate):
    """The number of steps of 1/sim_rate in t_final, or a UserError if it is not a whole number."""
    n = round(t_final * sim_rate)
    if abs(n - t_final * sim_rate) > 1e-9 * max(1.0, t_final * sim_rate):
        raise UserError(f"t_final = {t_final!r} s is not a multiple of the step 1/sim_rate = {1 / sim_rate!r} s")
    return n


class Environment:
    """A vehicle, its controller, a trajectory, wind, sensors and a world (RotorPy's arguments).

    Parameters
    ----------
    vehicle : Multirotor
    controller : SE3Control or rotorfmu.linear.LinearStateFeedback
        A LinearStateFeedback (any linear design) runs as the LinearController FMU and
        holds its trim (moving with it at forward flight); the trajectory is then only
        recorded.
    trajectory : a :mod:`rotorfmu.trajectories` object
    wind_profile : a :mod:`rotorfmu.wind` object, optional
        Default :class:`~rotorfmu.wind.NoWind`.
    imu : Imu, optional
        Default RotorPy's: noise densities 0.038^2 and 0.01^2, sampled at ``sim_rate``.
    mocap : MotionCapture, optional
        Default RotorPy's Environment mocap (velocity density 0.001), no artifacts.
    world : World, optional
        Bounds and blocks for the collision check (a ``rotorpy.world.World`` is taken
        as its JSON data); default unbounded free space
        (RotorPy's default ±3 m world is never checked either).
    estimator : None, NullEstimator, rotorfmu.estimators.WindUKF, or an object with RotorPy's ``step``
        rotorfmu's WindUKF runs as an FMU in the loop; an object with RotorPy's
        ``step(state, control, imu_measurement, mocap_measurement)`` (RotorPy's
        ``WindUKF``/``WindEKF``, :mod:`rotorfmu.estimators.wind_ukf`, ``.wind_ekf``, a user's)
        runs during the flight in the master's process and is called as RotorPy's loop
        calls it: at t_k, before the controller (:class:`~rotorfmu.estimators.StepEstimator`,
        :mod:`rotorfmu.estimators.online`); its dicts fill ``results['state_estimate']``.
    camera : None or a sensor
        None, or a sensor of rotorfmu's protocol (an object with a ``sensor`` attribute,
        a :class:`rotorfmu.systems.Sensor`, and ``fmu_parameters()``): its FMU joins the
        system, reads the vehicle's outputs and fills ``results[sensor.results]``.
    sim_rate : float
        Communication points per second, Hz (> 0).
    safety_margin : float
        Radius of the collision ball about the vehicle, m.
    wind_sampling : {None, "start", "end"}
        rotorfmu's own: the wind acting over [t_k, t_k+1] is sampled at t_k ("start")
        or, as RotorPy does, at t_k+1 ("end"). None (default): "end" for a user-written
        wind object (it is called as RotorPy calls it), "start" for rotorfmu's winds.
    sensors : sequence of sensors
        rotorfmu's own: further sensors of the protocol described under ``camera``.
    fmus : {"pythonfmu", "native"}
        rotorfmu's own: run on the pythonfmu FMUs (default) or on their native C twins
        (:mod:`rotorfmu.native`, built on demand); a component whose native twin does not
        model its parameters (e.g. an extra sensor without a native twin) stays on its pythonfmu FMU,
        with a warning naming it.

    Notes
    -----
    ``controller``, ``trajectory`` and ``wind_profile`` may be user-written objects with
    RotorPy's template methods (``update(t, state, flat_output)``, ``update(t)``,
    ``update(t, position)``), RotorPy's own included: they run in the master's process
    in place of the FMU of the same name (:mod:`rotorfmu.frontend.user_components`).

    Raises
    ------
    UserError
        For a bad argument, naming it.
    """

    def __init__(
        self,
        vehicle,
        controller,
        trajectory,
        wind_profile=None,
        imu=None,
        mocap=None,
        world=None,
        estimator=None,
        camera=None,
        sim_rate=100,
        safety_margin=0.25,
        wind_sampling=None,
        sensors=(),
        fmus="pythonfmu",
    ):
        self.sim_rate = sim_rate = number(sim_rate, "sim_rate", positive=True)
        self.vehicle = vehicle
        self.controller = controller
        self.trajectory = trajectory
        self.wind_profile = NoWind() if wind_profile is None else wind_profile
        self.imu = (
            Imu(
                p_BS=np.zeros(
                    3,
                ),
                R_BS=np.eye(3),
                sampling_rate=sim_rate,
            )
            if imu is None
            else imu
        )
        self.mocap = (
            MotionCapture(sampling_rate=sim_rate, mocap_params=DEFAULT_MOCAP_PARAMS, with_artifacts=False)
            if mocap is None
            else mocap
        )
        self.world = world
        self.estimator = _resolve_estimator(estimator)
        self.camera = camera
        self.sensors = tuple(sensors)
        self.safety_margin = safety_margin
        self.wind_sampling = wind_sampling
        self.fmus = fmus
        self._check()
        self.safety_margin = number(safety_margin, "safety_margin", nonnegative=True)
        self.result = None

    def _check(self):
        """Check the attributes (also at each run: RotorPy scripts may replace them)."""
        self.sim_rate = number(self.sim_rate, "sim_rate", positive=True)
        self.safety_margin = number(self.safety_margin, "safety_margin", nonnegative=True)
        if self.wind_sampling is not None:
            choice(self.wind_sampling, ("start", "end"), "wind_sampling")
        choice(getattr(self, "fmus", "pythonfmu"), FMU_KINDS, "fmus")
        vehicle, controller = self.vehicle, self.controller
        if not isinstance(vehicle, Multirotor):
            raise UserError(
                f"Environment vehicle: expected rotorfmu.Multirotor, got "
                f"{type(vehicle).__module__}.{type(vehicle).__name__}"
            )
        builtin = isinstance(controller, SE3Control) or _state_feedback(controller)
        if not builtin and not is_user_component(controller, "controller"):
            raise UserError(
                f"Environment controller: expected rotorfmu.SE3Control, "
                f"rotorfmu.linear.LinearStateFeedback or an object with update(t, state, flat_output), "
                f"got {type(controller).__module__}.{type(controller).__name__}"
            )
        if _state_feedback(controller) and vehicle.needs_abstraction:
            raise UserError(
                "Environment: a LinearStateFeedback commands rotor speeds; the vehicle's "
                "control_abstraction must be 'cmd_motor_speeds'"
            )
        if builtin and controller.num_rotors != vehicle.num_rotors:
            raise UserError(
                f"Environment: the controller's quad_params have {controller.num_rotors} rotors, "
                f"the vehicle's {vehicle.num_rotors}"
            )
        if not is_user_component(self.trajectory, "trajectory"):
            _expect(self.trajectory, "trajectory", "a rotorfmu.trajectories object or one with update(t)", "trajectory")
        if not is_user_component(self.wind_profile, "wind"):
            _expect(self.wind_profile, "wind", "a rotorfmu.wind object or one with update(t, position)", "wind_profile")
        _expect(self.imu, "imu", "a rotorfmu.sensors.Imu", "imu")
        _expect(self.mocap, "mocap", "a rotorfmu.sensors.MotionCapture", "mocap")
        if self.world is not None and not isinstance(self.world, World):
            if not isinstance(getattr(self.world, "world", None), dict):
                raise UserError(f"Environment world: expected rotorfmu.world.World, got {type(self.world).__name__}")
            self.world = World.from_rotorpy(self.world)  # e.g. rotorpy.world.World: its data and features
        self.estimator = _resolve_estimator(self.estimator)
        self._extra_sensors()
        if getattr(self.estimator, "num_rotors", vehicle.num_rotors) != vehicle.num_rotors:
            raise UserError(
                f"Environment: the estimator's quad_params have {self.estimator.num_rotors} rotors, "
                f"the vehicle's {vehicle.num_rotors}"
            )

    # ------------------------------------------------------------------ the system

    def _extra_sensors(self):
        """The sensors beyond the IMU and the mocap (``camera`` and ``sensors``), checked."""
        extra = ([] if self.camera is None else [("camera", self.camera)]) + [("sensors", s) for s in self.sensors]
        for where, sensor in extra:
            if not isinstance(getattr(sensor, "sensor", None), Sensor) or not hasattr(sensor, "fmu_parameters"):
                raise UserError(
                    f"Environment {where}: expected a rotorfmu sensor (with .sensor and "
                    f".fmu_parameters()), got {type(sensor).__module__}.{type(sensor).__name__}"
                )
            if hasattr(sensor, "bind_world"):  # a camera sees the environment's world (its FMU is sized by it)
                sensor.bind_world(self.world)
        return [sensor for _, sensor in extra]

    def layout(self, use_mocap=False):
        """The :class:`~rotorfmu.frontend.system.Layout` of this environment's system."""
        estimator = getattr(self.estimator, "measurements", "") if self.estimator.fmu_component() else ""
        layout = Layout(
            self.vehicle.num_rotors,
            self.vehicle.needs_abstraction,
            bool(use_mocap),
            estimator,
            DEFAULT_SENSORS + tuple(s.sensor for s in self._extra_sensors()),
        )
        if _state_feedback(self.controller):
            layout = replace(layout, controller="linear_controller")
        return layout

    def parameter_values(self, seed=None):
        """``{component: {variable: value}}``: every FMU parameter this environment sets.

        Parameters
        ----------
        seed : int, optional
            Seeds of the stochastic components are ``seed``, ``seed + 1``, ...; by default
            they are drawn from numpy's global generator, so ``np.random.seed`` makes a
            run reproducible, as in RotorPy.
        """
        extra = self._extra_sensors()
        seeded = SEEDED + tuple(s.sensor.name for s in extra if ports(s.sensor.fmu).has("seed", "parameter"))
        if seed is None:
            seeds = [int(s) for s in np.random.randint(0, 2**31 - len(SEEDED), size=len(SEEDED))]
            if len(seeded) > len(SEEDED):
                seeds += [int(s) for s in np.random.randint(0, 2**31 - len(seeded), size=len(seeded) - len(SEEDED))]
        else:
            base = int(number(seed, "seed"))
            seeds = [(base + i) % (2**31 - 1) for i in range(len(seeded))]
        users = self.user_components()
        controller = (
            {}
            if "controller" in users
            else self.controller.fmu_parameters(sample_period=1.0 / self.sim_rate)
            if _state_feedback(self.controller)
            else self.controller.fmu_parameters()
        )
        values = {
            "trajectory": {} if "trajectory" in users else self.trajectory.fmu_parameters(),
            "controller": controller,
            "motors": self.vehicle.motors_parameters(),
            "vehicle": self.vehicle.vehicle_parameters(1.0 / self.sim_rate, self._loop_rate()),
            "wind": {
                **({} if "wind" in users else self.wind_profile.fmu_parameters()),
                "lead_time": 1.0 / self.sim_rate if self._wind_sampling() == "end" else 0.0,
            },
            "imu": self.imu.fmu_parameters(),
            "mocap": self.mocap.fmu_parameters(),
        }
        if self.vehicle.needs_abstraction:
            values["abstraction"] = self.vehicle.abstraction_parameters()
        if self.estimator.fmu_component():
            values["estimator"] = self.estimator.fmu_parameters()
        scripts = self.layout().scripts()
        for name in ("controller", "estimator"):  # sampled at the loop's rate, whatever the communication step
            if name in values and name not in users and ports(scripts[name]).has("sampling_rate", "parameter"):
                values[name]["sampling_rate"] = float(self.sim_rate)
        for sensor in extra:
            values[sensor.sensor.name] = dict(sensor.fmu_parameters())
        for component, s in zip(seeded, seeds):
            if component not in users:  # a user-written wind has no seed
                values[component]["seed"] = s
        return values

    def _native_fmus(self, layout, values):
        """With ``fmus="native"``: ``{component: native FMU}`` for each component its native twin can run."""
        if getattr(self, "fmus", "pythonfmu") != "native":
            return None
        from .native.coverage import native_fmus

        return native_fmus(layout.scripts(), values)

    def _loop_rate(self):
        if _state_feedback(self.controller):
            return max(self.controller.loop_rate(), self.vehicle.loop_rate())
        # a user-written controller's gains are unknown: the vehicle's own attitude gain stands in
        kd_att = getattr(self.controller, "kd_att", self.vehicle.quad_params["kd_att"])
        return max(number(kd_att, "controller kd_att"), self.vehicle.loop_rate())

    def _wind_sampling(self):
        if self.wind_sampling is not None:
            return self.wind_sampling
        return "end" if "wind" in self.user_components() else "start"

    def user_components(self):
        """``{component: object}``: the user-written objects, which run in-process in place of their FMUs."""
        objects = {"trajectory": self.trajectory, "wind": self.wind_profile}
        if not (isinstance(self.controller, SE3Control) or _state_feedback(self.controller)):
            objects["controller"] = self.controller
        return {name: obj for name, obj in objects.items() if is_user_component(obj, name)}

    def _online_estimator(self, layout, adapters):
        """The in-process :class:`~rotorfmu.estimators.online.OnlineEstimator` of a RotorPy-style estimator, or None."""
        if not getattr(self.estimator, "online", False):
            return None
        controller = adapters.get("controller")
        return self.estimator.in_process(layout, (lambda: controller.keys) if controller is not None else None)

    def _adapters(self, system):
        users = self.user_components()
        descriptions = {info.name: info.model_description for info in system.components}
        return {
            name: user_adapter(name, descriptions[name], obj, self.vehicle.num_rotors) for name, obj in users.items()
        }

    def component_descriptions(self, use_mocap=False, seed=None):
        """What each object of this environment yields: one component per FMU.

        Returns
        -------
        list of rotorfmu.systems.ComponentDescription
            Name, FMU script and parameter values keyed on the FMU's variable names, in
            the system's order (see :meth:`parameter_values` for ``seed``).
        """
        values = self.parameter_values(seed)
        return [
            ComponentDescription(name, script, dict(values.get(name, {})))
            for name, script in self.layout(use_mocap).scripts().items()
        ]

    def system_structure(self, t_final=10, use_mocap=False, seed=None, fmus=None):
        """This environment's system as an SSP structure with inline parameter bindings.

        Write it with :func:`rotorfmu.cosim.ssd.write_ssd` or pack it with
        :func:`rotorfmu.cosim.archive.pack`; ``rotorfmu simulate`` runs it. The wiring is
        :data:`rotorfmu.systems.quadrotor.RULES` over :meth:`component_descriptions`.
        A RotorPy-style estimator (``step(...)``) is not part of it: it runs in the
        master's process only (:mod:`rotorfmu.estimators.online`).

        Parameters
        ----------
        fmus : dict, optional
            ``{component: FMU path}`` in place of rotorfmu's FMUs; a user-written component
            needs one (:func:`rotorfmu.frontend.export_component.export_component`).

        Raises
        ------
        UserError
            If a user-written component has no FMU in ``fmus``.
        """
        from .frontend.system import fmu_paths

        fmus = dict(fmus or {})
        missing = [name for name in self.user_components() if name not in fmus]
        if missing:
            raise UserError(
                f"Environment.system_structure: the {', '.join(missing)} is user-written; export it "
                "with rotorfmu.frontend.export_component.export_component and pass fmus={name: path}"
            )
        layout = self.layout(use_mocap)
        paths = {**fmu_paths(layout.components, layout), **fmus}
        return _structure(
            layout,
            sim_rate=self.sim_rate,
            t_final=t_final,
            values=self.parameter_values(seed),
            fmus=paths,
            unused_slots=True,  # for other hosts: the rotor slots above the rotor count read the sources' zeros
        )

    # ------------------------------------------------------------------ running

    def run(
        self,
        t_final=10,
        use_mocap=False,
        terminate=False,
        plot=False,
        plot_mocap=True,
        plot_estimator=True,
        plot_imu=True,
        plot_camera=True,
        animate_bool=False,
        animate_wind=False,
        verbose=False,
        fname=None,
        seed=None,
        time_grid="rotorpy",
    ):
        """Simulate from t = 0 to ``t_final`` (or an earlier exit) and return RotorPy's results dict.

        Parameters
        ----------
        t_final : float
            s (>= 0). See ``time_grid``.
        use_mocap : bool
            The controller reads the mocap measurements instead of the true state.
        terminate : None, False or callable
            None: stop when hovering at the trajectory's end (RotorPy's check); False:
            never before t_final; callable: ``terminate(t, state)`` returning an
            ExitStatus (or None) at each point.
        plot : bool
            Save RotorPy-like figures as PNG files (``<fname or 'rotorfmu'>_*.png``);
            their paths are in :attr:`figures`.
        plot_mocap, plot_estimator, plot_imu, plot_camera : bool
            Which optional figures.
        animate_bool, animate_wind : bool
            Save a 3-D animation of the flight (vehicle, path, world; with
            ``animate_wind`` the wind arrow) to ``fname`` (.mp4 or .gif; default
            ``rotorfmu_animation.mp4``, or .gif without ffmpeg); its path is in
            :attr:`animation`. Nothing is shown on screen.
        verbose : bool
            Print the simulated and wall time and the exit status.
        fname : str, optional
            Prefix of the figure files, and the animation's file (``.mp4`` appended
            without a suffix).
        seed : int, optional
            See :meth:`parameter_values`.
        time_grid : {"rotorpy", "exact"}
            ``"rotorpy"`` (default): RotorPy's samples for any ``t_final``: the times
            accumulate dt = 1/sim_rate and the run goes on to the first sample at or
            past ``t_final`` (10 s at 100 Hz: 1002 samples). The states are those at
            k dt. ``"exact"``: t_k = k / sim_rate exactly, k = 0 .. t_final sim_rate, and
            ``t_final`` must be a multiple of 1/sim_rate (10 s at 100 Hz: 1001 samples).

        Returns
        -------
        dict
            ``time``, ``state``, ``control``, ``flat``, ``imu_measurements``, ``imu_gt``,
            ``mocap_measurements``, ``state_estimate``, ``exit`` (see the porting guide).

        Raises
        ------
        UserError
            Bad arguments, or parameters an FMU refuses.
        SimulationError
            An FMU failed mid-run, or an output was not finite where the exit checks do
            not look; ``error.results`` is the results dict up to then (its ``exit`` is
            RotorPy's status, e.g. ``NAN_VALUE``; the message names the component, the
            variable and the time).
        rotorfmu.cosim.interrupts.Interrupted
            Ctrl-C (SIGINT) or SIGTERM: the run stops at the current step and raises
            (a KeyboardInterrupt, so a script does not go on with partial data
            unawares); ``error.results`` and :attr:`result` are the results dict up to
            that step.
        """
        from .cosim.interrupts import Interrupted
        from .cosim.master import Master

        self._check()
        t_final = number(t_final, "t_final", nonnegative=True)
        choice(time_grid, TIME_GRIDS, "time_grid")
        if time_grid == "exact":
            n_final, times = steps(t_final, self.sim_rate), None
        else:
            times = rotorpy_times(t_final, self.sim_rate)
            n_final = len(times) - 1
        use_mocap = flag(use_mocap, "use_mocap")
        if not (terminate is None or terminate is False or callable(terminate)):
            raise UserError(f"terminate = {terminate!r}: expected None, False or a function of (time, state)")
        start = _clock.time()
        layout = self.layout(use_mocap)
        values = self.parameter_values(seed)
        system = cached_system(layout, self.sim_rate, n_final / self.sim_rate, fmus=self._native_fmus(layout, values))
        parameters = {f"{c}.{name}": v for c, group in values.items() for name, v in group.items()}
        names = [name for _, group in recorded(layout) for name in group]
        index = column_index(layout)
        monitor = ExitMonitor(
            {
                "x": index[("state", "x")],
                "v": index[("state", "v")],
                "q": index[("state", "q")],
                "w": index[("state", "w")],
                "wind": index[("state", "wind")],
                "rotor_speeds": index[("state", "rotor_speeds")],
                "cmd": index[("control", "cmd_motor_speeds")],
            },
            n_final,
            self.sim_rate,
            self.world,
            self.safety_margin,
            terminate,
            self.trajectory,
            self.vehicle.initial_state["x"],
        )
        monitor.times = times
        failure = interrupted = None
        adapters = self._adapters(system)
        online = self._online_estimator(layout, adapters)
        if online is not None:
            system = online.system(system)
        options = {"components": {**adapters, **online.components()} if online else adapters}
        options = options if options["components"] else {}
        if adapters and "components" not in inspect.signature(Master).parameters:
            raise UserError(
                f"Environment: user-written {', '.join(adapters)} need the master's in-process "
                "components, which this installation lacks"
            )
        with Master(system, parameters=parameters, record=names, **options) as master:
            try:
                results = master.run(n_final / self.sim_rate, until=monitor)
            except SimulationError as error:
                failure, results = error, error.results
            except Interrupted as error:
                interrupted, results = error, error.results
        status = monitor.status
        if failure is not None:
            last = results.values[-1] if len(results) else np.array([np.nan])
            status = (
                ExitStatus.NAN_VALUE
                if np.isnan(last).any()
                else ExitStatus.INF_VALUE
                if not np.isfinite(last).all()
                else None
            )
        self.result = rotorpy_results(
            results.values, layout, self.sim_rate, status, self.estimator.state_estimate(len(results))
        )
        estimate = online.state_estimate(len(results)) if online is not None else None
        if estimate is not None:  # a RotorPy-style estimator, run during the flight
            self.result["state_estimate"] = estimate
        elif hasattr(self.estimator, "replay"):  # ... over the recorded flight (or a failed run's last point)
            self.result["state_estimate"] = self.estimator.replay(self.result)
        if times is not None:
            self.result["time"] = times[: len(self.result["time"])].copy()
        for sensor in self._extra_sensors():  # a sensor may shape its recorded outputs as RotorPy's keys
            key = sensor.sensor.results
            if hasattr(sensor, "postprocess") and key in self.result:
                self.result[key] = sensor.postprocess(self.result[key], self.result)
        if "controller" in adapters:  # RotorPy's results carry the keys the controller returned
            keys = adapters["controller"].keys
            self.result["control"] = {k: v for k, v in self.result["control"].items() if k in keys}
        if failure is not None:
            raise SimulationError(str(failure), self.result) from None
        if interrupted is not None:
            raise Interrupted(interrupted.signum, interrupted.time, self.result) from None
        if verbose:
            print("-------------------RESULTS-----------------------")
            print(
                f"SIM TIME -- {min(t_final, self.result['time'][-1]):3.2f} seconds | "
                f"WALL TIME -- {_clock.time() - start:3.2f} seconds"
            )
            print("EXIT STATUS -- " + status.value)
        self.animation = None
        if animate_bool:
            from .utils.animate import animate_results, default_animation_file

            self.animation = animate_results(self.result, self.world, default_animation_file(fname), animate_wind)
            if verbose:
                print(f"ANIMATION -- {self.animation}")
        self.figures = []
        if plot:
            from .frontend.plots import plot_results

            self.figures = plot_results(
                self.result, self.world, prefix=fname or "rotorfmu", plot_mocap=plot_mocap, plot_imu=plot_imu
            )
        return self.result

    def save_to_csv(self, savepath=None):
        """Write the last results as CSV (RotorPy's columns, see :func:`rotorfmu.results_to_dataframe`).

        Parameters
        ----------
        savepath : str, optional
            Default ``rotorpy_simulation_results.csv`` (RotorPy's); ``.csv`` is appended if missing.

        Raises
        ------
        UserError
            If nothing has been run yet.
        """
        from .results import results_to_dataframe

        if self.result is None:
            raise UserError("Environment.save_to_csv: no results yet; call run() first")
        savepath = "rotorpy_simulation_results.csv" if savepath is None else str(savepath)
        if ".csv" not in savepath:
            savepath += ".csv"
        results_to_dataframe(self.result).to_csv(savepath)
        return savepath


__all__ = ["Environment", "ExitStatus"]
