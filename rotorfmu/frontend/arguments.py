"""Coercion of the front end's arguments: one UserError naming the argument on bad input."""

import math

import numpy as np

from ..errors import UserError
from ..parsing import real


def number(value, name, *, positive=False, nonnegative=False):
    """``value`` as a finite float.

    Raises
    ------
    UserError
        Naming ``name`` if the value is not a finite number or breaks the sign bound.
    """
    try:
        if isinstance(value, (bool, np.bool_)) or np.ndim(value) != 0:
            raise TypeError
        x = real(value)
    except (TypeError, ValueError):
        raise UserError(f"{name} = {value!r} is not a number") from None
    if not math.isfinite(x):
        raise UserError(f"{name} = {value!r} violates {name} finite")
    if positive and not x > 0:
        raise UserError(f"{name} = {value!r} violates {name} > 0")
    if nonnegative and not x >= 0:
        raise UserError(f"{name} = {value!r} violates {name} >= 0")
    return x


def integer(value, name, *, low=None, high=None):
    """``value`` as an int (integral floats accepted), optionally within [low, high]."""
    x = number(value, name)
    if not x.is_integer():
        raise UserError(f"{name} = {value!r} is not an integer")
    n = int(x)
    if (low is not None and n < low) or (high is not None and n > high):
        raise UserError(f"{name} = {value!r} violates {low} <= {name} <= {high}")
    return n


def vector(value, n, name, *, nonnegative=False):
    """``value`` (a scalar broadcast, or a sequence of ``n``) as a tuple of ``n`` finite floats."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise UserError(f"{name} = {value!r} is not a vector of {n} numbers") from None
    if array.ndim == 0:
        array = np.full(n, float(array))
    array = array.reshape(-1) if array.size == n else array
    if array.shape != (n,):
        raise UserError(f"{name} has shape {np.shape(value)}, expected ({n},)")
    if not np.all(np.isfinite(array)):
        raise UserError(f"{name} = {array.tolist()} violates {name} finite")
    if nonnegative and np.any(array < 0):
        raise UserError(f"{name} = {array.tolist()} violates {name} >= 0")
    return tuple(float(c) for c in array)


def matrix(value, rows, cols, name):
    """``value`` as a rows x cols tuple of tuples of finite floats."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise UserError(f"{name} is not a {rows}x{cols} matrix of numbers") from None
    if array.shape != (rows, cols):
        raise UserError(f"{name} has shape {array.shape}, expected ({rows}, {cols})")
    if not np.all(np.isfinite(array)):
        raise UserError(f"{name} violates {name} finite")
    return tuple(tuple(float(c) for c in row) for row in array)


def flag(value, name):
    """``value`` as a bool (bools, numpy bools and 0/1 accepted)."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)) and value in (0, 1):
        return bool(value)
    raise UserError(f"{name} = {value!r} is not a Boolean (True or False)")


def choice(value, options, name):
    """``value`` if it is one of ``options``."""
    if not isinstance(value, str) or value not in options:
        raise UserError(f"{name} = {value!r} is not one of {', '.join(options)}")
    return value


def indexed(prefix, values):
    """``{"prefix[1]": v1, ...}`` for a vector."""
    return {f"{prefix}[{i}]": v for i, v in enumerate(values, start=1)}


def indexed_matrix(prefix, rows):
    """``{"prefix[i,j]": m_ij}`` for a matrix (1-based)."""
    return {f"{prefix}[{i},{j}]": v for i, row in enumerate(rows, start=1) for j, v in enumerate(row, start=1)}
