"""The wind-UKF case study: one seeded trial of the paper's Monte Carlo protocol.

A trial with seed s draws from ``numpy.random.default_rng(s)``, in this order:

- the vehicle: mass x U(0.75, 1.25), each of c_Dx, c_Dy, c_Dz x U(0, 2), k_d and k_z
  x U(0, 10) (RotorPy's ``examples/wind_filter_example.py``);
- the wind: a mean per world axis U(-3, 3) m/s and gust standard deviations
  (sigma_u, sigma_v, sigma_w) U(0.6, 1.0) m/s of :class:`rotorfmu.wind.DrydenGust`
  (whose ``sig_wind`` is the gust standard deviation; RotorPy's ``sig`` U(30, 60) gave
  about 0.6 - 1.0 m/s).

Then it flies the calibration trajectory in still air (:func:`.calibrate.calibrate`),
and hovers for 10 s in the Dryden wind with the UKF in the loop at 100 Hz, the filter
holding the calibrated drag model. Score: per world axis, the RMSE of the estimated
against the true wind, both at the same communication points t_k = k / 100 s,
k = 0 .. 1000 (the estimate at t_k is corrected with the measurements at t_k; the true
wind at t_k is the one acting from t_k on).
"""

import numpy as np

from .. import vehicles
from ..errors import SimulationError
from .calibrate import calibrate, fly_away, hover_state
from .fit import COEFFICIENTS

#: The filter's tuning, the same for every trial: chosen on seeds 1000 + i (Hummingbird),
#: before the evaluation seeds were looked at (see README.md).
TUNING = {"Q_velocity": 1e-4, "Q_wind": 2e-3, "R_velocity": 5e-5, "R_accel": 1e-4, "P0_velocity": 1e-2,
          "P0_wind": 4.0, "alpha": 0.1, "beta": 2.0, "kappa": 0.0}
DRAWN = ("mass", "c_Dx", "c_Dy", "c_Dz", "k_d", "k_z")
FACTOR_RANGES = {"mass": (0.75, 1.25), "c_Dx": (0.0, 2.0), "c_Dy": (0.0, 2.0), "c_Dz": (0.0, 2.0),
                 "k_d": (0.0, 10.0), "k_z": (0.0, 10.0)}
MEAN_WIND = 3.0
SIGMA_RANGE = (0.6, 1.0)
HOVER_TIME = 10.0
SIM_RATE = 100


class TrialFailed(RuntimeError):
    """A trial that could not be scored (the vehicle diverged, the estimate went bad)."""


def draw(seed):
    """The trial's random draws: ``{"<name>_factor": ..., "wind_mean": (3,), "wind_sigma": (3,)}``."""
    gen = np.random.default_rng(seed)
    factors = {f"{name}_factor": float(gen.uniform(*FACTOR_RANGES[name])) for name in DRAWN}
    mean = gen.uniform(-MEAN_WIND, MEAN_WIND, size=3)
    sigma = gen.uniform(*SIGMA_RANGE, size=3)
    return {**factors, "wind_mean": mean, "wind_sigma": sigma}


def randomised(quad_params, draws):
    """A copy of ``quad_params`` with the drawn factors applied."""
    params = dict(quad_params)
    for name in DRAWN:
        params[name] = float(quad_params[name]) * draws[f"{name}_factor"]
    return params


def hover_in_gusts(truth, believed, mean, sigma, seed, tuning=None, hover_time=HOVER_TIME):
    """Hover ``truth`` in Dryden gusts with a WindUKF believing ``believed``; the results dict.

    Raises
    ------
    TrialFailed
        If the flight ends before ``hover_time`` (over-speed, NaN, ...) or the vehicle
        strays more than 20 m from the hover point.
    """
    from .. import Environment, Multirotor, SE3Control
    from ..estimators import WindUKF
    from ..frontend.exits import ExitStatus
    from ..trajectories import HoverTraj
    from ..wind import DrydenGust

    env = Environment(vehicle=Multirotor(truth, initial_state=hover_state(truth)), controller=SE3Control(truth),
                      trajectory=HoverTraj(), sim_rate=SIM_RATE,
                      wind_profile=DrydenGust(dt=1 / SIM_RATE, avg_wind=mean, sig_wind=sigma),
                      estimator=WindUKF(believed, **(TUNING if tuning is None else tuning)))
    try:
        results = env.run(t_final=hover_time, seed=seed)
    except SimulationError as error:
        raise TrialFailed(f"hover: {error}") from None
    if results["exit"] is not ExitStatus.TIMEOUT:
        raise TrialFailed(f"hover: vehicle diverged, {results['exit'].name} at t = {results['time'][-1]:.2f} s")
    away = fly_away(results)
    if away:
        raise TrialFailed(f"hover: vehicle diverged, {away}")
    return results


def wind_rmse(results):
    """Per world axis, the RMSE of the estimated wind against the true wind (all points), m/s."""
    error = results["state_estimate"]["filter_state"][:, 3:6] - results["state"]["wind"]
    if not np.all(np.isfinite(error)):
        raise TrialFailed("the wind estimate is not finite")
    return np.sqrt(np.mean(error ** 2, axis=0))


def wind_ukf_trial(seed, vehicle="hummingbird", tuning=None, overrides=None, hover_time=HOVER_TIME,
                   calibration=None):
    """One trial of the protocol (see the module docstring); a row of the study's table.

    Parameters
    ----------
    seed : int
        The trial's seed: draws, and (derived from it) the sensor and gust noise.
    vehicle : str
        A :mod:`rotorfmu.vehicles` name.
    tuning : dict, optional
        The filter's tuning (default :data:`TUNING`).
    overrides : dict, optional
        Replace drawn values (``"mass_factor"``, ...), e.g. to provoke a failure.
    hover_time : float
        Length of the scored hover, s.
    calibration : dict, optional
        Keyword arguments of :func:`.calibrate.calibrate` (``distance``, ``v_avg``).

    Returns
    -------
    dict
        ``vehicle``; the drawn factors and the true coefficients (``mass``, ``c_Dx`` ..);
        the fitted ones (``c_Dx_fit`` ..); ``wind_mean_x`` .. and ``sigma_x`` ..;
        ``rmse_x``, ``rmse_y``, ``rmse_z`` (m/s, world axes).

    Raises
    ------
    TrialFailed, CalibrationError
        If the vehicle diverges in either flight.
    """
    draws = {**draw(seed), **(overrides or {})}
    truth = randomised(vehicles.get(vehicle), draws)
    believed, fitted, _ = calibrate(truth, seed=10 * seed, sim_rate=SIM_RATE, info=True, **(calibration or {}))
    mean, sigma = np.asarray(draws["wind_mean"], float), np.asarray(draws["wind_sigma"], float)
    results = hover_in_gusts(truth, believed, mean, sigma, 10 * seed + 5, tuning, hover_time)
    rmse = wind_rmse(results)
    row = {"vehicle": vehicle}
    row.update({f"{name}_factor": draws[f"{name}_factor"] for name in DRAWN})
    row.update({name: truth[name] for name in DRAWN})
    row.update({f"{name}_fit": fitted[name] for name in COEFFICIENTS})
    row.update({f"wind_mean_{a}": float(m) for a, m in zip("xyz", mean)})
    row.update({f"sigma_{a}": float(s) for a, s in zip("uvw", sigma)})
    row.update({f"gust_std_{a}": float(s) for a, s in zip("xyz", np.std(results["state"]["wind"], axis=0))})
    row.update({f"rmse_{a}": float(r) for a, r in zip("xyz", rmse)})
    return row
