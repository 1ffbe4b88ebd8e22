"""``rotorpy.utils.camera_plotter``: a pinhole camera's frustum and view, drawn with matplotlib.

::

    camera = PinholeCamera(intrinsics, extrinsics)
    fig, (ax3d, ax_img) = plot_camera_view(camera, world, {"x": x, "q": q})   # scene | image

A camera pose is RotorPy's ``{"x": position (3,), "q": world-to-camera quaternion (4,)}``
(:meth:`rotorfmu.sensors.camera.PinholeCamera.compute_camera_pose`). The camera frame has
x right, y down and z along the optical axis; the frustum is the four rays through the
image's corners, ``scale`` m long, and the rectangle joining their ends.
"""

import numpy as np
from scipy.spatial.transform import Rotation

GREY = 0.6


def frustum_ray_directions(intrinsics, scale=1.0):
    """The rays through the image's corners (0, 0), (W, 0), (W, H), (0, H), camera frame.

    Parameters
    ----------
    intrinsics : dict
        ``fx``, ``fy``, ``cx``, ``cy``, ``width``, ``height``.
    scale : float
        Length of each ray, m.

    Returns
    -------
    ndarray, shape (4, 3)
    """
    fx, fy, cx, cy, width, height = (float(intrinsics[k]) for k in ("fx", "fy", "cx", "cy", "width", "height"))
    u = np.array([0.0, width, width, 0.0])
    v = np.array([0.0, 0.0, height, height])
    rays = np.column_stack(((u - cx) / fx, (v - cy) / fy, np.ones(4)))
    return scale * rays / np.linalg.norm(rays, axis=1, keepdims=True)


def _camera_to_world(camera_pose):
    """(position (3,), R_CW (3, 3)) of a camera pose."""
    position = np.asarray(camera_pose["x"], dtype=float)
    R_WC = Rotation.from_quat(np.asarray(camera_pose["q"], dtype=float)).as_matrix()
    return position, R_WC.T


def camera_frustum_segments(camera_pose, intrinsics, scale=1.0):
    """The frustum's eight segments in the world: the four corner rays, then the four rectangle edges.

    Returns
    -------
    ndarray, shape (8, 2, 3)
        Start and end of each segment, m.
    """
    position, R_CW = _camera_to_world(camera_pose)
    corners = position + frustum_ray_directions(intrinsics, scale) @ R_CW.T
    rays = [(position, corner) for corner in corners]
    edges = [(corners[i], corners[(i + 1) % 4]) for i in range(4)]
    return np.array(rays + edges)


def camera_triad_segments(camera_pose, scale=1.0):
    """The camera's x, y and z axes as three world segments from its origin, ``scale`` m long.

    Returns
    -------
    ndarray, shape (3, 2, 3)
    """
    position, R_CW = _camera_to_world(camera_pose)
    return np.array([(position, position + scale * R_CW[:, k]) for k in range(3)])


def _draw_segments(ax, segments, colors, alpha):
    lines = []
    for (a, b), color in zip(segments, colors):
        lines += ax.plot([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], color=color, alpha=alpha)
    return lines


def draw_camera_frustum(ax, camera_pose, intrinsics, scale=1.0, color="k", alpha=1.0):
    """Draw the frustum (:func:`camera_frustum_segments`) on a 3-D axes; returns the lines."""
    return _draw_segments(ax, camera_frustum_segments(camera_pose, intrinsics, scale), [color] * 8, alpha)


def draw_camera_triad(ax, camera_pose, scale=1.0, alpha=1.0):
    """Draw the camera's axes, x red, y green, z blue, on a 3-D axes; returns the lines."""
    return _draw_segments(ax, camera_triad_segments(camera_pose, scale), ["r", "g", "b"], alpha)


def feature_colors(world, n):
    """The (n, 3) colours to plot a world's n features in: its feature colours, else grey 0.6."""
    getter = getattr(world, "get_feature_colors", None) or getattr(world, "get_feature_descriptors", None)
    colors = getter() if getter is not None else None
    if colors is None or np.shape(colors) != (n, 3):
        return np.full((n, 3), GREY)
    return np.asarray(colors)


