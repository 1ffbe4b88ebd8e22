"""The native WindUKF: :mod:`rotorfmu.models.wind_estimation`'s filter on the twin's symbols.

The filter's arithmetic (the sigma points, the process and measurement models with the
drag forces, the weighted means and covariances, the gain's triangular solves) is traced
through :meth:`rotorfmu.models.ukf.SigmaPoints.points`, :func:`rotorfmu.models.ukf.update`
and :func:`~rotorfmu.models.ukf.predict` themselves. What branches on numbers is the model
file's C (``c/wind_ukf_model.c``): each Cholesky factorisation with its repair by diagonal
loading (:func:`rotorfmu.models.ukf.robust_cholesky`), the rejection of a non-finite
update, and the choice between held and step-averaged rotor speeds (``tau_m`` > 0). While
tracing, ``ukf.robust_cholesky`` is replaced by a recorder that returns a fresh symbol for
each factor and keeps the matrix it was asked to factorise. One correction is then
``WindUKF_spread`` (the matrix of the sigma points' factor), ``WindUKF_points`` (the points
from that factor), ``WindUKF_innovation`` (S, from the points) and ``WindUKF_correct``
(from the points and the factor of S); a prediction is ``WindUKF_spread``,
``WindUKF_points`` and ``WindUKF_predict_held`` or ``_averaged``.

The sigma points, their weights, -m g and 1 / m are inputs rather than expressions, because
casadi's rewrites of them round differently from the equations (see :class:`_SigmaPoints`
and :class:`_Mass`). Rotor slots past ``num_rotors`` enter with zero speed and position
(``if_else``), which adds exact zeros to the equations' sums over the rotors: one function
serves every rotor count.
"""

from contextlib import contextmanager

import casadi as ca

from ...models import ukf
from ...models.checks import MAX_ROTORS
from ...models.multirotor import MultirotorParams
from ...models.wind_estimation import STATE_SIZE
from ...models.wind_estimation import WindUKF as WindFilter
from ..symbolic import function

IDENTIFIER = "WindUKF"
MODEL_FILE = "wind_ukf_model.c"
N = STATE_SIZE


class _Mass:
    """The mass m, with 1 / m the symbol ``inverse`` (the model file's 1.0 / m).

    casadi rewrites x (1 / m) as x / m, which rounds differently from the equations'
    product with ``inv_m = 1.0 / p.mass`` (``wind_estimation.HeldInputForce``).
    """

    def __init__(self, mass, inverse):
        self.mass, self.inverse = mass, inverse

    def __rtruediv__(self, numerator):
        return self.inverse if isinstance(numerator, float) and numerator == 1.0 else numerator / self.mass


def _params(V, weight, inverse_mass):
    """The filter's :class:`MultirotorParams` on the symbols, every rotor slot (unused ones zero).

    ``weight`` and ``inverse_mass`` are the symbols of -m g and 1 / m, computed by the model
    file: casadi would simplify the equations' (-m g) / m to -g and x (1 / m) to x / m,
    which round differently.
    """
    n = V("num_rotors")
    p = object.__new__(MultirotorParams)
    p.mass, p.gravity = _Mass(V("mass"), inverse_mass), V("g")
    positions = V("rotor_pos")
    p.rotor_positions = tuple(
        tuple(c if i < 3 else ca.if_else(n > i, c, 0.0) for c in positions[3 * i : 3 * i + 3])
        for i in range(MAX_ROTORS)
    )
    p.num_rotors = n
    p.k_eta, p.k_m = V("k_eta"), V("k_m")
    p.k_d, p.k_z, p.k_h, p.k_flap = (V(k) for k in ("k_d", "k_z", "k_h", "k_flap"))
    p.c_D = tuple(V(k) for k in ("c_Dx", "c_Dy", "c_Dz"))
    p.aero = True  # as fmu_runtime.vehicle.multirotor_params
    p.weight = (0.0, 0.0, weight)  # -m g
    return p


def _slots(V, name):
    """The rotor inputs ``name``, zero past num_rotors."""
    n = V("num_rotors")
    return [c if i < 3 else ca.if_else(n > i, c, 0.0) for i, c in enumerate(V(name))]


