"""Control allocation: rotor thrusts <-> collective thrust and body moments.

All n rotors thrust along body z. Rotor i sits at r_i = (r_ix, r_iy, r_iz) in the body
frame, spins in direction d_i = +1 or -1, and makes a thrust f_i. Its yaw reaction
moment is d_i k_m w_i^2 = d_i (k_m / k_eta) f_i. The collective thrust T and the body
moment M = (Mx, My, Mz) are then linear in f = (f_1, ..., f_n):

    [ T  ]   [    1        1     ...     1    ]   [ f_1 ]
    [ Mx ] = [   r_1y     r_2y   ...    r_ny  ]   [ f_2 ]
    [ My ]   [  -r_1x    -r_2x   ...   -r_nx  ]   [ ... ]
    [ Mz ]   [ k d_1    k d_2    ...   k d_n  ]   [ f_n ]
             `------------- B = f_to_TM ---------'         k = k_m / k_eta

(rows 2 and 3 are (r_i x e3) restricted to x and y: RotorPy's ``f_to_TM``).

The allocation TM_to_f = A maps a wanted (T, M) back to rotor thrusts:

- n = 4: A = B^-1, exactly RotorPy's ``np.linalg.inv(f_to_TM)``.
- n > 4: the minimum-norm solution of B f = (T, M), A = B^T (B B^T)^-1 (the
  Moore-Penrose pseudo-inverse of a full-row-rank B): of all thrust splits that
  produce the wrench, the one with the least sum of f_i^2.
- n < 4: B cannot reach every wrench; A = (B^T B)^-1 B^T gives the least-squares
  wrench (a tricopter of co-planar rotors, for instance, has no independent yaw).

Everything here is pure Python on floats: the matrices are computed once per
parameter set. Applying A (:func:`allocate`) is only ``+`` and ``*``, so it works on casadi
symbols too. Linear systems are solved by Gaussian elimination with partial pivoting
(:func:`.linalg.solve`), so no numpy is needed inside an FMU.
"""

from .linalg import inverse, matmul, transpose


def f_to_TM(rotor_positions, rotor_directions, k_eta, k_m):
    """The 4 x n matrix B with (T, Mx, My, Mz) = B f.

    Parameters
    ----------
    rotor_positions : sequence of n 3-sequences
        Rotor hub positions r_i in the body frame, m.
    rotor_directions : sequence of n numbers
        Spin directions d_i (+1 or -1).
    k_eta : float
        Thrust coefficient, N/(rad/s)^2.
    k_m : float
        Yaw moment coefficient, N m/(rad/s)^2.

    Returns
    -------
    tuple of 4 tuples of n floats
    """
    k = k_m / k_eta
    return (
        tuple(1.0 for _ in rotor_positions),
        tuple(float(r[1]) for r in rotor_positions),
        tuple(-float(r[0]) for r in rotor_positions),
        tuple(k * float(d) for d in rotor_directions),
    )


def TM_to_f(rotor_positions, rotor_directions, k_eta, k_m):
    """The n x 4 allocation matrix A with f = A (T, Mx, My, Mz).

    B^-1 for four rotors, the minimum-norm right inverse B^T (B B^T)^-1 for more,
    the least-squares left inverse (B^T B)^-1 B^T for fewer (see the module text).

    Returns
    -------
    tuple of n tuples of 4 floats

    Raises
    ------
    ZeroDivisionError
        If the rotor layout is degenerate (B rank-deficient).
    """
    B = f_to_TM(rotor_positions, rotor_directions, k_eta, k_m)
    n = len(B[0])
    if n == 4:
        return inverse(B)
    Bt = transpose(B)
    if n > 4:
        return matmul(Bt, inverse(matmul(B, Bt)))
    return matmul(inverse(matmul(Bt, B)), Bt)


def allocate(A, thrust, moment):
    """Rotor thrusts f = A (T, M) for a collective thrust T and a body moment M.

    Works on floats and casadi symbols (only ``+`` and ``*``).
    """
    tm = (thrust, moment[0], moment[1], moment[2])
    return tuple(row[0] * tm[0] + row[1] * tm[1] + row[2] * tm[2] + row[3] * tm[3] for row in A)


def wrench(B, thrusts):
    """(T, (Mx, My, Mz)) = B f for rotor thrusts f."""
    tm = [sum(b * f for b, f in zip(row, thrusts)) for row in B]
    return tm[0], (tm[1], tm[2], tm[3])
