"""``simulate_batch``: RotorPy 3.0.0's batched simulation loop on a fleet of FMU systems.

Each vehicle is the system of :mod:`.system` (its SE3Controller, [ControlAbstraction],
Motors and Multirotor FMUs, native C by default) with its own parameters; all running
vehicles advance by one call of the fleet's C sweep per step
(:class:`rotorfmu.cosim.fleet.Fleet`). In Python, once per step for the whole batch:
the exit checks, the wind's and the trajectory's ``update`` (user-written ones
included) and the IMU. RotorPy's order, per step from t_k:

1. exit checks on the state at t_k (safety, collisions, ``terminate``, ``t_final``);
   the vehicles that end leave the batch;
2. t_k+1 = t_k + t_step (accumulated, per vehicle, from its start time);
3. the wind at (t_k+1, x_k) acts over the step; the flat outputs at t_k+1;
4. the fleet step: the vehicles integrate over [t_k, t_k+1] under the command u_k and
   their controllers compute u_k+1 from the state and flat outputs at t_k+1;
5. the IMU from the state and the accelerations at t_k+1.

Where this differs from RotorPy 3.0.0 on purpose: the default normal exit (hover at the
trajectory's end) is judged per vehicle (RotorPy's multiplies rotation matrices element
by element and takes one attitude norm over the whole batch, so one finished vehicle's
NaN keeps every other from completing); the IMU's bias walks once per sample (RotorPy's
twice); there is no camera.
"""

import time as _time

import numpy as np

from ..cosim.fleet import Fleet
from ..cosim.master import Master
from ..errors import UserError
from ..frontend.exits import ExitStatus
from .arrays import TENSOR_TYPES, Kind, times_of, to_numpy
from .imu import BatchedImu, rotation_matrices
from .system import (
    COMMANDS,
    FLAT,
    batch_system,
    command_outputs,
    command_size,
    flat_inputs,
    rotor_outputs,
    state_outputs,
    wind_inputs,
)
from .vehicle import initial_state_arrays
from .wind import BatchedConstantWind, BatchedLadderWind, BatchedNoWind, BatchedSinusoidWind

SAFETY_SPEED, SAFETY_SPIN = 20.0, 100.0
SAFETY_LIMITS = np.array([SAFETY_SPEED] * 3 + [np.inf] * 4 + [SAFETY_SPIN] * 3)  # |v|, |q| (never), |w|
FMUS = ("native", "python")
SWEEPS = ("auto", "c", "python")
BUILT_IN_WINDS = (BatchedNoWind, BatchedConstantWind, BatchedSinusoidWind, BatchedLadderWind)


def _rows(value, n, width, what, key=None):
    array = to_numpy(value)
    if width == 1 and array.ndim == 2 and array.shape[1] == 1:
        array = array[:, 0]
    expected = (n,) if width == 1 else (n, width)
    if array.ndim == 0 and width == 1:
        return np.full(n, float(array))
    if array.shape != expected:
        where = what if key is None else f"{what}[{key!r}]"
        raise UserError(f"{where}: shape {tuple(array.shape)}, expected {expected} for {n} vehicles")
    return array


def _flat_columns():
    columns, start = {}, 0
    for name, size in FLAT:
        columns[name] = slice(start, start + size)
        start += size
    return columns


FLAT_COLUMNS = _flat_columns()


