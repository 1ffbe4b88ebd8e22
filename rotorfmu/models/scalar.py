"""Elementary functions for floats and casadi symbols alike.

A float goes to :mod:`math`; anything else (a casadi ``SX`` or ``MX``) goes to casadi,
which is imported only then, so the FMUs never need it. :func:`norm3` also takes numpy
arrays (the drag fit evaluates the body force on columns of samples at once).
"""

import math

_NUMBER = (int, float)


def _casadi():
    import casadi

    return casadi


def sqrt(x):
    """Square root."""
    if isinstance(x, _NUMBER):
        return math.sqrt(x)
    return _casadi().sqrt(x)


def sin(x):
    """Sine."""
    if isinstance(x, _NUMBER):
        return math.sin(x)
    return _casadi().sin(x)


def cos(x):
    """Cosine."""
    if isinstance(x, _NUMBER):
        return math.cos(x)
    return _casadi().cos(x)


def exp(x):
    """Exponential."""
    if isinstance(x, _NUMBER):
        return math.exp(x)
    return _casadi().exp(x)


def atan2(y, x):
    """Four-quadrant arc tangent of y/x."""
    if isinstance(y, _NUMBER) and isinstance(x, _NUMBER):
        return math.atan2(y, x)
    return _casadi().atan2(y, x)


def norm3(a, b, c):
    """Euclidean length of (a, b, c).

    On casadi symbols the length is guarded so that its derivative at the origin is
    0 rather than 0/0: the quadratic drag ``-|v| C v`` then linearises cleanly at
    hover, where the airspeed is exactly zero.
    """
    squared = a * a + b * b + c * c
    if isinstance(squared, _NUMBER):
        return math.sqrt(squared)
    if not _is_symbol(squared):  # numpy (casadi's SX has __array_ufunc__ too): the correctly rounded root per element
        return squared**0.5
    ca = _casadi()
    return ca.if_else(squared > 0, ca.sqrt(squared), 0)


def floor_mod(x, period):
    """``x`` modulo ``period`` > 0 as Python's ``%`` takes it: in [0, period), C's fmod then shifted up."""
    if isinstance(x, _NUMBER):
        return x % period
    ca = _casadi()
    r = ca.fmod(x, period)
    return ca.if_else(r < 0, r + period, r)


def clip(x, lower, upper):
    """``x`` limited to [lower, upper]."""
    if isinstance(x, _NUMBER):
        return lower if x < lower else upper if x > upper else x
    ca = _casadi()
    return ca.fmin(ca.fmax(x, lower), upper)


def real(x):
    """A parameter as a float, or a casadi symbol as it is (a batch's per-vehicle parameters are symbols)."""
    return x if _is_symbol(x) else float(x)


def _is_symbol(x):
    return type(x).__module__.startswith("casadi")


def where(condition, a, b):
    """``a if condition else b``; on a symbolic condition (a casadi ``SX`` or ``MX``) casadi's ``if_else``."""
    if _is_symbol(condition):
        return _casadi().if_else(condition, a, b)
    return a if condition else b


def is_finite(x):
    """True for a finite float; always True for a symbol."""
    if isinstance(x, _NUMBER):
        return math.isfinite(x)
    return True
