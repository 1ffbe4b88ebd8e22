"""Checks a design needs before it is solved, with errors that name the modes at fault.

A Riccati equation or a pole placement fails (or, worse, succeeds with a marginal
pole) when a mode that is not asymptotically stable is either out of reach of the
inputs (not stabilisable) or invisible to the weights or sensors (not detectable).
:func:`unreachable_modes` and :func:`unobservable_modes` find those modes (the part of
their eigenspace outside the reachable, or inside the unobservable, subspace of the
balanced model) and name the states that carry that part, so the error says *which* mode and *what to add*.
"""

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg


class DesignError(ValueError):
    """A design problem that has no (stabilising) solution, with the reason (a numerical
    library's ``ValueError``, like :class:`~rotorfmu.linear.TrimError`)."""


@dataclass(frozen=True)
class HiddenMode:
    """A mode that an input matrix cannot reach (or an output matrix cannot see).

    Attributes
    ----------
    eigenvalue : complex
        The open-loop eigenvalue (continuous s, or discrete z).
    states : tuple of str
        The states that carry it, in state order.
    """

    eigenvalue: complex
    states: tuple

    def describe(self, discrete=False):
        """``"the integrator (s = 0) in yaw"``."""
        lam = self.eigenvalue
        where = "z" if discrete else "s"
        marginal = abs(abs(lam) - 1.0) < 1e-7 if discrete else abs(lam.real) < 1e-7
        value = f"{lam.real:.4g}" + (f" +- {abs(lam.imag):.4g}j" if abs(lam.imag) > 1e-9 else "")
        if abs(lam - (1.0 if discrete else 0.0)) < 1e-7:
            value = "1" if discrete else "0"
        kind = (
            "integrator"
            if abs(lam - (1.0 if discrete else 0.0)) < 1e-7
            else "marginal mode"
            if marginal
            else "unstable mode"
        )
        return f"the {kind} ({where} = {value}) in {', '.join(self.states)}"


def unstable(lam, discrete, tol=1e-7):
    """True for an eigenvalue that is not asymptotically stable (within ``tol``)."""
    return abs(lam) >= 1.0 - tol if discrete else lam.real >= -tol * max(1.0, abs(lam))


def reachable_basis(A, B, rtol=1e-9):
    """Orthonormal basis of the subspace B can reach, by an orthogonalised block Krylov sequence.

    Starting from an orthonormal basis of range(B), each step multiplies the newest
    directions by A, removes (twice, for accuracy) their components along the basis
    so far, and keeps the singular directions above ``rtol`` times the norms: the
    staircase form of Van Dooren without forming A^k B.
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(A.shape[0], -1)
    n = A.shape[0]
    scale = max(np.linalg.norm(A, 2) if n else 0.0, np.linalg.norm(B, 2) if B.size else 0.0, 1e-300)

    def new_directions(W, basis):
        for _ in range(2):
            if basis.shape[1]:
                W = W - basis @ (basis.T @ W)
        if W.size == 0:
            return W[:, :0]
        U, S, _ = np.linalg.svd(W, full_matrices=False)
        return U[:, S > rtol * scale]

    start = B / np.linalg.norm(B, 2) * scale if np.any(B) else B
    basis = new_directions(start, np.zeros((n, 0)))
    newest = basis
    while newest.shape[1] and basis.shape[1] < n:
        newest = new_directions(A @ newest, basis)
        basis = np.hstack([basis, newest])
    return basis


def spectral_projector(A, inside):
    """Projector onto the invariant subspace of the eigenvalues for which inside(s) is True."""
    T, Z, k = scipy.linalg.schur(np.asarray(A).astype(complex), output="complex", sort=inside)
    n = A.shape[0]
    if k == n:
        return np.eye(n, dtype=complex)
    X = scipy.linalg.solve_sylvester(T[:k, :k], -T[k:, k:], -T[:k, k:])
    M = np.zeros((n, n), dtype=complex)
    M[:k, :k] = np.eye(k)
    M[:k, k:] = -X
    return Z @ M @ Z.conj().T


def balance(A, B, C):
    """Diagonal similarity D^-1 A D that equalises row and column norms (scipy), B and C with it."""
    A = np.asarray(A, dtype=float)
    _, (scale, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    return (
        A * scale[None, :] / scale[:, None],
        np.asarray(B, dtype=float) / scale[:, None],
        np.asarray(C, dtype=float) * scale[None, :],
    )


def _unit_columns(M):
    norms = np.linalg.norm(M, axis=0)
    return M[:, norms > 0] / norms[norms > 0]


def _groups(lam, tol):
    left = list(range(len(lam)))
    groups = []
    while left:
        i = left.pop(0)
        members = [i] + [k for k in left if abs(lam[k] - lam[i]) <= tol]
        left = [k for k in left if k not in members]
        groups.append(lam[members].mean())
    return groups


def _hidden(A, blind, names, discrete, only_unstable, share, tol=1e-6):
    """The eigenvalues of A whose invariant subspace has a part in the subspace ``blind``."""
    n = A.shape[0]
    lam_all = np.linalg.eigvals(A)
    scale = max(1.0, float(np.max(np.abs(lam_all))) if n else 1.0)
    found = []
    for lam in _groups(lam_all, 1e-6 * scale):
        if lam.imag < -1e-9 * scale or (only_unstable and not unstable(lam, discrete)):
            continue
        P = spectral_projector(
            A, lambda z, lam=lam: abs(z - lam) <= 1e-6 * scale or abs(z - np.conj(lam)) <= 1e-6 * scale
        )
        U, S, _ = np.linalg.svd(P)
        eigenspace = U[:, S > 0.5]
        part = blind @ (blind.conj().T @ eigenspace)
        if np.linalg.norm(part, 2) < tol:
            continue
        # name the states that take part in the mode (participation, the diagonal of P)
        # and lie outside what is reached (seen): the angle of a Jordan chain is named
        # although its eigenvector is mostly the velocity it drives
        score = np.abs(np.diag(P)) * np.sum(np.abs(blind) ** 2, axis=1)
        if not score.max() > 0:
            score = np.sum(np.abs(part) ** 2, axis=1)
        top = score.max()
        found.append(HiddenMode(complex(lam), tuple(names[i] for i in range(n) if score[i] >= share * top)))
    return found


def _complement(basis, n):
    if basis.shape[1] == 0:
        return np.eye(n)
    U, _, _ = np.linalg.svd(basis, full_matrices=True)
    return U[:, basis.shape[1] :]


def unreachable_modes(A, B, names, discrete=False, only_unstable=True, share=0.2):
    """The modes of A that B cannot (wholly) reach, named by the states of the part it misses.

    The eigenspace of each distinct eigenvalue (the range of its spectral projector)
    is projected on the orthogonal complement of the reachable subspace of the
    balanced model; the states with a share of at least ``share`` of the largest are
    named.

    Parameters
    ----------
    A : ndarray (n, n)
    B : ndarray (n, m)
    names : sequence of str
        State names.
    discrete : bool
        Stability is |z| < 1 rather than Re s < 0.
    only_unstable : bool
        Report only the modes that are not asymptotically stable (what
        stabilisability is about).

    Returns
    -------
    list of HiddenMode
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    Ab, Bb, _ = balance(A, np.asarray(B, dtype=float).reshape(n, -1), np.zeros((0, n)))
    blind = _complement(reachable_basis(Ab, _unit_columns(Bb)), n)
    return _hidden(Ab, blind, names, discrete, only_unstable, share)


