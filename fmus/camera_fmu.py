"""Camera FMU: RotorPy's pinhole camera, world features to pixels, depths and visibility (rotorfmu_models.camera).

The features (at most 256) and the blocks that may hide them (at most 64) are parameters;
the outputs follow the vehicle's pose at every communication point. Unused feature slots
read 0 and are never visible.
"""

from rotorfmu_fmu_runtime import INPUT, OUTPUT, PARAMETER, TableSlave, boolean, integer, matrix, real, vector
from rotorfmu_models import checks
from rotorfmu_models.camera import observe

MAX_FEATURES = 256
MAX_BLOCKS = 64


class Camera(TableSlave):
    """Pinhole camera with OpenCV distortion and block occlusion."""

    description = "Pinhole camera: world features to pixels, depth and visibility (RotorPy's PinholeCamera)"

    VARIABLES = [
        real("fx", PARAMETER, "focal length along u", "1", start=500.0, above=0.0),
        real("fy", PARAMETER, "focal length along v", "1", start=500.0, above=0.0),
        real("cx", PARAMETER, "principal point u", "1", start=320.0),
        real("cy", PARAMETER, "principal point v", "1", start=240.0),
        integer("width", PARAMETER, "image width, pixels", start=640, min=1),
        integer("height", PARAMETER, "image height, pixels", start=480, min=1),
        *vector(real, "dist_coeffs", 5, PARAMETER, "distortion (k1, k2, p1, p2, k3)", "1", start=0.0),
        *vector(real, "p_BC", 3, PARAMETER, "camera position, body frame", "m", start=0.0),
        *vector(
            real, "q_BC", 4, PARAMETER, "rotation body to camera (qx, qy, qz, qw)", "1", start=[0.0, 0.0, 0.0, 1.0]
        ),
        real("near_plane", PARAMETER, "nearest depth seen", "m", start=0.05, min=0.0),
        integer("num_features", PARAMETER, "features in use", start=0, min=0, max=MAX_FEATURES),
        *matrix(real, "features", MAX_FEATURES, 3, PARAMETER, "feature position, world", "m", start=0.0),
        integer("num_blocks", PARAMETER, "occluding blocks in use", start=0, min=0, max=MAX_BLOCKS),
        *matrix(
            real,
            "block_extents",
            MAX_BLOCKS,
            6,
            PARAMETER,
            "block (xmin, xmax, ymin, ymax, zmin, zmax)",
            "m",
            start=0.0,
        ),
        *vector(real, "x", 3, INPUT, "position, world", "m"),
        *vector(
            real, "q", 4, INPUT, "attitude quaternion (qx, qy, qz, qw), body to world", "1", start=[0.0, 0.0, 0.0, 1.0]
        ),
        *matrix(real, "projected", MAX_FEATURES, 2, OUTPUT, "feature pixel (u, v)", "1", depends=("x", "q")),
        *vector(real, "depth", MAX_FEATURES, OUTPUT, "feature depth along the optical axis", "m", depends=("x", "q")),
        *vector(boolean, "visible", MAX_FEATURES, OUTPUT, "feature in the image and not hidden", depends=("x", "q")),
    ]

    def check_parameters(self):
        v = self.value
        if abs(sum(c * c for c in v("q_BC")) - 1.0) > 1e-6:
            raise checks.ParameterError(f"q_BC = {v('q_BC')} violates |q_BC| = 1")
        for k in range(v("num_blocks")):
            e = v("block_extents")[6 * k : 6 * k + 6]
            if any(e[2 * i + 1] < e[2 * i] for i in range(3)):
                raise checks.ParameterError(f"block_extents[{k + 1},:] = {e} has a maximum below its minimum")

    def prepare(self):
        v = self.value
        n, flat = v("num_features"), v("features")
        self.features = [flat[3 * k : 3 * k + 3] for k in range(n)]
        blocks = v("block_extents")
        self.blocks = [blocks[6 * k : 6 * k + 6] for k in range(v("num_blocks"))]
        self.intrinsics = (v("fx"), v("fy"), v("cx"), v("cy"), v("width"), v("height"), v("dist_coeffs"))
        self.pad = MAX_FEATURES - n

    def step(self, t, h):
        pass

    def update_outputs(self):
        v = self.value
        if not self.features:
            return
        pixels, depth, visible = observe(
            v("x"), v("q"), self.features, self.blocks, self.intrinsics, v("p_BC"), v("q_BC"), v("near_plane")
        )
        values, s = self.values, self.slots
        values[s["projected"]] = [float(c) for c in pixels.ravel()] + [0.0] * (2 * self.pad)
        values[s["depth"]] = [float(d) for d in depth] + [0.0] * self.pad
        values[s["visible"]] = [bool(b) for b in visible] + [False] * self.pad
