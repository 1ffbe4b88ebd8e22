"""The unscented Kalman filter (Julier and Uhlmann; Wan and van der Merwe's scaled sigma points).

State mean m (n) and covariance P (n x n), process y = f(m), measurement z = h(m),
additive noise covariances Q and R. With lambda = alpha^2 (n + kappa) - n:

    sigma points   X_0 = m,  X_i = m + [sqrt((n + lambda) P)]_i,  X_{n+i} = m - [...]_i
    weights        W_0^m = lambda / (n + lambda),  W_0^c = W_0^m + 1 - alpha^2 + beta,
                   W_i^m = W_i^c = 1 / (2 (n + lambda))
    predict        Y_i = f(X_i),  m- = sum W^m Y,  P- = sum W^c (Y - m-)(Y - m-)^T + Q
    update         Z_i = h(Y_i),  z^ = sum W^m Z,  S = sum W^c (Z - z^)(Z - z^)^T + R,
                   C = sum W^c (Y - m-)(Z - z^)^T,  K = C S^-1,
                   m = m- + K (z - z^),  P = P- - K S K^T

The square root is a Cholesky factor. P is re-symmetrised after each update; if the
factorisation fails, the covariance is repaired (diagonal loading until it factors)
and the repair is reported to the caller, which logs it.
"""

from numbers import Real
from operator import mul

from .linalg import add, cholesky, cholesky_solve, scale, sub, symmetrized, transpose


class SigmaPoints:
    """Scaled sigma-point weights for a state of size n."""

    def __init__(self, n, alpha=1e-3, beta=2.0, kappa=0.0):
        self.n = n
        self.lam = alpha * alpha * (n + kappa) - n
        self.spread = n + self.lam
        if isinstance(self.spread, Real) and self.spread <= 0:
            raise ValueError(f"alpha^2 (n + kappa) = {self.spread!r} violates alpha^2 (n + kappa) > 0")
        w = 0.5 / self.spread
        self.mean_weights = [self.lam / self.spread] + [w] * (2 * n)
        self.cov_weights = [self.lam / self.spread + 1.0 - alpha * alpha + beta] + [w] * (2 * n)

    def points(self, mean, covariance):
        """The 2n + 1 sigma points of (mean, covariance); returns (points, repaired)."""
        L, repaired = robust_cholesky(scale(self.spread, covariance))
        columns = transpose(L)
        points = [list(mean)]
        points += [[m + c for m, c in zip(mean, col)] for col in columns]
        points += [[m - c for m, c in zip(mean, col)] for col in columns]
        return points, repaired


def robust_cholesky(matrix, max_tries=30):
    """Lower Cholesky factor of a symmetric matrix, loading the diagonal if it is not positive definite.

    Returns
    -------
    L : list of rows
    repaired : bool
        True when diagonal loading was needed.
    """
    try:
        return cholesky(matrix), False
    except ValueError:
        pass
    n = len(matrix)
    size = max(abs(matrix[i][i]) for i in range(n)) or 1.0
    load = 1e-12 * size
    for _ in range(max_tries):
        loaded = [[matrix[i][j] + (load if i == j else 0.0) for j in range(n)] for i in range(n)]
        try:
            return cholesky(loaded), True
        except ValueError:
            load *= 10.0
    identity = [[(size if i == j else 0.0) for j in range(n)] for i in range(n)]
    return cholesky(identity), True


def weighted_mean(weights, vectors):
    """sum_i w_i v_i."""
    return [sum(map(mul, weights, component)) for component in zip(*vectors)]


def weighted_cross_covariance(weights, a, a_mean, b, b_mean):
    """sum_i w_i (a_i - a_mean)(b_i - b_mean)^T."""
    # one column per component, across the points: every entry is one C-level dot product
    weighted = [[w * (x - m) for w, x in zip(weights, column)] for column, m in zip(zip(*a), a_mean)]
    if a is b and a_mean is b_mean:
        deviations = [[x - m for x in column] for column, m in zip(zip(*b), b_mean)]
        n = len(deviations)
        total = [[0.0] * n for _ in range(n)]
        for r in range(n):
            row = weighted[r]
            for c in range(r, n):
                total[r][c] = total[c][r] = sum(map(mul, row, deviations[c]))
        return total
    deviations = [[x - m for x in column] for column, m in zip(zip(*b), b_mean)]
    return [[sum(map(mul, row, column)) for column in deviations] for row in weighted]


def predict(sigma, mean, covariance, process, process_noise):
    """Propagate (mean, covariance) through ``process``; returns (mean, covariance, points, repaired)."""
    points, repaired = sigma.points(mean, covariance)
    propagated = [process(p) for p in points]
    m = weighted_mean(sigma.mean_weights, propagated)
    P = weighted_cross_covariance(sigma.cov_weights, propagated, m, propagated, m)
    return m, symmetrized(add(P, process_noise)), propagated, repaired


def update(sigma, mean, covariance, points, measure, measurement, measurement_noise):
    """Correct (mean, covariance) with one measurement; returns (mean, covariance, innovation)."""
    predicted = [measure(p) for p in points]
    z_hat = weighted_mean(sigma.mean_weights, predicted)
    S = add(weighted_cross_covariance(sigma.cov_weights, predicted, z_hat, predicted, z_hat), measurement_noise)
    C = weighted_cross_covariance(sigma.cov_weights, points, mean, predicted, z_hat)
    L, _ = robust_cholesky(symmetrized(S))
    innovation = sub(measurement, z_hat)
    # K = C S^-1, computed row by row as S^-1 C^T (S symmetric)
    K = transpose(cholesky_solve(L, transpose(C)))
    m = add(mean, [sum(k * e for k, e in zip(row, innovation)) for row in K])
    P = sub(covariance, outer_product_sum(K, S))
    return m, symmetrized(P), innovation


def outer_product_sum(K, S):
    """K S K^T."""
    columns = list(zip(*S))
    KS = [[sum(map(mul, row, col)) for col in columns] for row in K]
    return [[sum(map(mul, r1, r2)) for r2 in K] for r1 in KS]
