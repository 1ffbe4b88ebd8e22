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


def solve(A, b):
    """Solve A X = b by Gaussian elimination with partial pivoting.

    Parameters
    ----------
    A : sequence of n rows of n floats
    b : sequence of n floats, or of n rows of k floats (several right-hand sides)

    Returns
    -------
    list
        X, shaped like ``b``.

    Raises
    ------
    ZeroDivisionError
        If A is singular (a zero pivot column).

    Notes
    -----
    Row k is swapped with the row below it whose entry in column k is largest in
    magnitude, then eliminated from all rows below; back substitution follows. Cost
    n^3/3 multiplications: fine for the n <= ~100 of allocation and minimum snap.
    """
    n = len(A)
    vector = not isinstance(b[0], (list, tuple))
    rhs = [[float(v)] for v in b] if vector else [[float(v) for v in row] for row in b]
    M = [[float(v) for v in A[i]] + rhs[i] for i in range(n)]
    width = len(M[0])
    for k in range(n):
        p = max(range(k, n), key=lambda i: abs(M[i][k]))
        if M[p][k] == 0.0:
            raise ZeroDivisionError("singular matrix in solve()")
        if p != k:
            M[k], M[p] = M[p], M[k]
        pivot_row = M[k]
        pivot = pivot_row[k]
        for i in range(k + 1, n):
            row = M[i]
            factor = row[k] / pivot
            if factor != 0.0:
                for j in range(k, width):
                    row[j] -= factor * pivot_row[j]
    X = [[0.0] * (width - n) for _ in range(n)]
    for i in range(n - 1, -1, -1):
        row = M[i]
        for c in range(width - n):
            s = row[n + c]
            for j in range(i + 1, n):
                s -= row[j] * X[j][c]
            X[i][c] = s / row[i]
    return [x[0] for x in X] if vector else X


def inverse(A):
    """A^-1 (rows), by :func:`solve` with the identity as right-hand sides."""
    return solve(A, identity(len(A)))
