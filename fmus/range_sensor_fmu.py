"""RangeSensor FMU: RotorPy's 2-D range sensor, rays against the world's blocks (rotorfmu_models.range_sensor).

Sampled like the Mocap: the white noise (density N scaled by sqrt(f_s / 2)) is drawn once
per sample from the FMU's own seeded stream; the ranges follow the inputs plus that noise.
Rays beyond ``num_rays`` (ceil((fov + res) / res)) read 0.
"""

from rotorfmu_fmu_runtime import INPUT, OUTPUT, PARAMETER, TableSlave, boolean, integer, matrix, real, vector
from rotorfmu_fmu_runtime.noise import generator, get_state, set_state
from rotorfmu_fmu_runtime.sampling import SampleClock
from rotorfmu_models import checks
from rotorfmu_models.imu import white_noise_sigma
from rotorfmu_models.range_sensor import ranges, ray_count

MAX_BLOCKS = 64
MAX_RAYS = 121


class RangeSensor(TableSlave):
    """Planar ranges from the vehicle's position to the blocks' edges."""

    description = "2-D range sensor: rays in the horizontal plane against the world's blocks (RotorPy's)"

    VARIABLES = [
        real("sampling_rate", PARAMETER, "samples per second", "Hz", start=100.0, above=0.0),
        real(
            "angular_resolution", PARAMETER, "angle between rays, degrees (RotorPy's unit)", "1", start=10.0, above=0.0
        ),
        real("angular_fov", PARAMETER, "field of view about the heading, degrees", "1", start=360.0, min=0.0),
        real("Dmin", PARAMETER, "smallest range reported", "m", start=0.025, min=0.0),
        real("Dmax", PARAMETER, "largest range reported", "m", start=100.0, above=0.0),
        real("noise_density", PARAMETER, "range noise density", "m/sqrt(Hz)", start=0.0),
        boolean("fixed_heading", PARAMETER, "rays fixed in the world (else turned by the heading)", start=True),
        integer("seed", PARAMETER, "seed of the noise generator", start=0),
        integer("num_blocks", PARAMETER, "blocks in use", start=0, min=0, max=MAX_BLOCKS),
        *matrix(real, "block_extents", MAX_BLOCKS, 4, PARAMETER, "block (xmin, xmax, ymin, ymax)", "m", start=0.0),
        *vector(real, "x", 3, INPUT, "position, world", "m"),
        *vector(
            real, "q", 4, INPUT, "attitude quaternion (qx, qy, qz, qw), body to world", "1", start=[0.0, 0.0, 0.0, 1.0]
        ),
        *vector(real, "ranges", MAX_RAYS, OUTPUT, "range along ray i", "m", depends=("x", "q")),
    ]

    def check_parameters(self):
        v = self.value
        checks.finite("noise_density", v("noise_density"))
        if v("Dmax") < v("Dmin"):
            raise checks.ParameterError(f"Dmax = {v('Dmax')!r} violates Dmax >= Dmin = {v('Dmin')!r}")
        n = ray_count(v("angular_fov"), v("angular_resolution"))
        if n > MAX_RAYS:
            raise checks.ParameterError(
                f"angular_fov / angular_resolution gives {n} rays; violates at most {MAX_RAYS} (the FMU's capacity)"
            )
        extents = v("block_extents")
        for k in range(v("num_blocks")):
            x0, x1, y0, y1 = extents[4 * k : 4 * k + 4]
            if x1 < x0 or y1 < y0:
                raise checks.ParameterError(
                    f"block_extents[{k + 1},:] = {[x0, x1, y0, y1]} has a maximum below its minimum"
                )

    def prepare(self):
        v = self.value
        self.n = ray_count(v("angular_fov"), v("angular_resolution"))
        flat = v("block_extents")
        self.blocks = [tuple(flat[4 * k : 4 * k + 4]) for k in range(v("num_blocks"))]
        self.sigma = white_noise_sigma(abs(v("noise_density")), v("sampling_rate"))
        self.rng = generator("RangeSensor", v("seed"))
        self.clock = SampleClock(self.start_time, v("sampling_rate"))

    def _draw(self):
        self.noise = [self.rng.gauss(0.0, 1.0) * self.sigma for _ in range(self.n)] if self.sigma else [0.0] * self.n

    def start(self):
        self.clock.advance(self.clock.start_time)
        self._draw()

    def step(self, t, h):
        if self.clock.advance(t + h) > 0:
            self._draw()

    def update_outputs(self):
        v = self.value
        measured = ranges(
            v("x"),
            v("q"),
            self.blocks,
            v("angular_fov"),
            v("angular_resolution"),
            v("Dmin"),
            v("Dmax"),
            v("fixed_heading"),
        )
        out = [r + e for r, e in zip(measured, self.noise)]
        self.values[self.slots["ranges"]] = out + [0.0] * (MAX_RAYS - self.n)

    def internal_state(self):
        return {
            "rng": get_state(self.rng),
            "taken": self.clock.taken,
            "start_time": self.clock.start_time,
            "noise": list(self.noise),
        }

    def restore_internal_state(self, data):
        set_state(self.rng, data["rng"])
        self.clock.start_time, self.clock.taken = data["start_time"], data["taken"]
        self.noise = list(data["noise"])
