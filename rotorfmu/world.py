"""RotorPy's world: bounds and axis-aligned cuboid blocks, in its JSON format.

::

    {"bounds": {"extents": [xmin, xmax, ymin, ymax, zmin, zmax]},
     "blocks": [{"extents": [xmin, xmax, ymin, ymax, zmin, zmax], "color": [r, g, b]}, ...]}

A point collides when it lies within ``margin`` of a block (distance to the clamped
point) or outside the bounds. :meth:`World.path_collisions` samples a polyline every
millimetre, as RotorPy does; the simulation checks the segment flown in each step.
"""

import json
from pathlib import Path

import numpy as np

from .errors import UserError

PATH_RESOLUTION = 0.001  # m, RotorPy's


def _extents(value, where):
    try:
        e = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise UserError(f"{where}: extents {value!r} are not numbers") from None
    if e.shape != (6,) or not np.all(np.isfinite(e)):
        raise UserError(
            f"{where}: extents must be 6 finite numbers [xmin, xmax, ymin, ymax, zmin, zmax], got {value!r}"
        )
    if np.any(e[1::2] < e[0::2]):
        raise UserError(f"{where}: extents {e.tolist()} have a maximum below its minimum")
    return e


def interp_path(path, res=PATH_RESOLUTION):
    """Points every ``res`` m along the polyline ``path`` (n, 3); a single point as (1, 3)."""
    path = np.asarray(path, dtype=float).reshape(-1, 3)
    if len(path) == 1:
        return path
    cumulative = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))))
    if cumulative[-1] <= 0:
        return path[:1]
    s = np.append(np.arange(0.0, cumulative[-1], res), cumulative[-1])
    return np.column_stack([np.interp(s, cumulative, path[:, k]) for k in range(3)])


def _faces(extents):
    """The six faces (6, 4, 3) of the box (xmin, xmax, ymin, ymax, zmin, zmax)."""
    x0, x1, y0, y1, z0, z1 = extents
    c = np.array([[x, y, z] for z in (z0, z1) for (x, y) in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))])
    return [c[[0, 1, 2, 3]], c[[4, 5, 6, 7]], c[[0, 1, 5, 4]], c[[2, 3, 7, 6]], c[[1, 2, 6, 5]], c[[0, 3, 7, 4]]]