class _Batch:
    """The fleet of one ``simulate_batch`` call and the views of its rows."""

    def __init__(self, vehicles, controller, states, flat0, t_step, fmus, sweep):
        n, rotors = vehicles.num_drones, vehicles.num_rotors
        abstraction = vehicles.control_abstraction != "cmd_motor_speeds"
        system = batch_system(rotors, abstraction, t_step, controller=True, native=fmus == "native")
        outputs = state_outputs() + rotor_outputs(rotors) + command_outputs(rotors)
        inputs = flat_inputs() + wind_inputs()
        values = []
        for i in range(n):
            v = vehicles.fmu_parameters(i, {k: a[i] for k, a in states.items()}, t_step, seed=i)
            v.update(controller.fmu_parameters(i))
            v["controller.sampling_rate"] = 1.0 / t_step  # RotorPy's batch runs its controller every step
            v.update({name: float(x) for name, x in zip(inputs, np.concatenate([flat0[i], states["wind"][i]]))})
            values.append(v)
        self.fleet = make_fleet(system, values, inputs, outputs, sweep)
        self.rotors = rotors
        self.state_columns = {"x": slice(0, 3), "v": slice(3, 6), "q": slice(6, 10), "w": slice(10, 13)}
        self.state_columns["rotor_speeds"] = slice(19, 19 + rotors)
        self.accelerations = {"vdot": slice(13, 16), "wdot": slice(16, 19)}
        self.command_columns, start = {}, 19 + rotors
        for name in COMMANDS:
            size = command_size(name, rotors)
            self.command_columns[name] = slice(start, start + size)
            start += size
        self.flat = self.fleet.inputs[:, : len(flat_inputs())]
        self.wind = self.fleet.inputs[:, len(flat_inputs()) :]

    @staticmethod
    def split(rows, columns, zero=None, copy=True):
        """``{name: rows[..., columns[name]]}`` as new arrays, or views of ``rows`` (zero where ``zero``, if given)."""
        out = {name: rows[..., c].copy() if copy else rows[..., c] for name, c in columns.items()}
        if zero is not None and zero.any():
            for value in out.values():
                value[zero] = 0.0
        return out

    def state(self, row, wind, stopped):
        """RotorPy's state dict of ``row``: NaN for vehicles stopped (q = (nan, nan, nan, 1), as RotorPy)."""
        out = self.split(row, self.state_columns)
        out["wind"] = np.array(wind, dtype=float)
        if stopped.any():
            for value in out.values():
                value[stopped] = np.nan
            out["q"][stopped, 3] = 1.0
        return out


_TEMPLATES = {}


def _template(system, outputs):
    """An initialised master of ``system`` at its start values, once per process, system, step and outputs.

    The fleet copies its compiled step into every member (:meth:`Fleet.replicate`); its own
    instances are never stepped.
    """
    key = (str(system.path), system.step_size, tuple(outputs))
    template = _TEMPLATES.get(key)
    if template is None:
        template = Master(system, record=outputs, check_finite=False)
        template.initialize()
        _TEMPLATES[key] = template
    return template


def make_fleet(system, values, inputs, outputs, sweep="auto", label="vehicle", carries=()):
    """A :class:`~rotorfmu.cosim.fleet.Fleet` of ``system`` with one member per dict of ``values``.

    ``sweep="auto"`` replicates one master's C sweep (:meth:`Fleet.replicate`) where it can,
    else runs one master per member in Python; ``"c"`` insists on the first, ``"python"``
    the second. ``carries`` as for :meth:`Fleet.replicate`.
    """
    if sweep not in SWEEPS:
        raise UserError(f"sweep = {sweep!r}: choose one of {', '.join(SWEEPS)}")
    if sweep != "python" and values:
        fleet = Fleet.replicate(_template(system, outputs), values, inputs, outputs, label=label, carries=carries)
        if fleet is not None:
            return fleet
        if sweep == "c":
            raise UserError("sweep='c': the batch cannot be swept in C here (no C compiler)")
    masters = []
    try:
        for i, v in enumerate(values):
            try:
                master = Master(system, parameters=v, record=outputs, check_finite=False, sweep="python")
                masters.append(master)
                master.initialize()
            except UserError as error:
                raise UserError(f"{label} {i}: {error}") from None
        return Fleet(masters, inputs, outputs, label=label, carries=carries)
    except BaseException:
        for m in masters:
            m.close()
        raise


REQUIRED_FLAT = ("x", "x_dot", "x_ddot", "yaw", "yaw_dot")


def flat_views(target):
    """``{key: view}`` of ``target`` (n, 16) per flat output: (n, 3) for a vector, (n,) for a scalar."""
    return {key: target[:, c] if c.stop - c.start > 1 else target[:, c.start] for key, c in FLAT_COLUMNS.items()}


