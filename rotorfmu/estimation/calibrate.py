"""Drag calibration: fly a known trajectory in still air and fit the drag model to it.

The paper's procedure, through :class:`rotorfmu.Environment`: a minimum-snap flight out
and back along each axis (0 -> d x -> 0 -> d y -> 0 -> d z -> 0 at ``v_avg``, by default
5 m at 2 m/s: 15 s), SE(3)
control, the IMU and the mocap with their default noise. The drag coefficients are then
fitted by :func:`.fit.fit_drag` from what a real vehicle would record: the mocap
velocity, attitude and body rates, the rotor speeds and the accelerometer. Nothing of
the simulated vehicle's drag reaches the fit except through those measurements.
"""

import copy

import numpy as np

from ..errors import SimulationError
from ..models.multirotor import MultirotorParams, hover_rotor_speed
from .fit import COEFFICIENTS, THRUST, fit_drag

FLY_AWAY_DISTANCE = 20.0  # m, RotorPy's FLY_AWAY threshold (which RotorPy defines but never checks)


class CalibrationError(SimulationError):
    """The calibration flight did not end normally (the vehicle diverged)."""


def fly_away(results, limit=FLY_AWAY_DISTANCE):
    """``"FLY_AWAY ..."`` if the position error from the desired path ever exceeded ``limit`` m, else None.

    Catches a vehicle that cannot hold itself up but falls slower than the 20 m/s of
    OVER_SPEED (rotor drag gives it a terminal velocity).
    """
    error = np.linalg.norm(results["state"]["x"] - results["flat"]["x"], axis=1)
    k = int(np.argmax(error > limit)) if np.any(error > limit) else None
    if k is None:
        return None
    return f"FLY_AWAY: position error {error[k]:.1f} m > {limit:g} m at t = {results['time'][k]:.2f} s"


def calibration_waypoints(distance=5.0):
    """0 -> d x -> 0 -> d y -> 0 -> d z -> 0, shape (7, 3)."""
    d = float(distance)
    return np.array([[0, 0, 0], [d, 0, 0], [0, 0, 0], [0, d, 0], [0, 0, 0], [0, 0, d], [0, 0, 0]], dtype=float)


def hover_state(quad_params, x=(0.0, 0.0, 0.0)):
    """An initial state at rest at ``x`` with the rotors at the hover speed of ``quad_params``."""
    omega = hover_rotor_speed(MultirotorParams.from_quad_params(quad_params))
    return {
        "x": np.array(x, dtype=float),
        "v": np.zeros(3),
        "q": np.array([0.0, 0.0, 0.0, 1.0]),
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(int(quad_params["num_rotors"]), omega),
    }


_TRAJECTORIES = {}


def calibration_trajectory(distance=5.0, v_avg=2.0):
    """The calibration's :class:`~rotorfmu.trajectories.MinSnap` (made once per process and flight; it is
    the same for every vehicle)."""
    from ..trajectories import MinSnap

    key = (float(distance), float(v_avg))
    if key not in _TRAJECTORIES:
        _TRAJECTORIES[key] = MinSnap(calibration_waypoints(distance), v_avg=v_avg)
    return _TRAJECTORIES[key]


def calibration_environment(quad_params, distance=5.0, v_avg=2.0, sim_rate=100, fmus="pythonfmu"):
    """The calibration flight's :class:`~rotorfmu.Environment` and its length, s.

    The flight lasts the trajectory's duration (6 d / v_avg) rounded up to a step;
    ``fmus`` as for the Environment.
    """
    from .. import Environment, Multirotor, SE3Control

    trajectory = calibration_trajectory(distance, v_avg)
    t_final = np.ceil(trajectory.t_keyframes[-1] * sim_rate - 1e-9) / sim_rate
    env = Environment(
        vehicle=Multirotor(quad_params, initial_state=hover_state(quad_params)),
        controller=SE3Control(quad_params),
        trajectory=trajectory,
        sim_rate=sim_rate,
        fmus=fmus,
    )
    return env, t_final


