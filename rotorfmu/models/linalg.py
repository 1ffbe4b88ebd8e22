"""Small dense linear algebra on lists of floats, for the filters and the solvers.

Matrices are lists of rows. Sizes here are a handful to a few dozen, where plain
Python beats the cost of converting to numpy (and the FMUs have no numpy).
"""

import math


def identity(n, value=1.0):
    """value I_n."""
    return [[value if i == j else 0.0 for j in range(n)] for i in range(n)]


def diagonal(values):
    """The diagonal matrix of ``values``."""
    n = len(values)
    return [[float(values[i]) if i == j else 0.0 for j in range(n)] for i in range(n)]


def transpose(M):
    """M^T."""
    return [list(col) for col in zip(*M)]


def matmul(A, B):
    """A B."""
    Bt = list(zip(*B))
    return [[sum(a * b for a, b in zip(row, col)) for col in Bt] for row in A]


def add(A, B):
    """A + B for vectors or matrices of the same shape."""
    if A and isinstance(A[0], (list, tuple)):
        return [[a + b for a, b in zip(ra, rb)] for ra, rb in zip(A, B)]
    return [a + b for a, b in zip(A, B)]


def sub(A, B):
    """A - B for vectors or matrices of the same shape."""
    if A and isinstance(A[0], (list, tuple)):
        return [[a - b for a, b in zip(ra, rb)] for ra, rb in zip(A, B)]
    return [a - b for a, b in zip(A, B)]


def scale(s, A):
    """s A for a scalar s."""
    if A and isinstance(A[0], (list, tuple)):
        return [[s * a for a in row] for row in A]
    return [s * a for a in A]


def outer(a, b):
    """a b^T."""
    return [[x * y for y in b] for x in a]


def symmetrized(M):
    """(M + M^T) / 2."""
    n = len(M)
    return [[0.5 * (M[i][j] + M[j][i]) for j in range(n)] for i in range(n)]


def cholesky(M):
    """Lower-triangular L with L L^T = M.

    Raises
    ------
    ValueError
        If M is not (numerically) positive definite or holds a non-finite entry.
    """
    n = len(M)
    L = [[0.0] * n for _ in range(n)]
    for j in range(n):
        s = M[j][j] - sum(L[j][k] * L[j][k] for k in range(j))
        if not s > 0.0 or not math.isfinite(s):
            raise ValueError(f"matrix is not positive definite (pivot {j}: {s!r})")
        d = math.sqrt(s)
        L[j][j] = d
        for i in range(j + 1, n):
            L[i][j] = (M[i][j] - sum(L[i][k] * L[j][k] for k in range(j))) / d
    return L


def cholesky_solve(L, B):
    """X with L L^T X = B, for B a list of rows (n x k)."""
    n = len(L)
    k = len(B[0])
    Y = [[0.0] * k for _ in range(n)]
    for i in range(n):
        for c in range(k):
            Y[i][c] = (B[i][c] - sum(L[i][j] * Y[j][c] for j in range(i))) / L[i][i]
    X = [[0.0] * k for _ in range(n)]
    for i in range(n - 1, -1, -1):
        for c in range(k):
            X[i][c] = (Y[i][c] - sum(L[j][i] * X[j][c] for j in range(i + 1, n))) / L[i][i]
    return X