def _flat_into(target, flat, n, what="trajectories.update(t)", views=None):
    """Write the flat outputs ``flat`` (RotorPy's dict) into ``target`` (n, 16); keys it lacks are 0.

    ``views`` are :func:`flat_views` of ``target`` (made if not given). Returns the dict's
    keys that are flat outputs, in its order, and the other entries as arrays.
    """
    views = flat_views(target) if views is None else views
    keys, extra = [], {}
    for key, value in flat.items():
        view = views.get(key)
        if view is None:
            extra[key] = np.array(to_numpy(value))
            continue
        array = value.numpy(force=True) if type(value) in TENSOR_TYPES else to_numpy(value)
        if array.shape == view.shape:
            view[...] = array  # the usual shapes, without _rows' checks
        else:
            columns = FLAT_COLUMNS[key]
            width = columns.stop - columns.start
            target[:, columns] = _rows(array, n, width, what, key).reshape(n, width)
        keys.append(key)
    if len(keys) != len(FLAT_COLUMNS):
        for key in REQUIRED_FLAT:
            if key not in flat:
                raise UserError(f"{what} lacks {key!r}")
        for key in FLAT_COLUMNS:
            if key not in flat:
                target[:, FLAT_COLUMNS[key]] = 0.0
    return keys, extra


def _world_arrays(w):
    """A world's bounds as (lower (3,), upper (3,)) or None, and its blocks (m, 6)."""
    data = getattr(w, "world", None) or {}
    bounds = data.get("bounds", {}).get("extents")
    blocks = np.array([b["extents"] for b in data.get("blocks", [])], dtype=float).reshape(-1, 6)
    if bounds is not None:
        bounds = np.asarray(bounds, dtype=float)
        bounds = bounds[0::2].copy(), bounds[1::2].copy()
    return bounds, blocks


def _worlds(world, n):
    """``[(vehicle indices, bounds (6,) or None, blocks (m, 6))]``: one entry for a shared world, else per vehicle."""
    if not isinstance(world, (list, tuple)):
        return [(slice(None), *_world_arrays(world))]
    if len(world) != n:
        raise UserError(f"simulate_batch world: {len(world)} worlds for {n} vehicles")
    return [(np.array([i]), *_world_arrays(w)) for i, w in enumerate(world)]


def _collisions(x, worlds, margin):
    """True per vehicle within ``margin`` of a block of its world or outside its bounds (NaN never collides)."""
    hits = np.zeros(len(x), dtype=bool)
    for idx, bounds, blocks in worlds:
        p = x[idx]
        if len(blocks):
            lower, upper = blocks[:, 0::2], blocks[:, 1::2]
            clipped = np.clip(p[:, None, :], lower, upper)
            distance = np.linalg.norm(p[:, None, :] - clipped, axis=-1).min(axis=1)
            hits[idx] |= distance < margin
        if bounds is not None:
            inside = np.minimum(p - bounds[0], bounds[1] - p)
            if np.count_nonzero(inside < 0):  # else no vehicle is outside (most steps): no row minimum needed
                hits[idx] |= inside.min(axis=1) < 0
    return hits


def _over_limits(row, running_mask, never):
    """True per running vehicle whose speed or body rate in ``row`` exceeds the safety limits (NaN never does)."""
    over = np.abs(row[:, 3:13]) > SAFETY_LIMITS
    if not np.count_nonzero(over):
        return never
    return over.any(axis=1) & running_mask


def _hover_exit(initial_x, trajectories):
    """RotorPy's default normal exit, per vehicle: hovering at ``trajectories.update(inf)``."""
    final = {k: to_numpy(v) for k, v in trajectories.update(np.inf).items()}
    xf = final["x"].reshape(len(initial_x), 3)
    yawf = final["yaw"].reshape(-1)
    min_times = np.all(initial_x == xf, axis=1).astype(float)
    c, s = np.cos(yawf), np.sin(yawf)

    def check(t, state):
        q = state["q"]
        R = rotation_matrices(q)
        # angle of Rz(yaw_f)^T R: cos = (trace - 1) / 2
        trace = c * (R[:, 0, 0] + R[:, 1, 1]) + s * (R[:, 1, 0] - R[:, 0, 1]) + R[:, 2, 2]
        angle = np.arccos(np.clip((trace - 1) / 2, -1.0, 1.0))
        near = np.linalg.norm(state["x"] - xf, axis=1) < 0.02
        still = np.linalg.norm(state["v"], axis=1) <= 0.02
        return (t >= min_times) & near & still & (angle <= 0.02)

    return check


