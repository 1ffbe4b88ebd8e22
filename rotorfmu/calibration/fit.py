"""Least squares over all flights at once: the model of :mod:`.model` fitted with casadi.

The residuals are, for every flying row of every log (``FlightLog.flying``), the
accelerometer's three axes (m/s^2) and the change of the three body rates over the
next ``model.WINDOW`` rows, model's integral of w_dot against the gyroscope's, divided
by ``model.RATE_WEIGHT``. casadi builds the residuals and their exact Jacobian from
the models' equations; a bounded trust-region Gauss-Newton (scipy's ``least_squares``,
``trf``) minimises half their sum of squares within the bounds of ``model.PARAMETERS``.

Held, not fitted: the z accelerometer bias, which beside the PWM map's offset the
flights do not determine, is the rest before takeoff's (:func:`rest_accel_bias_z`).

The uncertainty is heteroskedasticity and autocorrelation consistent (Newey-West):
the residuals of neighbouring rows are strongly correlated (the model misses slow
things, a gust, a motor warming), so the rows are not independent samples. With J the
Jacobian, g_k = J_k^T r_k the score of time row k (its six residuals) and a Bartlett
window of ``HAC_SECONDS`` within each log,

    cov = (J^T J)^-1 S (J^T J)^-1,   S = G_0 + sum_(l=1..L) (1 - l / (L + 1)) (G_l + G_l^T),
    G_l = sum_k g_k g_(k-l)^T

``Fit.std_iid`` keeps the textbook sigma^2 (J^T J)^-1 beside it, which treats rows as
independent and is too small by the square root of the rows per independent sample.
"""

from dataclasses import dataclass, field

import casadi as ca
import numpy as np
from scipy.optimize import least_squares

from ..errors import UserError
from ..models.multirotor import GRAVITY
from . import model

HAC_SECONDS = 2.0  # Newey-West window: the residuals' autocorrelation has decayed within it
# Fitted per flight: the centre of mass moves with the battery's seat, and the accelerometer's bias in x and y
# with each power-up (a MEMS sensor's turn-on bias; the rest before takeoff cannot tell it from a tilt).
PER_FLIGHT = ("com_x", "com_y", "accel_bias_x", "accel_bias_y")
TRIM_SECONDS = 2.0  # airborne seconds of a new flight its PER_FLIGHT values are trimmed on (the takeoff climb)


@dataclass
class Fit:
    """A fitted parameter set.

    Attributes
    ----------
    vehicle : model.Vehicle
    values : dict
        ``{name: value}`` of ``model.PARAMETERS``.
    std : dict
        Their standard deviations, autocorrelation consistent (Newey-West, see the
        module text); 0 for the held ones.
    at_bound : list of str
        The parameters that ended on a bound.
    logs : list of str
        The names of the logs fitted.
    rows : int
        The residual rows used.
    gyro_bias : ndarray (3,)
        The gyroscope bias, the mean rate at rest before takeoff over the logs.
    held : dict
        The parameters held, not fitted, and their values.
    std_iid : dict
        The fitted shared parameters' standard deviations for independent rows (the
        textbook sigma^2 (J^T J)^-1; too small where the residuals are correlated).
    flights : dict
        ``{log name: {name: value}}`` of the :data:`PER_FLIGHT` parameters.
    """

    vehicle: model.Vehicle
    values: dict
    std: dict
    at_bound: list
    logs: list
    rows: int
    gyro_bias: np.ndarray = field(default_factory=lambda: np.zeros(3))
    held: dict = field(default_factory=dict)
    std_iid: dict = field(default_factory=dict)
    flights: dict = field(default_factory=dict)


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
    """casadi Function ``theta -> residuals`` over ``logs`` and the time rows of each log.

    ``theta`` is (len(PARAMETERS), len(logs)): one column of parameter values per log.
    """
    commands_of, dynamics_of = model.command_function(vehicle), model.dynamics_function(vehicle)
    theta = ca.MX.sym("theta", len(model.PARAMETERS), len(logs))
    parts = []
    for a, log in enumerate(logs):
        rows = fit_rows(log, every)
        if len(rows) == 0:
            raise UserError(f"{log.name}: no flying rows to fit (every motor on, {0.1:g} m above the ground)")
        column = theta[:, a]
        tau_m, delay = column[model.NAMES.index("tau_m")], column[model.NAMES.index("pwm_delay")]
        commands = commands_of.map(len(log))(column, ca.DM(model.drive_data(log)))
        speeds = model.rotor_speeds(commands, model.elapsed_times(log.time), tau_m, delay)
        accel, w_dot = dynamics_of.map(len(log))(column, speeds, ca.DM(model.state_data(log)))
        measured = ca.DM(log.accel[rows].T)
        parts.append(ca.vec(accel[:, rows.tolist()] - measured))
        window = _window_matrix(log, rows)
        rate_change = ca.DM((log.gyro[rows + model.WINDOW] - log.gyro[rows]).T)
        parts.append(ca.vec((ca.mtimes(w_dot, window.T) - rate_change) / model.RATE_WEIGHT))
    return ca.Function("residuals", [theta], [ca.vertcat(*parts)]), [len(fit_rows(g, every)) for g in logs]


