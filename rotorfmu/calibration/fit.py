"""Least squares over all flights at once: the model of :mod:`.model` fitted with casadi.

The residuals are, for every flying row of every log (``FlightLog.flying``), the
accelerometer's three axes (m/s^2) and the change of the three body rates over the
next ``model.WINDOW`` rows, model's integral of w_dot against the gyroscope's, divided
by ``model.RATE_WEIGHT``. casadi builds the residuals and their exact Jacobian from
the models' equations; a bounded trust-region Gauss-Newton (scipy's ``least_squares``,
``trf``) minimises half their sum of squares within the bounds of ``model.PARAMETERS``. The uncertainty is
the Gauss-Newton covariance at the optimum, sigma^2 (J^T J)^-1 with sigma^2 the mean
square residual: it treats the rows as independent, so it is a lower bound where
residuals are correlated in time.
"""

from dataclasses import dataclass, field

import casadi as ca
import numpy as np
from scipy.optimize import least_squares

from ..errors import UserError
from . import model


@dataclass
class Fit:
    """A fitted parameter set.

    Attributes
    ----------
    vehicle : model.Vehicle
    values : dict
        ``{name: value}`` of ``model.PARAMETERS``.
    std : dict
        Their standard deviations (Gauss-Newton).
    at_bound : list of str
        The parameters that ended on a bound.
    logs : list of str
        The names of the logs fitted.
    rows : int
        The residual rows used.
    gyro_bias : ndarray (3,)
        The gyroscope bias, the mean rate at rest before takeoff over the logs.
    """

    vehicle: model.Vehicle
    values: dict
    std: dict
    at_bound: list
    logs: list
    rows: int
    gyro_bias: np.ndarray = field(default_factory=lambda: np.zeros(3))


def _window_matrix(log, rows):
    """Sparse (len(rows), N): row r sums dt * w_dot over rows r .. r + WINDOW - 1."""
    dt = np.diff(log.time, append=log.time[-1])
    i, j, v = [], [], []
    for a, r in enumerate(rows):
        for k in range(r, r + model.WINDOW):
            i.append(a)
            j.append(k)
            v.append(dt[k])
    return ca.DM(ca.Sparsity.triplet(len(rows), len(log), i, j), v)


def fit_rows(log, every=1):
    """The rows of ``log`` the fit uses (flying, its rate window flying too), every ``every``-th."""
    flying = log.flying
    window = np.zeros(len(log), bool)
    window[: len(log) - model.WINDOW] = flying[model.WINDOW :] & flying[: len(log) - model.WINDOW]
    return np.flatnonzero(flying & window)[:: int(every)]


def residual_function(vehicle, logs, every=1):
    """casadi Function ``theta -> residuals`` over ``logs`` and the residual count."""
    commands_of, dynamics_of = model.command_function(vehicle), model.dynamics_function(vehicle)
    theta = ca.MX.sym("theta", len(model.PARAMETERS))
    tau_m = theta[model.NAMES.index("tau_m")]
    parts = []
    for log in logs:
        rows = fit_rows(log, every)
        if len(rows) == 0:
            raise UserError(f"{log.name}: no flying rows to fit (every motor on, {0.1:g} m above the ground)")
        commands = commands_of.map(len(log))(theta, ca.DM(model.drive_data(log)))
        speeds = model.rotor_speeds(commands, model.elapsed_times(log.time), tau_m)
        accel, w_dot = dynamics_of.map(len(log))(theta, speeds, ca.DM(model.state_data(log)))
        measured = ca.DM(log.accel[rows].T)
        parts.append(ca.vec(accel[:, rows.tolist()] - measured))
        window = _window_matrix(log, rows)
        rate_change = ca.DM((log.gyro[rows + model.WINDOW] - log.gyro[rows]).T)
        parts.append(ca.vec((ca.mtimes(w_dot, window.T) - rate_change) / model.RATE_WEIGHT))
    return ca.Function("residuals", [theta], [ca.vertcat(*parts)]), sum(len(fit_rows(g, every)) for g in logs)


def gyro_bias(logs):
    """The mean gyroscope reading at rest before takeoff, over the logs with such rows."""
    rest = [log.gyro[: log._rest_end()] for log in logs if log._rest_end() > 0]
    return np.concatenate(rest).mean(axis=0) if rest else np.zeros(3)


def fit(logs, vehicle=None, every=1, start=None, max_evaluations=100, verbose=False):
    """Fit :data:`model.PARAMETERS` to ``logs`` at once.

    Parameters
    ----------
    logs : list of FlightLog
    vehicle : model.Vehicle, optional
        Default: :func:`model.crazyflie`.
    every : int
        Use every ``every``-th flying row (1: all); the model still runs on every row.
    start : dict, optional
        Start values by name (default ``model.PARAMETERS``' own).
    max_evaluations : int
        Most residual evaluations of the trust-region solver.

    Returns
    -------
    Fit
    """
    vehicle = vehicle or model.crazyflie()
    for log in logs:
        if log.pwm.shape[1] != vehicle.num_rotors:
            raise UserError(f"{log.name}: {log.pwm.shape[1]} PWM columns, the vehicle has {vehicle.num_rotors} rotors")
    residuals, rows = residual_function(vehicle, logs, every)
    scale = np.array([p.scale for p in model.PARAMETERS])
    x = ca.MX.sym("x", len(scale))
    r = residuals(x * scale)
    evaluate = ca.Function("r", [x], [r])
    jacobian = ca.Function("J", [x], [ca.jacobian(r, x)])
    x0 = np.array([(start or {}).get(p.name, p.start) for p in model.PARAMETERS]) / scale
    lower = np.array([p.lower for p in model.PARAMETERS]) / scale
    upper = np.array([p.upper for p in model.PARAMETERS]) / scale
    solution = least_squares(
        lambda xs: np.array(evaluate(xs)).ravel(),
        np.clip(x0, lower, upper),
        jac=lambda xs: np.array(jacobian(xs)),
        bounds=(lower, upper),
        method="trf",
        x_scale="jac",
        max_nfev=max_evaluations,
        verbose=2 if verbose else 0,
    )
    x_opt = solution.x
    res = solution.fun
    dof = max(1, len(res) - len(scale))
    sigma2 = float(res @ res) / dof
    covariance = sigma2 * np.linalg.pinv(solution.jac.T @ solution.jac) * np.outer(scale, scale)
    values = x_opt * scale
    std = np.sqrt(np.clip(np.diag(covariance), 0.0, None))
    span = upper - lower
    at_bound = [
        p.name
        for p, xo, lo, hi, s in zip(model.PARAMETERS, x_opt, lower, upper, span)
        if min(xo - lo, hi - xo) < 1e-4 * s
    ]
    return Fit(
        vehicle=vehicle,
        values=model.as_dict(values),
        std=model.as_dict(std),
        at_bound=at_bound,
        logs=[log.name for log in logs],
        rows=rows,
        gyro_bias=gyro_bias(logs),
    )
