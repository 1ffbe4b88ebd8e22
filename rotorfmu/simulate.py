"""``rotorpy.simulate``: :func:`simulate`, :func:`simulate_batch`, the exit statuses and RotorPy's helpers.

:func:`simulate` is RotorPy's single-vehicle function on rotorfmu's master: the objects
become an :class:`rotorfmu.Environment` and its run returns RotorPy's tuple.
:func:`simulate_batch` (:mod:`rotorfmu.batch`) flies a batch, each vehicle on its own FMUs;
scripts that step vehicles themselves use :meth:`rotorfmu.vehicles.multirotor.Multirotor.step`
(one vehicle), :meth:`rotorfmu.vehicles.multirotor.BatchedMultirotor.step` (a batch) and
:func:`merge_dicts`.
"""

import copy

import numpy as np

from .batch.simulate import simulate_batch
from .frontend.exits import ExitStatus


def simulate(
    world,
    initial_state,
    vehicle,
    controller,
    trajectory,
    wind_profile,
    imu,
    mocap,
    estimator,
    t_final,
    t_step,
    safety_margin,
    use_mocap,
    terminate=None,
    print_fps=False,
    camera=None,
    fmus="pythonfmu",
):
    """RotorPy's ``simulate``: one vehicle from ``initial_state`` to ``t_final``, on rotorfmu's master.

    The arguments are RotorPy 3.0.0's; the objects are rotorfmu's (or user-written ones with
    RotorPy's ``update`` methods, see :class:`rotorfmu.Environment`). The run is
    :meth:`rotorfmu.Environment.run` at ``sim_rate = 1 / t_step`` on RotorPy's time grid, the
    wind sampled where RotorPy's loop samples it (at the end of each step).

    Parameters
    ----------
    world : World or None
        Bounds and blocks for the collision check.
    initial_state : dict
        ``x``, ``v``, ``q``, ``w``, ``wind``, ``rotor_speeds``; replaces the vehicle's own
        (the vehicle is not changed).
    vehicle : Multirotor
    controller, trajectory, wind_profile, imu, mocap, estimator, camera
        As :class:`rotorfmu.Environment` takes them (``wind_profile`` None: still air).
    t_final : float
        s.
    t_step : float
        s (> 0).
    safety_margin : float
        m.
    use_mocap : bool
        The controller reads the mocap measurements.
    terminate : None, False or callable
        None: stop when hovering at the trajectory's end; False: never before ``t_final``;
        ``terminate(t, state)`` returning an ExitStatus or None.
    print_fps : bool
        Accepted for RotorPy's signature (one foreign run has no per-step rate to print).
    fmus : {"pythonfmu", "native"}
        rotorfmu's own: the FMUs the vehicle runs on (see :class:`rotorfmu.Environment`).

    Returns
    -------
    tuple
        ``(time, state, control, flat, imu_measurements, imu_gt, mocap_measurements,
        state_estimate, exit_status, camera_measurements)``, RotorPy 3.0.0's (N samples;
        ``camera_measurements`` None without a camera).

    Raises
    ------
    UserError
        A bad argument, naming it.
    SimulationError
        An FMU failed mid-run (``error.results`` holds the flight up to then).
    """
    from .environment import Environment
    from .frontend.arguments import number

    h = number(t_step, "simulate t_step", positive=True)
    flying = copy.copy(vehicle)
    if hasattr(flying, "initial_state"):
        flying.initial_state = initial_state
    env = Environment(
        flying,
        controller,
        trajectory,
        wind_profile=wind_profile,
        imu=imu,
        mocap=mocap,
        world=world,
        estimator=estimator,
        camera=camera,
        sim_rate=1.0 / h,
        safety_margin=safety_margin,
        wind_sampling="end",
        fmus=fmus,
    )
    r = env.run(t_final=t_final, use_mocap=use_mocap, terminate=terminate)
    wind = r["state"]["wind"]
    if len(wind) > 1:  # RotorPy's last state carries the wind of its last step (the Wind FMU's looks ahead)
        wind[-1] = wind[-2]
    keys = ("time", "state", "control", "flat", "imu_measurements", "imu_gt", "mocap_measurements", "state_estimate")
    cameras = None if camera is None else r.get(camera.sensor.results)
    return (*(r[k] for k in keys), r["exit"], cameras)


def merge_dicts(dicts_in):
    """A list of N dicts with the same keys as one dict of arrays with a new leading axis of N.

    Parameters
    ----------
    dicts_in : list of dict
        E.g. the states a loop collected.

    Returns
    -------
    dict
        ``{key: np.array([d[key] for d in dicts_in])}``.
    """
    if not dicts_in:
        return {}
    return {key: np.array([d[key] for d in dicts_in]) for key in dicts_in[0]}


def time_exit(time, t_final):
    """``ExitStatus.TIMEOUT`` once ``time >= t_final``, else None."""
    return ExitStatus.TIMEOUT if time >= t_final else None


def merge_dicts_batch(dicts_in):
    """RotorPy's ``merge_dicts_batch``: N dicts of (B, ...) arrays or tensors as one dict of (N, B, ...) arrays."""
    from .batch.arrays import to_numpy

    if not dicts_in:
        return {}
    return {key: np.array([to_numpy(d[key]) for d in dicts_in]) for key in dicts_in[0]}


def time_exit_batch(times, t_finals):
    """RotorPy's ``time_exit_batch``: True per vehicle once its time reaches its ``t_final``."""
    return np.where(np.asarray(times) >= np.asarray(t_finals), True, False)


__all__ = [
    "ExitStatus",
    "simulate",
    "merge_dicts",
    "time_exit",
    "simulate_batch",
    "merge_dicts_batch",
    "time_exit_batch",
]