def gyro_bias(logs):
    """The mean gyroscope reading at rest before takeoff, over the logs with such rows."""
    rest = [log.gyro[: log._rest_end()] for log in logs if log._rest_end() > 0]
    return np.concatenate(rest).mean(axis=0) if rest else np.zeros(3)


def rest_accel_bias_z(logs):
    """The z accelerometer bias at rest before takeoff: the mean |specific force| less g, m/s^2.

    At rest the accelerometer reads g along the IMU's z (the reader aligns the frames
    there), so what it reads beyond g is its bias (and scale error) in z. 0 without rest rows.
    """
    rest = [log.accel[: log._rest_end()] for log in logs if log._rest_end() > 0]
    return float(np.linalg.norm(np.concatenate(rest), axis=1).mean() - GRAVITY) if rest else 0.0


def hac_covariance(jac, res, counts, lags):
    """Newey-West covariance of the fitted vector from the Jacobian and residuals at the optimum.

    Parameters
    ----------
    jac : ndarray (M, p)
    res : ndarray (M,)
    counts : list of int
        Time rows per log; the residuals of each log are its accelerometer block (3 per
        row) then its rate block (3 per row), as :func:`residual_function` orders them.
    lags : int
        The Bartlett window, in time rows.

    Returns
    -------
    hac, iid : ndarray (p, p)
        The autocorrelation-consistent covariance and the one for independent rows.
    """
    bread = np.linalg.pinv(jac.T @ jac)
    meat = np.zeros_like(bread)
    base = 0
    for rows in counts:
        accel = base + np.arange(3 * rows).reshape(rows, 3)
        rate = accel + 3 * rows
        index = np.concatenate([accel, rate], axis=1)
        scores = np.einsum("kci,kc->ki", jac[index], res[index])
        meat += scores.T @ scores
        for lag in range(1, min(lags, rows - 1) + 1):
            gamma = scores[lag:].T @ scores[:-lag]
            meat += (1.0 - lag / (lags + 1.0)) * (gamma + gamma.T)
        base += 6 * rows
    sigma2 = float(res @ res) / max(1, len(res) - jac.shape[1])
    return bread @ meat @ bread, sigma2 * bread


