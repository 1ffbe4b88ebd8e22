"""Rotor layouts shared by the parameter sets."""

import math

import numpy as np

SQRT_HALF = 0.70710678118  # the digits RotorPy's parameter files use


def quad_x(arm):
    """RotorPy's quad-X layout: r1 front-left ... r4 back-left, directions [1, -1, 1, -1]."""
    return {
        "r1": arm * np.array([SQRT_HALF, SQRT_HALF, 0]),
        "r2": arm * np.array([SQRT_HALF, -SQRT_HALF, 0]),
        "r3": arm * np.array([-SQRT_HALF, -SQRT_HALF, 0]),
        "r4": arm * np.array([-SQRT_HALF, SQRT_HALF, 0]),
    }


def quad_x_frame(arm):
    """A symmetric quad-X frame's entries of a parameter set, in RotorPy's key order: no products of inertia,
    four rotors in the :func:`quad_x` layout at ``arm`` (m), directions [1, -1, 1, -1], the IMU at the centre
    of mass (``rI``)."""
    return {
        "Ixy": 0.0,
        "Iyz": 0.0,
        "Ixz": 0.0,
        "num_rotors": 4,
        "rotor_pos": quad_x(arm),
        "rotor_directions": np.array([1, -1, 1, -1]),
        "rI": np.array([0, 0, 0]),
    }


def ring(arm, n, first_angle):
    """n rotors evenly spaced on a circle of radius ``arm``, counter-clockwise from ``first_angle`` (rad)."""
    return {
        f"r{i + 1}": arm
        * np.array([math.cos(first_angle + 2 * math.pi * i / n), math.sin(first_angle + 2 * math.pi * i / n), 0.0])
        for i in range(n)
    }
