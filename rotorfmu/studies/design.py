"""The points of a sweep: a full grid or a Latin hypercube over parameter ranges."""

import itertools
import math

import numpy as np

from ..errors import UserError
from ..parsing import integer, real


def parse_range(text, option="--vary", samples=False):
    """``"COMPONENT.VARIABLE=START:STOP:N"`` (``START:STOP`` with ``samples``) as ``(name, (start, stop[, n]))``.

    Raises
    ------
    UserError
        Naming the item and what is wrong with it.
    """
    name, eq, spec = text.partition("=")
    name = name.strip()
    where = f"{option} {text!r}"
    if not eq or "." not in name or not name.split(".", 1)[1]:
        raise UserError(f"{where}: expected COMPONENT.VARIABLE=START:STOP:N")
    parts = spec.split(":")
    if len(parts) not in (2, 3):
        raise UserError(f"{where}: expected START:STOP:N after '='")
    try:
        start, stop = real(parts[0]), real(parts[1])
    except ValueError:
        raise UserError(f"{where}: START and STOP must be numbers") from None
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise UserError(f"{where}: START and STOP must be finite")
    if len(parts) == 2:
        if not samples:
            raise UserError(f"{where}: the grid needs the number of values N (START:STOP:N), or give --samples M")
        return name, (start, stop)
    if samples:
        raise UserError(f"{where}: with --samples the points are a Latin hypercube over START:STOP; drop ':N'")
    try:
        n = integer(parts[2])
    except ValueError:
        raise UserError(f"{where}: N {parts[2]!r} is not an integer") from None
    if n < 1:
        raise UserError(f"{where}: N = {n} must be at least 1")
    return name, (start, stop, n)


def grid(ranges):
    """Every combination of ``numpy.linspace(start, stop, n)`` per variable (the first varies slowest).

    Parameters
    ----------
    ranges : dict
        ``{name: (start, stop, n)}``.

    Returns
    -------
    list of dict
        ``[{name: value, ...}, ...]``.
    """
    names = list(ranges)
    axes = []
    for name in names:
        start, stop, n = ranges[name]
        axes.append([float(v) for v in np.linspace(start, stop, int(n))])
    return [dict(zip(names, point)) for point in itertools.product(*axes)]


def latin_hypercube(ranges, samples, seed=0):
    """``samples`` points of a scipy Latin hypercube (seeded) scaled to ``{name: (start, stop)}``."""
    from scipy.stats import qmc

    names = list(ranges)
    unit = qmc.LatinHypercube(d=len(names), seed=seed).random(int(samples))
    low = np.array([ranges[n][0] for n in names], dtype=float)
    high = np.array([ranges[n][1] for n in names], dtype=float)
    points = low + unit * (high - low)
    return [{n: float(v) for n, v in zip(names, row)} for row in points]