def simulate_batch(
    world,
    initial_states,
    vehicles,
    controller,
    trajectories,
    wind_profile,
    imu,
    t_final,
    t_step,
    safety_margin,
    terminate=None,
    start_times=None,
    print_fps=False,
    camera=None,
    check_collisions=True,
    fmus="native",
    sweep="auto",
):
    """RotorPy's ``simulate_batch``: many vehicles at once, each on its own FMUs, one C call per step.

    Parameters
    ----------
    world : World or list of World
        One world for all vehicles or one per vehicle (None: empty).
    initial_states : dict
        ``x`` (B, 3), ``v``, ``q`` (B, 4), ``w``, ``wind``, ``rotor_speeds`` (B, n): torch
        tensors or numpy arrays.
    vehicles : BatchedMultirotor
    controller : BatchedSE3Control
    trajectories : object
        Any ``Batched*`` trajectory, or a user-written class with ``update(t)`` returning
        RotorPy's flat-output dict of (B, 3) and (B,) arrays or tensors (``t``: one time
        per vehicle, a numpy array).
    wind_profile : object or None
        A ``Batched*`` wind or any object with ``update(t, position)`` returning (B, 3);
        None is still air.
    imu : BatchedImu or None
    t_final : array-like
        The longest flight per vehicle, s (a number for all).
    t_step : float
        The step, s.
    safety_margin : float
        Collision radius, m.
    terminate : None, False or callable
        None: stop a vehicle hovering at its trajectory's end; False: never before
        ``t_final``; a callable ``terminate(t, state)`` returning one bool per vehicle.
    start_times : array-like, optional
        Each vehicle's start time on its trajectory (default 0).
    print_fps : bool
        Print the vehicle-steps per second of each step and on average.
    camera : None
        Not supported (a camera is refused by name).
    check_collisions : bool
        Check the worlds' blocks and bounds each step.
    fmus : {"native", "python"}
        The native C FMUs (default) or the pythonfmu ones.
    sweep : {"auto", "c", "python"}
        The fleet's C sweep or each vehicle's own master loop (same results).

    Returns
    -------
    tuple
        ``(time (N, B), state {x: (N, B, 3), v, q, w, wind, rotor_speeds}, control {cmd_*: (N, B, ...)},
        flat {...: (N, B, ...)}, imu_measurements (list of N dicts), imu_gt (list), exit_status (B,),
        exit_timesteps (B,), camera_measurements (None))``. A vehicle that ended at step n has
        NaN states (zero commands) from n on; ``exit_timesteps[i]`` is that n.

    Raises
    ------
    UserError
        Mismatched batch sizes or a bad parameter, naming the vehicle index and the bound.
    rotorfmu.cosim.fleet.FleetError
        A vehicle's FMU failed mid-run, naming the vehicle.
    """
    if camera is not None:
        raise UserError("simulate_batch camera: not supported by rotorfmu's batch (pass camera=None)")
    if fmus not in FMUS:
        raise UserError(f"simulate_batch fmus = {fmus!r}: choose one of {', '.join(FMUS)}")
    n = vehicles.num_drones
    for what, count in (
        ("controller", getattr(controller, "num_drones", n)),
        ("imu", getattr(imu, "num_drones", n)),
    ):
        if count != n:
            raise UserError(f"simulate_batch {what}: {count} vehicles, the batch has {n}")
    t_step = float(t_step)
    if not np.isfinite(t_step) or t_step <= 0:
        raise UserError(f"simulate_batch t_step = {t_step} violates t_step > 0")
    kind = Kind(*initial_states.values(), device=getattr(vehicles, "device", None))
    states = initial_state_arrays(initial_states, n, vehicles.num_rotors, "simulate_batch")
    t_final = times_of(t_final, n, "simulate_batch t_final")
    times = np.zeros(n) if start_times is None else times_of(start_times, n, "simulate_batch start_times")
    if wind_profile is None:
        wind_profile = BatchedNoWind(n)
    if imu is None:
        imu = BatchedImu(n)
    worlds = _worlds(world, n) if check_collisions else None

    if terminate is None:
        normal_exit = _hover_exit(states["x"], trajectories)
    elif terminate is False:
        normal_exit = None
    else:
        normal_exit = terminate

    flat0 = np.zeros((n, sum(size for _, size in FLAT)))
    flat_now = _flat_into(flat0, trajectories.update(times.copy()), n)
    batch = _Batch(vehicles, controller, states, flat0, t_step, fmus, sweep)
    batch.flat[:], batch.wind[:] = flat0, states["wind"]  # the start values the FMUs were given
    try:
        return _loop(
            batch,
            kind,
            states,
            wind_profile,
            imu,
            trajectories,
            normal_exit,
            worlds,
            safety_margin,
            t_final,
            times,
            t_step,
            flat_now,
            print_fps,
        )
    finally:
        batch.fleet.close()


