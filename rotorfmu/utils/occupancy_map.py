"""``rotorpy.utils.occupancy_map``: a voxel grid of a :class:`~rotorfmu.world.World`, its blocks grown by a margin."""

import numpy as np

from ..world import World


class OccupancyMap:
    """Voxels of ``resolution`` over the world's bounds; a voxel is occupied when it comes within ``margin`` of a block.

    Parameters
    ----------
    world : World
        Its bounds set the grid, its blocks the occupied voxels (a RotorPy ``World`` is
        taken as its JSON data).
    resolution : array_like, shape (3,)
        Voxel edge lengths, m.
    margin : float
        m: a voxel whose box-to-block distance is at most this is occupied.

    Attributes
    ----------
    map : ndarray of bool, shape (nx, ny, nz)
        True where occupied.
    origin : ndarray, shape (3,)
        The most negative corner of the grid, m.
    """

    def __init__(self, world=None, resolution=(0.1, 0.1, 0.1), margin=0.2):
        if world is None:
            world = World.empty((0, 2, 0, 2, 0, 2))
        if not isinstance(world, World):
            world = World(world.world)
        self.world = world
        self.resolution = np.array(resolution, dtype=float).reshape(3)
        self.margin = float(margin)
        bounds = np.asarray(world.bounds, dtype=float)
        self.origin = bounds[0::2].copy()
        shape = np.ceil(np.abs(bounds[1::2] - bounds[0::2]) / self.resolution).astype(int)
        self.map = np.zeros(shape, dtype=bool)
        axes = [self.origin[k] + self.resolution[k] * np.arange(shape[k]) for k in range(3)]
        for block in world.block_extents:
            gap = []
            for k in range(3):
                low, high = axes[k], axes[k] + self.resolution[k]
                gap.append(np.maximum(0.0, np.maximum(block[2 * k] - high, low - block[2 * k + 1])))
            distance = np.sqrt(gap[0][:, None, None] ** 2 + gap[1][None, :, None] ** 2 + gap[2][None, None, :] ** 2)
            self.map |= distance <= self.margin

    def index_range(self, bounds, outer_bound=True):
        """The closed index range of the voxels that meet the box ``bounds``.

        Parameters
        ----------
        bounds : array_like, shape (6,)
            (xmin, xmax, ymin, ymax, zmin, zmax), m.
        outer_bound : bool
            True: every voxel the box may touch (a box corner on a voxel face includes
            the voxel below it); False: only voxels it surely overlaps. Either way the
            resolution is nudged by one ulp so that a resolution such as 0.1, not exact in
            binary, cannot lose a voxel (RotorPy's ``_metric_block_to_index_range``).

        Returns
        -------
        low, high : ndarray of int, shape (3,)
            First and last index per axis, clipped to the grid.
        """
        sign = 1.0 if outer_bound else -1.0
        bounds = np.asarray(bounds, dtype=float)
        low_fraction = (bounds[0::2] - self.origin) / np.nextafter(self.resolution, sign * np.inf)
        low = np.floor(low_fraction).astype(int)
        low[low == low_fraction] -= 1
        high = np.floor((bounds[1::2] - self.origin) / np.nextafter(self.resolution, -sign * np.inf)).astype(int)
        return np.maximum(low, 0), np.minimum(high, np.asarray(self.map.shape) - 1)

    def get_local_2d_occupancy_map(self, position, region_size=(10, 10)):
        """The horizontal slice of the map around ``position``, RotorPy's.

        Parameters
        ----------
        position : array_like, shape (3,)
            m, world.
        region_size : (float, float)
            Half-widths of the region in x and y, m; the region is clipped to the world's bounds.

        Returns
        -------
        (xmin, xmax), (ymin, ymax), local_map
            The region, m, and the voxels (bool, (nx, ny)) it meets in the layer holding
            ``position``; ``local_map`` is also kept as the attribute of that name.
        """
        position = np.asarray(position, dtype=float)
        half = np.asarray(region_size, dtype=float)
        bounds = self.world.bounds
        xmin, xmax = max(position[0] - half[0], bounds[0]), min(position[0] + half[0], bounds[1])
        ymin, ymax = max(position[1] - half[1], bounds[2]), min(position[1] + half[1], bounds[3])
        low, high = self.index_range([xmin, xmax, ymin, ymax, position[2], position[2]], outer_bound=True)
        layer = self.metric_to_index(position)[2]
        self.local_map = self.map[low[0] : high[0] + 1, low[1] : high[1] + 1, layer]
        return (xmin, xmax), (ymin, ymax), self.local_map

    def index_to_metric_negative_corner(self, index):
        """The most negative corner of voxel ``index``, m."""
        return np.asarray(index) * self.resolution + self.origin

    def index_to_metric_center(self, index):
        """The centre of voxel ``index``, m."""
        return self.index_to_metric_negative_corner(index) + self.resolution / 2.0

    def metric_to_index(self, metric):
        """The index of the voxel holding the point ``metric`` (the lower one on a boundary)."""
        return np.floor((np.asarray(metric, dtype=float) - self.origin) / self.resolution).astype(int)

    def is_valid_index(self, voxel_index):
        """True if ``voxel_index`` lies inside the grid."""
        index = np.asarray(voxel_index)
        return bool(np.all(index >= 0) and np.all(index < self.map.shape))

    def is_valid_metric(self, metric):
        """True if the point ``metric`` lies strictly inside the world's bounds."""
        bounds = self.world.bounds
        metric = np.asarray(metric, dtype=float)
        return bool(np.all(metric > bounds[0::2]) and np.all(metric < bounds[1::2]))

    def is_occupied_index(self, voxel_index):
        """True if the voxel is occupied or outside the grid."""
        return (not self.is_valid_index(voxel_index)) or bool(self.map[tuple(np.asarray(voxel_index))])

    def is_occupied_metric(self, voxel_metric):
        """True if the point lies in an occupied voxel or outside the grid."""
        return self.is_occupied_index(self.metric_to_index(voxel_metric))

    def draw(self, ax, color="tab:gray", alpha=0.3):
        """Draw the occupied voxels on a matplotlib 3-D axes."""
        filled = self.map
        edges = [self.origin[k] + self.resolution[k] * np.arange(filled.shape[k] + 1) for k in range(3)]
        x, y, z = np.meshgrid(*edges, indexing="ij")
        return ax.voxels(x, y, z, filled, facecolors=color, alpha=alpha)


__all__ = ["OccupancyMap"]
