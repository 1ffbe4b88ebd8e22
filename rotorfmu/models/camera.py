"""A pinhole camera on the vehicle: world features to pixels, depths and visibility (RotorPy 3.0.0's).

Camera frame: z along the optical axis, x right, y down. With the vehicle at x, body to
world R_WB, the camera at p_BC in the body and R_BC body to camera:

    p_WC = x + R_WB p_BC,     R_WC = R_BC R_WB^T,     p_c = R_WC (p_W - p_WC)

Projection (OpenCV, distortion (k1, k2, p1, p2, k3)), with X/Z, Y/Z = (x, y), r2 = x^2 + y^2
(Z = 0 is taken as 1):

    x' = x (1 + k1 r2 + k2 r2^2 + k3 r2^3) + 2 p1 x y + p2 (r2 + 2 x^2)
    y' = y (1 + k1 r2 + k2 r2^2 + k3 r2^3) + p1 (r2 + 2 y^2) + 2 p2 x y
    u = fx x' + cx,   v = fy y' + cy

A feature is visible when Z > near_plane, 0 <= u < width, 0 <= v < height, and no block
cuts the segment from the camera to it: by the slab test on s in [0, 1] along it, a block
occludes when s_entry <= s_exit, s_entry < 1 - 1e-6 and s_exit > 1e-6 (an axis with no
extent along the segment admits all s inside its slab, none outside).

Vectorised over the features with numpy (a sensor, never differentiated).
"""

import numpy as np

from .rotation import rotation_matrix

EDGE = 1e-6  # of the segment: a feature on a block's face is not hidden by that block


def camera_frame(x, q, p_BC, q_BC):
    """(p_WC, R_WC): the camera's world position and world-to-camera rotation."""
    R_WB = np.array(rotation_matrix(tuple(q)))
    R_BC = np.array(rotation_matrix(tuple(q_BC)))
    return np.asarray(x, dtype=float) + R_WB @ np.asarray(p_BC, dtype=float), R_BC @ R_WB.T


def project(points_cam, fx, fy, cx, cy, dist_coeffs):
    """Pixels (N, 2) of camera-frame points (N, 3)."""
    z = points_cam[:, 2]
    z = np.where(z != 0, z, 1.0)
    x, y = points_cam[:, 0] / z, points_cam[:, 1] / z
    k1, k2, p1, p2, k3 = dist_coeffs
    r2 = x * x + y * y
    radial = 1.0 + k1 * r2 + k2 * r2**2 + k3 * r2**3
    xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
    yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
    return np.column_stack((fx * xd + cx, fy * yd + cy))


def unoccluded(origin, points, blocks):
    """(N,) bool: no block cuts the segment from ``origin`` to each point (the module text's slab test)."""
    visible = np.ones(len(points), dtype=bool)
    d = points - origin
    moving = d != 0.0
    safe = np.where(moving, d, 1.0)
    for box in blocks:
        low, high = np.asarray(box[0::2], dtype=float), np.asarray(box[1::2], dtype=float)
        inside = (origin >= low) & (origin <= high)
        a, b = (low - origin) / safe, (high - origin) / safe
        a = np.where(moving, a, np.where(inside, -np.inf, np.inf))
        b = np.where(moving, b, np.inf)
        entry, leave = np.minimum(a, b).max(axis=1), np.maximum(a, b).min(axis=1)
        visible &= ~((entry <= leave) & (entry < 1 - EDGE) & (leave > EDGE))
    return visible


def observe(x, q, features, blocks, intrinsics, p_BC, q_BC, near_plane):
    """``(projected (N, 2), depth (N,), visible (N,) bool)`` of the world features (N, 3).

    ``intrinsics`` is ``(fx, fy, cx, cy, width, height, dist_coeffs)``.
    """
    fx, fy, cx, cy, width, height, dist = intrinsics
    features = np.asarray(features, dtype=float).reshape(-1, 3)
    origin, R_WC = camera_frame(x, q, p_BC, q_BC)
    points_cam = (features - origin) @ R_WC.T
    depth = points_cam[:, 2]
    pixels = project(points_cam, fx, fy, cx, cy, dist)
    u, v = pixels[:, 0], pixels[:, 1]
    visible = (depth > near_plane) & (u >= 0) & (u < width) & (v >= 0) & (v < height)
    visible &= unoccluded(origin, features, blocks)
    return pixels, depth, visible
