"""Visual features of a world: points on its blocks' faces, with colours (RotorPy 3.0.0's camera targets).

A world's ``features`` section either embeds them (``{"points": (N, 3), "colors": (N, 3)}``,
grey 0.6 without colours) or asks for a generator by ``mode``. rotorfmu has RotorPy's
``regular`` mode: on every face of every block a grid of points ``feature_spacing`` apart,
half a spacing in from the face's edges, each coloured as its block (RotorPy also jitters
the colours and has random and edge modes).
"""

import numpy as np

from .errors import UserError

GREY = 0.6


def _face_grid(low, high, axis, value, spacing):
    """Points on the face of the box [low, high] normal to ``axis`` at ``value``."""
    others = [k for k in range(3) if k != axis]
    ticks = []
    for k in others:
        span = high[k] - low[k]
        n = max(1, int(np.floor(span / spacing + 1e-9)))
        ticks.append(low[k] + (np.arange(n) + 0.5) * span / n)
    a, b = np.meshgrid(*ticks, indexing="ij")
    points = np.empty((a.size, 3))
    points[:, axis] = value
    points[:, others[0]], points[:, others[1]] = a.ravel(), b.ravel()
    return points


def regular_features(blocks, spacing):
    """``(points (N, 3), colors (N, 3))``: a grid ``spacing`` apart on each face of each block dict."""
    if not spacing > 0:
        raise UserError(f"world features: feature_spacing = {spacing!r} violates feature_spacing > 0")
    points, colors = [], []
    for block in blocks:
        e = np.asarray(block["extents"], dtype=float)
        low, high = e[0::2], e[1::2]
        color = np.clip(np.asarray(block.get("color", [GREY] * 3), dtype=float)[:3], 0, 1)
        for axis in range(3):
            for value in (low[axis], high[axis]):
                face = _face_grid(low, high, axis, value, spacing)
                points.append(face)
                colors.append(np.tile(color, (len(face), 1)))
    if not points:
        return np.zeros((0, 3)), np.zeros((0, 3))
    return np.vstack(points), np.vstack(colors)


def features_from_config(blocks, config):
    """``(points, colors)`` from a world's ``features`` section (embedded ``points`` or ``mode='regular'``)."""
    if config.get("points") is not None:
        points = np.asarray(config["points"], dtype=float).reshape(-1, 3)
        colors = config.get("colors")
        colors = np.full(points.shape, GREY) if colors is None else np.asarray(colors, dtype=float).reshape(-1, 3)
        if len(colors) != len(points):
            raise UserError(f"world features: {len(colors)} colours for {len(points)} points")
        return points, colors
    mode = config.get("mode", "regular")
    if mode != "regular":
        raise UserError(f"world features: mode {mode!r}; rotorfmu generates 'regular' features (or embed 'points')")
    return regular_features(blocks, float(config.get("feature_spacing", 0.2)))


__all__ = ["features_from_config", "regular_features"]
