"""``rotorpy.sensors.camera``: RotorPy's ``PinholeCamera``, the Camera FMU in an Environment.

::

    world = World.from_file("room.json")            # with a "features" section, or World(data, add_features=True)
    env = Environment(vehicle, controller, trajectory, world=world, camera=PinholeCamera(frame_rate=10))
    frames = env.run(t_final=5)["camera_measurements"]
    frames["projected"]      # (K, N, 2) pixels of all N features, K frames at frame_rate
    frames["visible_mask"]   # (K, N) in the image, in front of the camera and not hidden by a block
    frames["image"]          # (K, H, W, 3) uint8: each visible feature splatted in its colour

The FMU (:mod:`rotorfmu.models.camera`) computes pixels, depths and visibility at every
step; the frames RotorPy's simulate() keeps (the first, then one per 1/frame_rate, or
every step) and the images are made from them after the run. RotorPy's visual-noise
injection (``noise_params``) and descriptor vectors are not available.
"""

import numpy as np

from ..build import sized_name
from ..errors import UserError
from ..frontend.arguments import indexed, indexed_matrix, number
from ..models import camera as _model
from ..systems import Sensor

MAX_FEATURES = 256  # the stock Camera FMU's capacities (fmus/camera_fmu.py); more build a sized FMU
MAX_BLOCKS = 64
DEFAULT_INTRINSICS = {
    "fx": 500.0,
    "fy": 500.0,
    "width": 640,
    "height": 480,
    "cx": 320.0,
    "cy": 240.0,
    "dist_coeffs": np.zeros(5),
}
DEFAULT_EXTRINSICS = {"position": np.zeros(3), "orientation": np.array([0.0, 0.0, 0.0, 1.0])}