def unobservable_modes(A, C, names, discrete=False, only_unstable=True, share=0.2):
    """The modes of A that C cannot (wholly) see, named by the states of the unseen part.

    The dual of :func:`unreachable_modes`: the unobservable subspace is the
    complement of what (A^T, C^T) reaches.
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    Ab, _, Cb = balance(A, np.zeros((n, 0)), np.asarray(C, dtype=float).reshape(-1, n))
    blind = _complement(reachable_basis(Ab.T, _unit_columns(Cb.T)), n)
    return _hidden(Ab, blind, names, discrete, only_unstable, share)


def require_stabilisable(A, B, names, discrete, what, remedy):
    """Raise DesignError if a non-decaying mode of A is out of reach of B.

    ``what`` says what B is ("the inputs", "the process noise"); ``remedy`` what to do.
    """
    bad = unreachable_modes(A, B, names, discrete)
    if bad:
        modes = "; ".join(m.describe(discrete) for m in bad)
        raise DesignError(f"not stabilisable: {what} cannot move {modes}; {remedy}")


def require_detectable(A, C, names, discrete, what, remedy):
    """Raise DesignError if a non-decaying mode of A is invisible to C."""
    bad = unobservable_modes(A, C, names, discrete)
    if bad:
        modes = "; ".join(m.describe(discrete) for m in bad)
        raise DesignError(f"not detectable: {what} do not see {modes}; {remedy}")


def require_stable(poles, discrete, what):
    """Raise DesignError if a pole of a result is not strictly stable (never return one silently)."""
    poles = np.asarray(poles, dtype=complex)
    bad = [p for p in poles if unstable(p, discrete, tol=1e-9)]
    if bad:
        worst = max(bad, key=lambda p: abs(p) if discrete else p.real)
        bound = "|z| < 1" if discrete else "Re s < 0"
        raise DesignError(f"{what} has a pole at {worst:.4g}, not strictly stable ({bound})")


def weights_square_root(W):
    """A matrix F with F^T F = W for a positive semi-definite W (eigen-decomposition)."""
    W = 0.5 * (np.asarray(W, dtype=float) + np.asarray(W, dtype=float).T)
    values, vectors = np.linalg.eigh(W)
    if values.size and values.min() < -1e-9 * max(1.0, values.max()):
        raise DesignError(
            f"a weight or covariance matrix is not positive semi-definite (eigenvalue {values.min():.3g})"
        )
    keep = values > 1e-14 * max(1.0, values.max() if values.size else 1.0)
    return np.sqrt(values[keep])[:, None] * vectors[:, keep].T


def require_positive_definite(W, what):
    """Raise DesignError unless W is symmetric positive definite."""
    W = np.asarray(W, dtype=float)
    values = np.linalg.eigvalsh(0.5 * (W + W.T))
    if values.size and not values.min() > 0 or not np.all(np.isfinite(W)):
        raise DesignError(
            f"{what} must be positive definite (smallest eigenvalue {values.min() if values.size else math.nan:.3g})"
        )