def _loop(
    batch,
    kind,
    states,
    wind_profile,
    imu,
    trajectories,
    normal_exit,
    worlds,
    margin,
    t_final,
    times,
    t_step,
    flat_now,
    print_fps,
):
    """RotorPy's loop; the fleet's output rows are kept per sample and cut into RotorPy's dicts at the end."""
    n = len(times)
    running_mask = np.ones(n, dtype=bool)
    done = np.zeros(n, dtype=bool)
    exit_status = np.array([None] * n)
    exit_timesteps = np.zeros(n, dtype=int)
    outputs = batch.fleet.outputs
    wind = states["wind"].copy()
    span = np.max(t_final - times) if np.all(np.isfinite(t_final)) else 0.0
    rows = _History(outputs, int(np.ceil(max(span, 0.0) / t_step)) + 3)
    rows.append(outputs)
    flats = _History(batch.flat, rows.buffer.shape[0])
    flats.append(batch.flat)
    keys, extra = flat_now
    extras = [extra] if extra else None
    time_array, winds, runnings = [times.copy()], [wind], [running_mask]
    deferred = isinstance(imu, BatchedImu)  # measured at the end, all samples at once
    imu_list, imu_gt = [], []
    if not deferred:
        _measure(imu, kind, batch, rows.last(), wind, running_mask, None, imu_list, imu_gt)
    step, frames, total = 0, 0, 0.0
    vehicles = np.arange(n)
    own_wind = type(wind_profile) in BUILT_IN_WINDS  # they take numpy positions (and ignore them)
    stopped = np.zeros(n, dtype=bool)
    never = np.zeros(n, dtype=bool)  # a verdict no vehicle has (never written)
    views = flat_views(batch.flat)
    running, finished = vehicles, 0
    while True:
        started = _time.perf_counter()
        row = rows.last()
        x = row[:, batch.state_columns["x"]].copy()
        if finished:
            x[stopped] = np.nan
        safety = _over_limits(row, running_mask, never)  # v, q, w; NaN compares False, silently
        collision = _collisions(x, worlds, margin) if worlds is not None else never
        if normal_exit is None:
            normal = never
        else:
            verdict = normal_exit(time_array[-1], kind.wrap_dict(batch.state(row, winds[-1], stopped)))
            normal = np.zeros(n, dtype=bool) if verdict is None else np.asarray(to_numpy(verdict, bool), dtype=bool)
            if normal.shape != (n,):
                raise UserError(f"simulate_batch terminate: returned shape {normal.shape}, expected ({n},)")
        timeout = time_array[-1] >= t_final
        previous = done
        done = done | timeout
        for verdict in (collision, safety, normal):
            if verdict is not never:
                done |= verdict
        if np.count_nonzero(done) != finished:
            ended = previous ^ done
            idx = np.flatnonzero(ended)
            statuses = np.full(idx.size, None, dtype=object)
            statuses[collision[idx]] = ExitStatus.COLLISION
            statuses[safety[idx]] = ExitStatus.OVER_SPEED
            statuses[normal[idx]] = ExitStatus.COMPLETE
            statuses[timeout[idx]] = ExitStatus.TIMEOUT
            exit_status[idx] = statuses
            exit_timesteps[ended] = step + 1
            finished = len(idx) + finished
            if finished == n:
                break
            running_mask, stopped = ~done, done.copy()
            running = vehicles[running_mask]

        time_array.append(time_array[-1] + t_step)
        wind = wind_profile.update(time_array[-1].copy(), x if own_wind else kind.wrap(x))
        wind = np.array(to_numpy(wind), dtype=np.float64)
        if wind.shape != (n, 3):
            raise UserError(f"simulate_batch wind_profile.update: shape {wind.shape}, expected ({n}, 3)")
        winds[-1] = wind  # RotorPy's state[k]['wind']: the wind over [t_k, t_k+1]
        _, extra = _flat_into(batch.flat, trajectories.update(time_array[-1].copy()), n, views=views)
        batch.wind[:] = wind
        batch.fleet.step(running)
        rows.append(outputs)
        winds.append(wind)
        runnings.append(running_mask)
        flats.append(batch.flat)
        if extras is not None:
            extras.append(extra)
        if not deferred:
            _measure(imu, kind, batch, rows.last(), wind, running_mask, running, imu_list, imu_gt)
        step += 1
        elapsed = _time.perf_counter() - started
        total += elapsed
        frames += len(running)
        if print_fps:
            print(f"FPS at step {step} = {len(running) / max(elapsed, 1e-12)}")
    if print_fps and total > 0:
        print(f"Average FPS of batched simulation was {frames / total}")
    history, running_history = rows.array(), np.array(runnings)
    stopped_history = ~running_history
    # views of the history (no copy of the (N, B, ...) arrays); stopped vehicles masked in place
    state = batch.split(history, batch.state_columns, copy=False)
    state["wind"] = np.array(winds)
    for value in state.values():
        value[stopped_history] = np.nan
    state["q"][stopped_history, 3] = 1.0
    control = batch.split(history, batch.command_columns, copy=False)
    accelerations = batch.split(history, batch.accelerations, copy=False)
    for value in (*control.values(), *accelerations.values()):
        value[stopped_history] = 0.0
    if deferred:
        imu_list, imu_gt = imu.measure_flight(
            state["q"], state["w"], accelerations["vdot"], accelerations["wdot"], running_history
        )
    return (
        np.array(time_array, dtype=float),
        state,
        control,
        _flat_results(flats.array(), keys, extras),
        imu_list,
        imu_gt,
        exit_status,
        exit_timesteps,
        None,
    )