def fit(logs, vehicle=None, every=1, start=None, held=None, per_flight=PER_FLIGHT, max_evaluations=100, verbose=False):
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
    held : dict, optional
        Parameters held at the given values, not fitted (default: ``accel_bias_z`` at
        :func:`rest_accel_bias_z`).
    per_flight : tuple of str
        Parameters fitted once per log (default :data:`PER_FLIGHT`: the centre of mass in
        the rotor plane and the accelerometer's x and y bias); ``Fit.values`` has their
        mean, ``Fit.flights`` each log's.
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
    held = {"accel_bias_z": rest_accel_bias_z(logs)} if held is None else dict(held)
    for name in (*held, *per_flight):
        if name not in model.NAMES:
            raise UserError(f"parameter {name!r}: not one of {', '.join(model.NAMES)}")
    per_flight = tuple(n for n in per_flight if n not in held)
    residuals, counts = residual_function(vehicle, logs, every)
    shared = [p for p in model.PARAMETERS if p.name not in held and p.name not in per_flight]
    own = [p for p in model.PARAMETERS if p.name in per_flight]
    free = shared + own * len(logs)  # the fitted vector: the shared ones, then each log's own
    scale = np.array([p.scale for p in free])
    x = ca.MX.sym("x", len(free))
    slot = {p.name: i for i, p in enumerate(shared)}

    def value(name, a):
        if name in held:
            return ca.MX(held[name])
        i = slot[name] if name in slot else len(shared) + a * len(own) + [p.name for p in own].index(name)
        return x[i] * scale[i]

    theta = ca.horzcat(*[ca.vertcat(*[value(n, a) for n in model.NAMES]) for a in range(len(logs))])
    r = residuals(theta)
    evaluate = ca.Function("r", [x], [r])
    jacobian = ca.Function("J", [x], [ca.jacobian(r, x)])
    x0 = np.array([(start or {}).get(p.name, p.start) for p in free]) / scale
    lower = np.array([p.lower for p in free]) / scale
    upper = np.array([p.upper for p in free]) / scale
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
    dt = float(np.median(np.concatenate([np.diff(log.time) for log in logs])))
    lags = int(np.ceil(HAC_SECONDS / (dt * int(every))))
    hac, iid = hac_covariance(solution.jac, solution.fun, counts, lags)
    fitted = solution.x * scale
    hac_std = np.sqrt(np.clip(np.diag(hac), 0.0, None)) * scale
    iid_std = np.sqrt(np.clip(np.diag(iid), 0.0, None)) * scale
    flights = {
        log.name: {p.name: float(fitted[len(shared) + a * len(own) + j]) for j, p in enumerate(own)}
        for a, log in enumerate(logs)
    }
    values = {**held, **{p.name: float(v) for p, v in zip(shared, fitted)}}
    values.update({n: float(np.mean([f[n] for f in flights.values()])) for n in per_flight})
    std = {name: 0.0 for name in held}
    std.update({p.name: float(v) for p, v in zip(shared, hac_std)})
    std.update({n: float(np.std([f[n] for f in flights.values()])) for n in per_flight})
    std_iid = {p.name: float(v) for p, v in zip(shared, iid_std)}
    at_bound = [
        p.name for p, xo, lo, hi in zip(free, solution.x, lower, upper) if min(xo - lo, hi - xo) < 1e-4 * (hi - lo)
    ]
    return Fit(
        vehicle=vehicle,
        values={name: values[name] for name in model.NAMES},
        std={name: std[name] for name in model.NAMES},
        at_bound=sorted(set(at_bound)),
        logs=[log.name for log in logs],
        rows=sum(counts),
        gyro_bias=gyro_bias(logs),
        held=held,
        std_iid=std_iid,
        flights=flights,
    )


def trim(fitted, log, seconds=TRIM_SECONDS):
    """``fitted`` with its :data:`PER_FLIGHT` parameters fitted to ``log``'s first ``seconds`` airborne.

    The centre of mass moves with the battery's seat from flight to flight and the
    accelerometer's x and y bias with each power-up; a flight never seen is trimmed on
    its takeoff (the climb to the start of the manoeuvre), every other parameter held at
    ``fitted``'s, as its gyroscope bias is taken from its rest before takeoff.
    """
    flying = np.flatnonzero(log.flying)
    if len(flying) == 0:
        raise UserError(f"{log.name}: no flying rows to trim on")
    end = int(np.searchsorted(log.time, log.time[flying[0]] + seconds)) + model.WINDOW + 1
    head = log.rows(slice(0, min(end, len(log))))
    held = {n: v for n, v in fitted.values.items() if n not in PER_FLIGHT}
    own = fit([head], fitted.vehicle, held=held, per_flight=PER_FLIGHT, start=fitted.values, max_evaluations=30)
    values = {**fitted.values, **own.values}
    return Fit(
        vehicle=fitted.vehicle,
        values={name: values[name] for name in model.NAMES},
        std=fitted.std,
        at_bound=fitted.at_bound,
        logs=fitted.logs,
        rows=fitted.rows,
        gyro_bias=fitted.gyro_bias,
        held=fitted.held,
        std_iid=fitted.std_iid,
        flights={**fitted.flights, log.name: own.flights[head.name]},
    )