class _SigmaPoints(ukf.SigmaPoints):
    """:class:`rotorfmu.models.ukf.SigmaPoints` on symbols, its points given rather than computed.

    ``weights`` = (n + lambda, 1 / (2 (n + lambda)), W_0^m, W_0^c, -m g, 1 / m) and the points are
    symbols that the model file fills: it computes the weights as ``SigmaPoints`` does and
    the points with :func:`functions`' ``WindUKF_points`` (``SigmaPoints.points`` traced).
    On symbols casadi would otherwise simplify n + (alpha^2 (n + kappa) - n) to
    alpha^2 (n + kappa) and a point's deviation (m + c) - m to c, both of which round
    differently from the equations on floats.
    """

    def __init__(self, weights, points):
        self.n, self.spread = N, weights[0]
        self.mean_weights = [weights[2]] + [weights[1]] * (2 * N)
        self.cov_weights = [weights[3]] + [weights[1]] * (2 * N)
        self.given = [[points[N * i + j] for j in range(N)] for i in range(2 * N + 1)]

    def points(self, mean, covariance):
        return self.given, False


def _filter(V, h, weights, points):
    """A :class:`rotorfmu.models.wind_estimation.WindUKF` whose parameters, step and sigma points are symbols."""
    f = object.__new__(WindFilter)
    f.params, f.dt, f.tau_m = _params(V, weights[4], weights[5]), h, V("tau_m")
    f.sigma = _SigmaPoints(weights, points)
    f.Q = _diagonal([V("Q_velocity")] * 3 + [V("Q_wind")] * 3)
    f.R = _diagonal([V("R_velocity")] * 3 + [V("R_accel")] * 3)
    return f


def _diagonal(values):
    return [[values[i] if i == j else 0.0 for j in range(N)] for i in range(N)]


def _rows(flat):
    return [[flat[N * i + j] for j in range(N)] for i in range(N)]


def _flat(rows):
    return [c for row in rows for c in row]


class _Factors:
    """Stands in for ``ukf.robust_cholesky``: a fresh lower-triangular symbol per call, the matrix kept."""

    def __init__(self):
        self.matrices, self.symbols = [], []

    def __call__(self, matrix, max_tries=30):
        L = ca.SX.sym(f"L{len(self.symbols)}", N * N)
        self.matrices.append(_flat(matrix))
        self.symbols.append(L)
        return [[L[N * i + j] if j <= i else 0.0 for j in range(N)] for i in range(N)], False


@contextmanager
def _factored_by(factors):
    original = ukf.robust_cholesky
    ukf.robust_cholesky = factors
    try:
        yield
    finally:
        ukf.robust_cholesky = original


def functions(V):
    h, weights = ca.SX.sym("h"), ca.SX.sym("weights", 6)
    mean, P, X = ca.SX.sym("mean", N), ca.SX.sym("P", N * N), ca.SX.sym("X", (2 * N + 1) * N)
    m0, P0 = [mean[i] for i in range(N)], _rows([P[k] for k in range(N * N)])
    f = _filter(V, h, weights, X)
    q, w, velocity, accel = V("q"), V("w"), V("v"), V("accel")
    speeds = _slots(V, "rotor_speeds")

    # SigmaPoints.points: the matrix to factorise, and the points from its factor
    factors = _Factors()
    with _factored_by(factors):
        points, _ = ukf.SigmaPoints.points(f.sigma, m0, P0)
    (spread_P,), (L,) = factors.matrices, factors.symbols
    out = [
        function("WindUKF_spread", [weights, P], [spread_P], ["weights", "P"], ["spread_P"]),
        function("WindUKF_points", [mean, L], [_flat(points)], ["mean", "L"], ["X"]),
    ]
    # WindFilter.corrected on the points X, the innovation covariance's factorisation recorded
    _, measure = f._models(q, w, speeds)
    factors = _Factors()
    with _factored_by(factors):
        m1, P1, _ = ukf.update(f.sigma, m0, P0, f.sigma.given, measure, [*velocity, *accel], f.R)
    (innovation,), (L_S,) = factors.matrices, factors.symbols
    arguments, names = [V.symbol, weights, mean, P, X], ["v", "weights", "mean", "P", "X"]
    out.append(function("WindUKF_innovation", arguments, [innovation], names, ["S"]))
    out.append(function("WindUKF_correct", [*arguments, L_S], [m1, _flat(P1)], [*names, "L_S"], ["mean1", "P1"]))
    # WindFilter.predict on the points X, the rotor speeds held and step-averaged (tau_m > 0)
    for name, speeds_dot in (("held", None), ("averaged", _slots(V, "rotor_speeds_dot"))):
        process, _ = f._models(q, w, speeds, speeds_dot)
        m2, P2, _, _ = ukf.predict(f.sigma, m0, P0, process, f.Q)
        out.append(
            function(f"WindUKF_predict_{name}", [*arguments, h], [m2, _flat(P2)], [*names, "h"], ["mean1", "P1"])
        )
    return out


def constants(V):
    return {"RF_N": N}