class _History:
    """Copies of one array, one per sample, in a buffer allocated once (doubled when full)."""

    def __init__(self, like, capacity):
        self.buffer = np.empty((max(capacity, 2),) + like.shape, dtype=like.dtype)
        self.size = 0

    def append(self, row):
        if self.size == len(self.buffer):
            self.buffer = np.concatenate([self.buffer, np.empty_like(self.buffer)])
        self.buffer[self.size] = row
        self.size += 1

    def last(self):
        return self.buffer[self.size - 1]

    def array(self):
        return self.buffer[: self.size]


def _measure(imu, kind, batch, row, wind, running_mask, running, noisy, truth):
    """A user's IMU object measured sample by sample, as RotorPy calls it."""
    stopped = ~running_mask
    state = kind.wrap_dict(batch.state(row, wind, stopped))
    accelerations = kind.wrap_dict(batch.split(row, batch.accelerations, zero=stopped))
    noisy.append(imu.measurement(state, accelerations, running, with_noise=True))
    truth.append(imu.measurement(state, accelerations, running, with_noise=False))


def _flat_results(history, keys, extras):
    """RotorPy's flat dict of (N, B, ...) arrays from the history of the fleet's flat inputs."""
    out = {}
    for key in keys:
        columns = FLAT_COLUMNS[key]
        out[key] = history[..., columns.start] if columns.stop - columns.start == 1 else history[..., columns]
    if extras:
        out.update(_merge(extras))
    return out


def _merge(dicts):
    return {key: np.array([d[key] for d in dicts]) for key in dicts[0]}


__all__ = ["simulate_batch"]