class World:
    """Bounds and blocks.

    Parameters
    ----------
    world_data : dict
        ``{"bounds": {"extents": [...]}, "blocks": [{"extents": [...], "color": ...}, ...]}``,
        optionally ``"features"``: visual features for a camera
        (:mod:`rotorfmu.world_features`: embedded ``points`` or ``mode='regular'``).
    add_features : bool
        Generate features on the blocks' faces (RotorPy's ``regular`` mode) when the
        data has no ``features`` section.
    feature_mode, feature_spacing
        RotorPy's: ``'regular'`` only, grid spacing (m).
    seed : int, optional
        Seed of the features' colour jitter.
    descriptor_noise : float
        Standard deviation of that jitter (RotorPy's default 0.05).
    **ignored
        RotorPy's other feature options (random and edge modes), accepted.

    Raises
    ------
    UserError
        For missing or malformed bounds or blocks.
    """

    def __init__(
        self,
        world_data,
        add_features=False,
        feature_mode="regular",
        feature_spacing=0.2,
        seed=None,
        descriptor_noise=0.05,
        **ignored,
    ):
        if not isinstance(world_data, dict) or "bounds" not in world_data:
            raise UserError("world: expected a dict with 'bounds' (and optionally 'blocks')")
        bounds = world_data["bounds"]
        if not isinstance(bounds, dict) or "extents" not in bounds:
            raise UserError("world: 'bounds' must be {'extents': [xmin, xmax, ymin, ymax, zmin, zmax]}")
        self.world = world_data
        self.bounds = _extents(bounds["extents"], "world bounds")
        blocks = world_data.get("blocks", []) or []
        self.block_extents = np.array(
            [
                _extents(b.get("extents") if isinstance(b, dict) else None, f"world block {i}")
                for i, b in enumerate(blocks)
            ]
        ).reshape(-1, 6)
        self._surface_features = self._feature_colors = None
        self.features_config = world_data.get("features")
        if self.features_config is None and add_features:
            self.features_config = {
                "mode": feature_mode,
                "feature_spacing": feature_spacing,
                "descriptor_noise": descriptor_noise,
                "seed": seed,
            }
        if self.features_config is not None:
            self.generate_surface_features(config=self.features_config)

    def generate_surface_features(
        self, mode=None, spacing=None, seed=None, descriptor_noise=None, config=None, **ignored
    ):
        """Place features on the blocks' faces, RotorPy's ``generate_surface_features``.

        Parameters
        ----------
        mode : {'regular'}, optional
            Placement (the default; RotorPy's other modes are not available).
        spacing : float, optional
            Grid spacing, m (default 0.2).
        seed : int, optional
            Seed of the colour jitter.
        descriptor_noise : float, optional
            Standard deviation of the colour jitter (default 0).
        config : dict, optional
            A ``features`` section instead of the arguments (``mode``, ``feature_spacing``,
            ``descriptor_noise``, ``seed``, or embedded ``points`` and ``colors``).
        **ignored
            RotorPy's options of its other modes.

        Returns
        -------
        features : ndarray, shape (N, 3)
            m, world.
        metadata : list of dict
            ``{"block_idx": i, "surface": face}`` per feature.
        """
        from .world_features import features_from_config

        if config is None:
            config = {"mode": mode or "regular"}
            for key, value in (("feature_spacing", spacing), ("seed", seed), ("descriptor_noise", descriptor_noise)):
                if value is not None:
                    config[key] = value
        blocks = self.world.get("blocks", []) or []
        self._surface_features, self._feature_colors, metadata = features_from_config(blocks, config)
        self.features_config = dict(config)
        return self._surface_features, metadata

    def get_surface_features(self):
        """The (N, 3) visual features, m, or None (RotorPy's)."""
        return self._surface_features

    def get_feature_colors(self):
        """The (N, 3) RGB colours of the features in [0, 1], or None."""
        return self._feature_colors

    def get_feature_descriptors(self):
        """Descriptor vectors: rotorfmu's worlds carry none (None)."""
        return None

    def get_block_bounding_boxes(self):
        """The blocks' extents as a list of (xmin, xmax, ymin, ymax, zmin, zmax) tuples."""
        return [tuple(float(c) for c in e) for e in self.block_extents]

    @classmethod
    def from_rotorpy(cls, world):
        """A rotorfmu World from a RotorPy World object: its data, and its generated features embedded."""
        data = dict(world.world)
        getter = getattr(world, "get_surface_features", None)
        features = getter() if getter is not None else None
        if features is not None and "features" not in data:
            colors = world.get_feature_colors() if hasattr(world, "get_feature_colors") else None
            data["features"] = {
                "points": np.asarray(features).tolist(),
                "colors": None if colors is None else np.asarray(colors).tolist(),
            }
        return cls(data)

    @classmethod
    def from_file(cls, filename):
        """Read a RotorPy world ``.json`` file."""
        path = Path(filename)
        try:
            data = json.loads(path.read_text())
        except FileNotFoundError:
            raise UserError(f"{path}: no such world file") from None
        except json.JSONDecodeError as error:
            raise UserError(f"{path}: not a JSON world file ({error})") from None
        return cls(data)

    def to_file(self, filename):
        """Write the world as RotorPy's JSON."""

        def plain(value):
            if isinstance(value, np.ndarray):
                return value.tolist()
            if isinstance(value, dict):
                return {k: plain(v) for k, v in value.items()}
            if isinstance(value, (list, tuple)):
                return [plain(v) for v in value]
            return value.item() if isinstance(value, np.generic) else value

        Path(filename).write_text(json.dumps(plain(self.world), indent=4))

    @classmethod
    def empty(cls, extents):
        """Bounded empty space, ``extents = (xmin, xmax, ymin, ymax, zmin, zmax)``."""
        return cls({"bounds": {"extents": list(extents)}, "blocks": []})

    @classmethod
    def grid_forest(cls, n_rows, n_cols, width, height, spacing):
        """Square trees on a grid, the bounds fitting them tightly (RotorPy's layout)."""
        x_max = (n_cols - 1) * spacing + width
        y_max = (n_rows - 1) * spacing + width
        blocks = [
            {"extents": [x, x + width, y, y + width, 0, height], "color": [1, 0, 0]}
            for x in spacing * np.arange(n_cols)
            for y in spacing * np.arange(n_rows)
        ]
        return cls({"bounds": {"extents": [0, x_max, 0, y_max, 0, height]}, "blocks": blocks})

    @classmethod
    def random_forest(cls, world_dims, tree_width, tree_height, num_trees):
        """Trees at uniformly random corners in [0, x_max] x [0, y_max] (numpy's global RNG)."""
        xs = np.random.uniform(0, world_dims[0], num_trees)
        ys = np.random.uniform(0, world_dims[1], num_trees)
        blocks = [
            {"extents": list(np.round([x, x + tree_width, y, y + tree_width, 0, tree_height], 2)), "color": [1, 0, 0]}
            for x, y in zip(xs, ys)
        ]
        return cls({"bounds": {"extents": [0, world_dims[0], 0, world_dims[1], 0, world_dims[2]]}, "blocks": blocks})

    @property
    def has_blocks(self):
        """True if the world has at least one block."""
        return len(self.block_extents) > 0

    def closest_points(self, points):
        """The closest block point to each point and its distance (inf without blocks).

        Returns
        -------
        closest : ndarray, shape (n, 3)
        distance : ndarray, shape (n,)
        """
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        if not self.has_blocks:
            return np.full_like(points, np.nan), np.full(len(points), np.inf)
        e = self.block_extents
        clamped = np.clip(points[:, None, :], e[None, :, 0::2], e[None, :, 1::2])
        d = np.linalg.norm(points[:, None, :] - clamped, axis=-1)
        best = np.argmin(d, axis=1)
        rows = np.arange(len(points))
        return clamped[rows, best], d[rows, best]

    def min_dist_boundary(self, points):
        """Signed distance of each point to the nearest wall of the bounds (negative outside)."""
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        return np.minimum(points - self.bounds[0::2], self.bounds[1::2] - points).min(axis=1)

    def collisions(self, points, margin):
        """Boolean mask: within ``margin`` of a block, or outside the bounds."""
        _, d = self.closest_points(points)
        return (d < margin) | (self.min_dist_boundary(points) < 0)

    def path_collisions(self, path, margin):
        """The points, sampled every millimetre along ``path`` (n, 3), that collide."""
        points = interp_path(path)
        return points[self.collisions(points, margin)]

    def draw(self, ax, alpha=None, edgecolor=None, facecolor=None):
        """Draw the bounds and blocks on a matplotlib 3-D axes (RotorPy's ``draw``).

        Parameters
        ----------
        ax : mpl_toolkits.mplot3d.Axes3D
        alpha : float, optional
            The blocks' opacity (default 0.7).
        edgecolor : optional
            The blocks' edge colour (default black).
        facecolor : optional
            One face colour for all blocks (default: each block's ``color``).

        Returns
        -------
        list
            The artists.
        """
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        x0, x1, y0, y1, z0, z1 = self.bounds
        artists = [
            ax.add_collection3d(Poly3DCollection(_faces(self.bounds), alpha=0.01, edgecolor="k", linewidths=0.5))
        ]
        for block, e in zip(self.world.get("blocks", []), self.block_extents):
            color = block.get("color", "tab:red") if facecolor is None else facecolor
            collection = Poly3DCollection(
                _faces(e), alpha=0.7 if alpha is None else alpha, edgecolor=edgecolor or "k", facecolor=color
            )
            artists.append(ax.add_collection3d(collection))
        width = max(x1 - x0, y1 - y0, z1 - z0)
        ax.set_xlim(x0, x0 + width)
        ax.set_ylim(y0, y0 + width)
        ax.set_zlim(z0, z0 + width)
        return artists


__all__ = ["World", "interp_path"]