class PinholeCamera:
    """RotorPy's pinhole camera (OpenCV model, block occlusion), on the vehicle.

    Parameters
    ----------
    intrinsics : dict, optional
        ``fx, fy, width, height, cx, cy, dist_coeffs`` (k1, k2, p1, p2, k3).
    extrinsics : dict, optional
        ``position`` (3,) in the body frame, ``orientation`` (4,) the body-to-camera
        quaternion (qx, qy, qz, qw).
    near_plane : float
        Nearest depth seen, m.
    frame_rate : float, optional
        Frames kept per second; None: every step.
    splat_radius : int
        Half-width in pixels of a feature's square in the image.
    noise_params : None
        RotorPy's visual noise; must be None.
    feature_output : {'all', 'rgb', 'descriptors'}
        Whether colours are returned ('descriptors': none; rotorfmu's worlds carry no
        descriptor vectors).
    """

    @property
    def sensor(self):
        """The camera's component: the stock Camera FMU, or one sized for the bound world.

        A world with more than 256 features or 64 blocks runs on a Camera FMU built with
        that capacity (:func:`rotorfmu.build.sized_name`).
        """
        sizes = {}
        if self.world is not None:
            _, features, _ = self._scene(self.world)
            blocks = len(self._world(self.world).block_extents)
            if len(features) > MAX_FEATURES:
                sizes["MAX_FEATURES"] = len(features)
            if blocks > MAX_BLOCKS:
                sizes["MAX_BLOCKS"] = blocks
        return Sensor("camera", sized_name("camera", **sizes), "camera_measurements")

    def __init__(
        self,
        intrinsics=None,
        extrinsics=None,
        near_plane=0.05,
        frame_rate=None,
        splat_radius=1,
        noise_params=None,
        feature_output="all",
    ):
        intrinsics = dict(DEFAULT_INTRINSICS if intrinsics is None else intrinsics)
        extrinsics = dict(DEFAULT_EXTRINSICS if extrinsics is None else extrinsics)
        self.intrinsics, self.extrinsics = intrinsics, extrinsics
        self.fx, self.fy = (number(intrinsics[k], f"PinholeCamera {k}", positive=True) for k in ("fx", "fy"))
        self.cx, self.cy = (number(intrinsics[k], f"PinholeCamera {k}") for k in ("cx", "cy"))
        self.width, self.height = (
            int(number(intrinsics[k], f"PinholeCamera {k}", positive=True)) for k in ("width", "height")
        )
        self.dist_coeffs = np.asarray(intrinsics.get("dist_coeffs", np.zeros(5)), dtype=float)
        if self.dist_coeffs.shape != (5,):
            raise UserError(
                f"PinholeCamera intrinsics['dist_coeffs'] has shape {self.dist_coeffs.shape}; expected (5,)"
            )
        self.p_BC = np.asarray(extrinsics["position"], dtype=float)
        q = np.asarray(extrinsics["orientation"], dtype=float)
        if self.p_BC.shape != (3,) or q.shape != (4,) or not np.linalg.norm(q) > 0:
            raise UserError("PinholeCamera extrinsics: 'position' must be (3,) and 'orientation' a (4,) quaternion")
        self.q_BC = q / np.linalg.norm(q)
        self.near_plane = number(near_plane, "PinholeCamera near_plane", nonnegative=True)
        if frame_rate is not None:
            number(frame_rate, "PinholeCamera frame_rate", positive=True)
        self.frame_rate = frame_rate
        self.splat_radius = int(number(splat_radius, "PinholeCamera splat_radius", nonnegative=True))
        if noise_params is not None:
            raise UserError("PinholeCamera noise_params: rotorfmu's camera has no visual noise; pass None")
        if feature_output not in ("all", "rgb", "descriptors"):
            raise UserError(
                f"PinholeCamera feature_output = {feature_output!r}; expected 'all', 'rgb' or 'descriptors'"
            )
        self.feature_output = feature_output
        self.world = None

    # ------------------------------------------------------------------ in an Environment
    def bind_world(self, world):
        """The world whose features and blocks the camera sees (the Environment's)."""
        self.world = world

    @staticmethod
    def _world(world):
        from ..world import World

        if world is None:
            raise UserError("PinholeCamera: the Environment needs a world= with visual features")
        return world if isinstance(world, World) else World.from_rotorpy(world)

    def _scene(self, world):
        """(world, features (N, 3), colours (N, 3)) of a rotorfmu or RotorPy world."""
        world = self._world(world)
        features = world.get_surface_features()
        features = np.zeros((0, 3)) if features is None else np.asarray(features, dtype=float).reshape(-1, 3)
        colors = world.get_feature_colors()
        colors = np.full(features.shape, 0.6) if colors is None else np.clip(np.asarray(colors, float), 0, 1)
        return world, features, colors

    def fmu_parameters(self):
        """The Camera FMU's parameters, ``{name: value}`` (the bound world's features and blocks)."""
        world, features, _ = self._scene(self.world)
        blocks = [tuple(e) for e in world.block_extents]
        capacity, block_capacity = max(MAX_FEATURES, len(features)), max(MAX_BLOCKS, len(blocks))
        return {
            "fx": self.fx,
            "fy": self.fy,
            "cx": self.cx,
            "cy": self.cy,
            "width": self.width,
            "height": self.height,
            **indexed("dist_coeffs", self.dist_coeffs),
            **indexed("p_BC", self.p_BC),
            **indexed("q_BC", self.q_BC),
            "near_plane": self.near_plane,
            "num_features": len(features),
            **indexed_matrix("features", [tuple(f) for f in features] + [(0.0,) * 3] * (capacity - len(features))),
            "num_blocks": len(blocks),
            **indexed_matrix("block_extents", blocks + [(0.0,) * 6] * (block_capacity - len(blocks))),
        }

    def frame_indices(self, time):
        """The samples RotorPy's simulate() captures: the first, then each at or past the next frame time."""
        if self.frame_rate is None:
            return np.arange(len(time))
        period, next_time, kept = 1.0 / self.frame_rate, -np.inf, []
        for k, t in enumerate(time):
            if t >= next_time - 1e-9:
                kept.append(k)
                next_time = t + period
        return np.array(kept, dtype=int)

    def postprocess(self, measurements, result):
        """RotorPy's ``camera_measurements`` from the recorded outputs (frames at ``frame_rate``)."""
        _, features, colors = self._scene(self.world)
        n = len(features)
        frames = self.frame_indices(result["time"])
        projected = np.asarray(measurements["projected"])[frames, : 2 * n].reshape(len(frames), n, 2)
        depth = np.asarray(measurements["depth"]).reshape(len(result["time"]), -1)[frames, :n]
        visible = np.asarray(measurements["visible"]).reshape(len(result["time"]), -1)[frames, :n] > 0.5
        return self._pack(result["time"][frames], projected, depth, visible, features, colors)

    def _pack(self, times, projected, depth, visible, features, colors):
        with_colors = self.feature_output in ("all", "rgb")
        images = (
            np.stack([self.splat(p, m, colors) for p, m in zip(projected, visible)])
            if len(times)
            else np.zeros((0, self.height, self.width, 3), dtype=np.uint8)
        )
        return {
            "time": np.asarray(times, dtype=float),
            "image": images,
            "visible_mask": visible,
            "projected": projected,
            "depth": depth,
            "colors": np.broadcast_to(colors, (len(times),) + colors.shape).copy() if with_colors else None,
            "descriptors": None,
            "keypoints": [p[m] for p, m in zip(projected, visible)],
            "keypoint_depths": [d[m] for d, m in zip(depth, visible)],
            "visible_features": [features[m] for m in visible],
            "visible_colors": [colors[m] for m in visible] if with_colors else None,
            "visible_descriptors": None,
        }

    def splat(self, pixels, visible, colors, background=0.9):
        """One uint8 image (H, W, 3): each visible feature a (2 r + 1)^2 square of its colour on grey."""
        image = np.empty((self.height, self.width, 3), dtype=np.float32)
        image[:] = background
        r = self.splat_radius
        for (u, v), color in zip(pixels[visible], colors[visible]):
            row, col = int(np.clip(np.round(v), 0, self.height - 1)), int(np.clip(np.round(u), 0, self.width - 1))
            image[max(row - r, 0) : row + r + 1, max(col - r, 0) : col + r + 1] = color
        return np.round(np.clip(image, 0, 1) * 255).astype(np.uint8)

    # ------------------------------------------------------------------ outside a simulation
    def compute_camera_pose(self, state):
        """The camera's pose at the vehicle's ``state`` (``x``, ``q``), RotorPy's.

        Returns
        -------
        dict
            ``x`` (3,) the camera's world position, m; ``q`` (4,) the world-to-camera
            rotation as a quaternion (qx, qy, qz, qw).
        """
        from scipy.spatial.transform import Rotation

        x, q = np.asarray(state["x"], dtype=float), np.asarray(state["q"], dtype=float)
        if x.shape != (3,) or q.shape != (4,):
            raise UserError(f"PinholeCamera: state x and q must have shapes (3,) and (4,), got {x.shape}, {q.shape}")
        origin, R_WC = _model.camera_frame(x, q, self.p_BC, self.q_BC)
        return {"x": origin, "q": Rotation.from_matrix(R_WC).as_quat()}

    def render(self, world, state, background_color=None, splat_radius=None, with_distortion=True, feature_output=None):
        """RotorPy's ``render``: one frame at ``state`` (``x``, ``q``) in ``world``, outside a simulation.

        The Camera FMU's equations (:mod:`rotorfmu.models.camera`) in numpy, for any number
        of features and blocks.

        Parameters
        ----------
        world : World
            Its features and blocks (a RotorPy World is taken with its features).
        state : dict
            ``x`` (3,), ``q`` (4,) of the vehicle.
        background_color : float or (3,), optional
            The image's grey where no feature is (default 0.9).
        splat_radius : int, optional
            Half-width of a feature's square, pixels (default the camera's).
        with_distortion : bool
            Apply ``dist_coeffs``.
        feature_output : {'all', 'rgb', 'descriptors'}, optional
            Default the camera's.

        Returns
        -------
        dict
            RotorPy's keys: ``image`` (H, W, 3) float32 in [0, 1], ``visible_mask``,
            ``projected``, ``depth``, ``colors``, ``keypoints``, ``keypoint_depths``,
            ``visible_features``, ``visible_colors`` (descriptors None).
        """
        world, features, colors = self._scene(world)
        dist = self.dist_coeffs if with_distortion else np.zeros(5)
        pixels, depth, visible = _model.observe(
            state["x"],
            state["q"],
            features,
            world.get_block_bounding_boxes(),
            (self.fx, self.fy, self.cx, self.cy, self.width, self.height, dist),
            self.p_BC,
            self.q_BC,
            self.near_plane,
        )
        saved = (self.splat_radius, self.feature_output)
        try:
            if splat_radius is not None:
                self.splat_radius = int(number(splat_radius, "PinholeCamera splat_radius", nonnegative=True))
            if feature_output is not None:
                self.feature_output = feature_output
            frame = self._pack([0.0], pixels[None], depth[None], visible[None], features, colors)
            background = 0.9 if background_color is None else background_color
            image = self.splat(pixels, visible, colors, background=background).astype(np.float32) / 255.0
        finally:
            self.splat_radius, self.feature_output = saved
        out = {
            k: (v[0] if isinstance(v, (list, np.ndarray)) and k != "descriptors" else v)
            for k, v in frame.items()
            if k != "time"
        }
        out["image"] = image
        return out

    def measurement(self, state, world, **render_kwargs):
        """RotorPy's ``measurement``: :meth:`render` (no visual noise)."""
        return self.render(world, state, **render_kwargs)


__all__ = ["PinholeCamera"]
