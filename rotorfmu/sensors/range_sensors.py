"""``rotorpy.sensors.range_sensors``: RotorPy's ``TwoDRangeSensor``, the RangeSensor FMU in an Environment.

::

    sensor = TwoDRangeSensor(world, sampling_rate=100)
    env = Environment(vehicle, controller, trajectory, world=world, sensors=[sensor])
    env.run(t_final=5)["range_measurements"]["ranges"]      # (N, n_rays), m
    sensor.measurement(state)                                # (n_rays,), outside a simulation

The equations are :mod:`rotorfmu.models.range_sensor` (rays in the horizontal plane
against the blocks' rectangles). RotorPy's Environment has no range sensor; the results
key ``range_measurements`` is rotorfmu's.

Any number of rays and blocks: the stock RangeSensor FMU has room for 121 rays and 64
blocks; a sensor that needs more runs on a RangeSensor FMU built with that capacity
(:func:`rotorfmu.build.sized_name`, once, into the FMU cache's ``sized/`` folder).
"""

import numpy as np

from ..build import sized_name
from ..errors import UserError
from ..frontend.arguments import flag, indexed_matrix, number
from ..models import range_sensor as _model
from ..systems import Sensor

MAX_BLOCKS = 64  # the stock FMU's capacities (fmus/range_sensor_fmu.py); more build a sized FMU
MAX_RAYS = 121


def edges_from_extents_2d(extents):
    """The four edges (ax, ay, bx, by) of the rectangle (xmin, xmax, ymin, ymax), as RotorPy lists them."""
    return [(a[0], a[1], b[0], b[1]) for a, b in _model.rectangle_edges(extents)]


class TwoDRangeSensor:
    """Ranges from the vehicle's centre to the world's blocks in the horizontal plane.

    Parameters
    ----------
    world : World
        Its blocks are the obstacles; a RotorPy World is taken as its data.
    sampling_rate : float
        Hz; the noise is drawn once per sample.
    map_resolution : float
        Voxel size of :attr:`occ_map`, m (RotorPy's; the rays do not use it).
    angular_resolution, angular_fov : float
        Degrees; ceil((fov + res) / res) rays (RotorPy's count: 361 for 1 degree over 360).
    Dmin, Dmax : float
        Range limits, m.
    noise_density : float
        m/sqrt(Hz).
    fixed_heading : bool
        Rays fixed in the world, or turned by the vehicle's heading.

    Attributes
    ----------
    sensor : rotorfmu.systems.Sensor
        Its component: the stock RangeSensor FMU, or one sized for ``N_rays`` rays and
        the world's blocks when they exceed 121 and 64.
    ray_angles : ndarray
        The rays' angles, degrees, before the heading.
    rate_scale : float
        sqrt(sampling_rate / 2).
    """

    def __init__(
        self,
        world,
        sampling_rate,
        map_resolution=1,
        angular_resolution=10,
        angular_fov=360,
        Dmin=0.025,
        Dmax=100,
        noise_density=0.0,
        fixed_heading=True,
    ):
        from ..world import World

        self.world = world if isinstance(world, World) else World(world.world)
        self.sampling_rate = number(sampling_rate, "TwoDRangeSensor sampling_rate", positive=True)
        self.map_resolution = map_resolution
        self.angular_resolution = number(angular_resolution, "TwoDRangeSensor angular_resolution", positive=True)
        self.angular_fov = number(angular_fov, "TwoDRangeSensor angular_fov", nonnegative=True)
        self.Dmin = number(Dmin, "TwoDRangeSensor Dmin", nonnegative=True)
        self.Dmax = number(Dmax, "TwoDRangeSensor Dmax", positive=True)
        if self.Dmax < self.Dmin:
            raise UserError(f"TwoDRangeSensor Dmax = {Dmax!r} violates Dmax >= Dmin = {Dmin!r}")
        self.sensor_variance = number(noise_density, "TwoDRangeSensor noise_density")
        self.fixed_heading = flag(fixed_heading, "TwoDRangeSensor fixed_heading")
        self.rate_scale = np.sqrt(self.sampling_rate / 2)
        self.ray_angles = np.array(_model.ray_angles(self.angular_fov, self.angular_resolution))
        self.N_rays = len(self.ray_angles)
        self.blocks = [tuple(float(c) for c in e[:4]) for e in self.world.block_extents]
        self.world_edges = [edges_from_extents_2d(b) for b in self.blocks]
        self.max_rays, self.max_blocks = max(MAX_RAYS, self.N_rays), max(MAX_BLOCKS, len(self.blocks))
        sizes = {"MAX_RAYS": self.max_rays} if self.max_rays > MAX_RAYS else {}
        if self.max_blocks > MAX_BLOCKS:
            sizes["MAX_BLOCKS"] = self.max_blocks
        self.sensor = Sensor("range_sensor", sized_name("range_sensor", **sizes), "range_measurements")

    @property
    def occ_map(self):
        """RotorPy's occupancy map of the world (``map_resolution`` voxels, no margin), made when first read."""
        if getattr(self, "_occ_map", None) is None:
            from ..utils.occupancy_map import OccupancyMap

            self._occ_map = OccupancyMap(self.world, (self.map_resolution,) * 3, margin=0)
        return self._occ_map

    def fmu_parameters(self):
        """The RangeSensor FMU's parameters, ``{name: value}``."""
        rows = list(self.blocks) + [(0.0, 0.0, 0.0, 0.0)] * (self.max_blocks - len(self.blocks))
        return {
            "sampling_rate": self.sampling_rate,
            "angular_resolution": self.angular_resolution,
            "angular_fov": self.angular_fov,
            "Dmin": self.Dmin,
            "Dmax": self.Dmax,
            "noise_density": self.sensor_variance,
            "fixed_heading": self.fixed_heading,
            "num_blocks": len(self.blocks),
            **indexed_matrix("block_extents", rows),
        }

    def postprocess(self, measurements, result):
        """The recorded outputs as ``{'ranges': (N, N_rays)}`` (the FMU's unused ray slots dropped)."""
        return {"ranges": np.asarray(measurements["ranges"])[:, : self.N_rays]}

    def measurement(self, state, with_noise=True):
        """RotorPy's ``measurement``: the ranges (N_rays,) at ``state`` (``x``, ``q``), m."""
        out = np.array(
            _model.ranges(
                tuple(np.ravel(state["x"])),
                tuple(np.ravel(state["q"])),
                self.blocks,
                self.angular_fov,
                self.angular_resolution,
                self.Dmin,
                self.Dmax,
                self.fixed_heading,
            )
        )
        if with_noise:
            out = out + self.rate_scale * np.random.normal(scale=abs(self.sensor_variance), size=self.N_rays)
        self.ranges = out
        return out


__all__ = ["TwoDRangeSensor", "edges_from_extents_2d"]