def checked_calibration(results):
    """``results`` of a calibration flight, or CalibrationError if it ended early or flew away."""
    from ..frontend.exits import ExitStatus

    if results["exit"] is not ExitStatus.TIMEOUT:
        raise CalibrationError(
            f"calibration flight ended at t = {results['time'][-1]:.2f} s: {results['exit'].name}", results
        )
    away = fly_away(results)
    if away:
        raise CalibrationError(f"calibration flight: {away}", results)
    return results


def fly_calibration(quad_params, distance=5.0, v_avg=2.0, seed=0, sim_rate=100, fmus="pythonfmu"):
    """Fly the calibration trajectory in still air; RotorPy's results dict.

    The flight lasts the trajectory's duration (6 d / v_avg) rounded up to a step;
    ``fmus`` (``"pythonfmu"`` or ``"native"``) as for :class:`~rotorfmu.Environment`.

    Raises
    ------
    CalibrationError
        If the flight ends in anything but a timeout (over-speed, NaN, ...), or the
        vehicle strays more than 20 m from the path (:func:`fly_away`).
    """
    env, t_final = calibration_environment(quad_params, distance, v_avg, sim_rate, fmus)
    try:
        results = env.run(t_final=t_final, seed=seed)
    except SimulationError as error:
        raise CalibrationError(f"calibration flight failed: {error}", error.results) from None
    return checked_calibration(results)


def fit_flight(quad_params, results, skip=1, thrust=False):
    """Fit the drag coefficients (with ``thrust``, k_eta too) to a flight's measurements (every ``skip``-th sample).

    Returns
    -------
    dict
        The coefficients (RotorPy's names) and ``rms_residual`` (m/s^2).
    """
    mocap, rows = results["mocap_measurements"], slice(None, None, skip)
    return fit_drag(
        MultirotorParams.from_quad_params(quad_params),
        mocap["v"][rows],
        mocap["q"][rows],
        mocap["w"][rows],
        results["state"]["rotor_speeds"][rows],
        results["imu_measurements"]["accel"][rows],
        thrust=thrust,
    )


def calibrate(quad_params, *, distance=5.0, v_avg=2.0, seed=0, sim_rate=100, skip=1, thrust=False, info=False):
    """Fly the calibration trajectory in still air and fit the drag coefficients.

    Parameters
    ----------
    quad_params : dict
        The vehicle that flies (RotorPy's keys). Its mass, inertia, geometry and k_eta
        are taken as known; its drag coefficients are what the flight measures.
    distance : float
        Length of each out-and-back leg, m (the paper's 5).
    v_avg : float
        Average speed of the minimum-snap time allocation, m/s. The paper flies at 1
        (30 s); the default 2 (15 s, peaks of about 3-4 m/s) separates the quadratic
        parasitic drag from the linear rotor drag better and costs half the time.
    seed : int
        Seed of the flight's sensor noise.
    sim_rate : float
        Hz.
    skip : int
        Fit every ``skip``-th sample.
    thrust : bool
        Also fit k_eta (the given one is then a first guess): the filter's thrust-to-mass
        ratio comes from the flight, not from a mass and k_eta that may be off.
    info : bool
        Also return the fit's details (coefficients, ``rms_residual``) and the flight.

    Returns
    -------
    dict or (dict, dict, dict)
        A copy of ``quad_params`` with ``c_Dx``, ``c_Dy``, ``c_Dz``, ``k_d``, ``k_z``,
        ``k_h`` (and with ``thrust`` ``k_eta``) replaced by the fitted values — the parameters to give the filter; with
        ``info``, also the fit and the flight's results.

    Raises
    ------
    CalibrationError
        If the vehicle does not complete the flight.
    """
    results = fly_calibration(quad_params, distance, v_avg, seed, sim_rate)
    fitted = fit_flight(quad_params, results, skip, thrust)
    believed = copy.deepcopy(quad_params)
    believed.update({name: fitted[name] for name in COEFFICIENTS + ((THRUST,) if thrust else ())})
    return (believed, fitted, results) if info else believed