def plot_world_with_camera(
    ax,
    world,
    camera_pose=None,
    show_features=True,
    alpha=0.7,
    frustum_scale=None,
    intrinsics=None,
    show_drone=False,
    drone_state=None,
    drone_scale_factor=1.0,
):
    """Draw a world, its features and a camera's frustum on a 3-D axes (RotorPy's arguments).

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    world : World
    camera_pose : dict, optional
        ``x``, ``q`` (world to camera); with ``intrinsics``, the frustum and the triad are drawn.
    show_features : bool
        Scatter the world's features in their colours.
    alpha : float
        The blocks' opacity.
    frustum_scale : float, optional
        Frustum length, m; default a tenth of the world's largest extent.
    intrinsics : dict, optional
    show_drone : bool
        Draw the vehicle at ``drone_state`` (``x``, ``q``).
    drone_state : dict, optional
    drone_scale_factor : float
        Its wind arrow's scale (no wind is drawn).
    """
    world.draw(ax, alpha=alpha)
    if show_features:
        features = world.get_surface_features()
        if features is not None and len(features):
            ax.scatter(
                *np.asarray(features).T,
                s=6,
                c=feature_colors(world, len(features)),
                edgecolors="none",
                depthshade=False,
            )
    extents = np.asarray(world.world["bounds"]["extents"], dtype=float)
    if camera_pose is not None and intrinsics is not None:
        if frustum_scale is None:
            frustum_scale = 0.1 * float(np.max(extents[1::2] - extents[0::2]))
        draw_camera_frustum(ax, camera_pose, intrinsics, scale=frustum_scale)
        draw_camera_triad(ax, camera_pose, scale=0.5 * frustum_scale)
    if show_drone and drone_state is not None:
        from .shapes import Quadrotor

        vehicle = Quadrotor(ax, wind=False, wind_scale_factor=drone_scale_factor)
        vehicle.transform(np.asarray(drone_state["x"], dtype=float), Rotation.from_quat(drone_state["q"]).as_matrix())
    ax.set_xlim(extents[0], extents[1])
    ax.set_ylim(extents[2], extents[3])
    ax.set_zlim(extents[4], extents[5])
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")


def plot_camera_view(
    camera,
    world,
    state,
    ax3d=None,
    ax_img=None,
    save_path=None,
    frustum_scale=1.0,
    show_keypoints=False,
    render_kwargs=None,
    show_drone=False,
):
    """The scene with the camera's frustum (left) and the camera's image (right), RotorPy's.

    Parameters
    ----------
    camera : rotorfmu.sensors.camera.PinholeCamera
    world : World
    state : dict
        The vehicle's ``x`` (3,) and ``q`` (4,).
    ax3d, ax_img : matplotlib axes, optional
        Where to draw; both None: a new figure.
    save_path : path-like, optional
        Save the figure there (150 dpi).
    frustum_scale : float
        m.
    show_keypoints : bool
        Mark the visible features' pixels with '+'.
    render_kwargs : dict, optional
        Passed to ``camera.render`` (``splat_radius``, ``background_color``, ...).
    show_drone : bool
        Draw the vehicle in the scene.

    Returns
    -------
    (fig, (ax3d, ax_img))
    """
    import matplotlib.pyplot as plt

    if ax3d is None or ax_img is None:
        fig = plt.figure(figsize=(11.0, 5.2))
        grid = fig.add_gridspec(1, 2)
        ax3d, ax_img = fig.add_subplot(grid[0], projection="3d"), fig.add_subplot(grid[1])
    else:
        fig = ax3d.get_figure()
    plot_world_with_camera(
        ax3d,
        world,
        camera_pose=camera.compute_camera_pose(state),
        intrinsics=camera.intrinsics,
        frustum_scale=frustum_scale,
        show_drone=show_drone,
        drone_state=state,
    )
    ax3d.set_aspect("equal")
    frame = camera.render(world, state, **(render_kwargs or {}))
    ax_img.imshow(frame["image"], origin="upper", interpolation="nearest")
    keypoints = frame["keypoints"]
    if show_keypoints and keypoints is not None and len(keypoints):
        ax_img.plot(keypoints[:, 0], keypoints[:, 1], "+", color="k", markersize=4)
    ax3d.set_title("3D Scene")
    ax_img.set_title("Camera View")
    if save_path is not None:
        fig.savefig(save_path, dpi=150)
    return fig, (ax3d, ax_img)


__all__ = [
    "camera_frustum_segments",
    "camera_triad_segments",
    "draw_camera_frustum",
    "draw_camera_triad",
    "feature_colors",
    "frustum_ray_directions",
    "plot_camera_view",
    "plot_world_with_camera",
]
