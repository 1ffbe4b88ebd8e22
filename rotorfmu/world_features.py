"""Visual features of a world: points on its blocks' faces, with colours (RotorPy 3.0.0's camera targets).

A world's ``features`` section either embeds them (``{"points": (N, 3), "colors": (N, 3)}``,
grey 0.6 without colours) or asks for a generator by ``mode``. rotorfmu has RotorPy's
``regular`` mode: on each face of each block (the faces x-min, x-max, y-min, y-max, z-min,
z-max in turn) the grid of the face's two coordinates

    u = u1, u1 + s, ...  while u < u2 + s/2   (numpy's ``arange(u1, u2 + s/2, s)``; the same in v)

over v-major rows, a face with fewer than two ticks in either direction left bare. Each
point takes its block's colour plus Gaussian jitter of standard deviation
``descriptor_noise``, clipped to [0, 1], drawn from ``numpy.random.default_rng(seed)`` face
after face, so a seed gives RotorPy's colours. (RotorPy's random and edge modes and
descriptor vectors are not available.)
"""

import numpy as np

from .errors import UserError

GREY = 0.6
FACES = ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")


def block_color(block):
    """The RGB colour of a block dict (grey 0.6 without one; matplotlib names allowed)."""
    color = block.get("color", [GREY] * 3)
    if isinstance(color, str):
        from matplotlib.colors import to_rgb

        color = to_rgb(color)
    return np.asarray(color, dtype=float)[:3]


def face_points(extents, face, spacing):
    """The grid points (n, 3) on one face of the box ``extents`` (xmin, xmax, ...); (0, 3) if too small."""
    e = np.asarray(extents, dtype=float)
    axis = FACES.index(face) // 2
    fixed = e[FACES.index(face)]
    u_axis, v_axis = [k for k in range(3) if k != axis]
    u = np.arange(e[2 * u_axis], e[2 * u_axis + 1] + spacing / 2, spacing)
    v = np.arange(e[2 * v_axis], e[2 * v_axis + 1] + spacing / 2, spacing)
    if len(u) < 2 or len(v) < 2:
        return np.zeros((0, 3))
    uu, vv = np.meshgrid(u, v)
    points = np.empty((uu.size, 3))
    points[:, axis], points[:, u_axis], points[:, v_axis] = fixed, uu.ravel(), vv.ravel()
    return points


def regular_features(blocks, spacing, descriptor_noise=0.0, seed=None):
    """RotorPy's ``regular`` features of a list of block dicts.

    Parameters
    ----------
    blocks : list of dict
        The world's blocks (``extents``, optional ``color``).
    spacing : float
        Grid spacing, m.
    descriptor_noise : float
        Standard deviation of the colour jitter.
    seed : int, optional
        Seed of the jitter's generator (None: fresh randomness).

    Returns
    -------
    points : ndarray, shape (N, 3)
    colors : ndarray, shape (N, 3)
    metadata : list of dict
        ``{"block_idx": i, "surface": face}`` per point.
    """
    if not spacing > 0:
        raise UserError(f"world features: feature_spacing = {spacing!r} violates feature_spacing > 0")
    rng = np.random.default_rng(seed)
    points, colors, metadata = [], [], []
    for index, block in enumerate(blocks):
        for face in FACES:
            grid = face_points(block["extents"], face, spacing)
            if not len(grid):
                continue
            jitter = rng.normal(0.0, descriptor_noise, size=grid.shape)
            points.append(grid)
            colors.append(np.clip(block_color(block) + jitter, 0.0, 1.0))
            metadata += [{"block_idx": index, "surface": face}] * len(grid)
    if not points:
        return np.zeros((0, 3)), np.zeros((0, 3)), []
    return np.vstack(points), np.vstack(colors), metadata


def features_from_config(blocks, config):
    """``(points, colors, metadata)`` of a world's ``features`` section (embedded ``points`` or ``mode='regular'``)."""
    if config.get("points") is not None:
        points = np.asarray(config["points"], dtype=float).reshape(-1, 3)
        colors = config.get("colors")
        colors = np.full(points.shape, GREY) if colors is None else np.asarray(colors, dtype=float).reshape(-1, 3)
        if len(colors) != len(points):
            raise UserError(f"world features: {len(colors)} colours for {len(points)} points")
        indices = config.get("blocks")
        indices = [-1] * len(points) if indices is None else np.ravel(indices).astype(int).tolist()
        return points, colors, [{"block_idx": i} for i in indices]
    mode = config.get("mode", "regular")
    if mode != "regular":
        raise UserError(f"world features: mode {mode!r}; rotorfmu generates 'regular' features (or embed 'points')")
    return regular_features(
        blocks,
        float(config.get("feature_spacing", 0.2)),
        float(config.get("descriptor_noise", 0.0) or 0.0),
        config.get("seed"),
    )


__all__ = ["FACES", "block_color", "face_points", "features_from_config", "regular_features"]
