"""Symbols of the vehicle block shared by the controller FMUs (``fmu_runtime.vehicle``)."""

import casadi as ca


def inertia(V):
    """The inertia tensor of the symbols, as nested tuples (``fmu_runtime.vehicle.inertia``)."""
    Ixx, Iyy, Izz, Ixy, Ixz, Iyz = (V(k) for k in ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz"))
    return ((Ixx, Ixy, Ixz), (Ixy, Iyy, Iyz), (Ixz, Iyz, Izz))


def allocation(V, n):
    """``models.allocation.TM_to_f`` of the first n rotors on symbols (n x 4 nested tuples).

    B = f_to_TM has rows 1, r_iy, -r_ix and (k_m / k_eta) d_i; its inverse (four
    rotors), right inverse B^T (B B^T)^-1 (more) or left inverse (B^T B)^-1 B^T (fewer)
    is casadi's, not the equations' pivoted elimination: the two agree to rounding.
    """
    positions, directions = V("rotor_pos"), V("rotor_directions")
    k = V("k_m") / V("k_eta")
    B = ca.SX(4, n)
    for i in range(n):
        B[0, i] = 1.0
        B[1, i] = positions[3 * i + 1]
        B[2, i] = -positions[3 * i]
        B[3, i] = k * directions[i]
    if n == 4:
        A = ca.inv(B)
    elif n > 4:
        A = ca.mtimes(B.T, ca.inv(ca.mtimes(B, B.T)))
    else:
        A = ca.mtimes(ca.inv(ca.mtimes(B.T, B)), B.T)
    return tuple(tuple(A[i, j] for j in range(4)) for i in range(n))
