"""A planar range sensor: rays in the horizontal plane from the vehicle against the world's blocks.

Rays leave the vehicle's position (x, y) at the angles

    a_i = -fov/2 + i res (degrees),   i = 0 .. n - 1,   n = ceil((fov + res) / res)

(numpy's ``arange(-fov/2, fov/2 + res, res)``), fixed in the world or turned by the
vehicle's heading psi = atan2(-R_01, R_00) (scipy's extrinsic 'zyx' first angle, as
RotorPy takes it: R = Rx Ry Rz(psi)). Ray i is p + s d_i, d_i = (cos a_i, sin a_i);
an edge of a block's rectangle [xmin, xmax] x [ymin, ymax] is a + t e, e = b - a. They
meet, with d x e = d_x e_y - d_y e_x != 0, at

    s = ((a - p) x e) / (d x e),   t = ((a - p) x d) / (d x e),

counted when 0 < t < 1 and s > 0. The range is the nearest such s, clipped to
[D_min, D_max] (D_max when nothing is hit). Blocks wholly farther than D_max along an
axis are skipped. This is RotorPy 3.0.0's ``TwoDRangeSensor`` (blocks are infinite in z).
"""

import math

from .rotation import rotation_matrix

NO_HIT = 1e5  # m: the range before clipping when no edge is hit (RotorPy's)


def ray_count(fov, resolution):
    """n = ceil((fov + res) / res): the rays of ``arange(-fov/2, fov/2 + res, res)``."""
    return int(math.ceil(((fov / 2.0 + resolution) - (-fov / 2.0)) / resolution))


def ray_angles(fov, resolution, heading=0.0):
    """The ray angles, degrees: -fov/2 + i res + heading."""
    return [-fov / 2.0 + i * resolution + heading for i in range(ray_count(fov, resolution))]


def heading_degrees(q):
    """The vehicle's heading psi = atan2(-R_01, R_00) (scipy's ``as_euler('zyx')[0]``), degrees."""
    R = rotation_matrix(q)
    return math.degrees(math.atan2(-R[0][1], R[0][0]))


def rectangle_edges(extents):
    """The four edges ((ax, ay), (bx, by)) of [xmin, xmax] x [ymin, ymax]."""
    x0, x1, y0, y1 = extents[:4]
    return (((x0, y0), (x1, y0)), ((x1, y0), (x1, y1)), ((x1, y1), (x0, y1)), ((x0, y1), (x0, y0)))


def ray_hit(p, d, a, b):
    """Distance s > 0 along the ray p + s d to the open segment (a, b), or None."""
    ex, ey = b[0] - a[0], b[1] - a[1]
    cross = d[0] * ey - d[1] * ex
    if cross == 0.0:
        return None
    wx, wy = a[0] - p[0], a[1] - p[1]
    s = (wx * ey - wy * ex) / cross
    t = (wx * d[1] - wy * d[0]) / cross
    return s if (0.0 < t < 1.0 and s > 0.0) else None


def ranges(x, q, blocks, fov, resolution, d_min, d_max, fixed_heading=True):
    """The clipped range of each ray (list of n floats), m.

    Parameters
    ----------
    x, q : sequences of 3 and 4
        Vehicle position (m) and attitude (qx, qy, qz, qw).
    blocks : sequence of 4- or 6-sequences
        Block extents (xmin, xmax, ymin, ymax, ...), m.
    fov, resolution : float
        Field of view and ray spacing, degrees.
    d_min, d_max : float
        Range limits, m.
    fixed_heading : bool
        Rays fixed in the world (True) or turned by the heading.
    """
    heading = 0.0 if fixed_heading else heading_degrees(q)
    p = (x[0], x[1])
    near = [
        b
        for b in blocks
        if not (b[0] > p[0] + d_max or b[1] < p[0] - d_max or b[2] > p[1] + d_max or b[3] < p[1] - d_max)
    ]
    edges = [edge for b in near for edge in rectangle_edges(b)]
    out = []
    for angle in ray_angles(fov, resolution, heading):
        d = (math.cos(math.radians(angle)), math.sin(math.radians(angle)))
        best = NO_HIT
        for a, b in edges:
            s = ray_hit(p, d, a, b)
            if s is not None and s < best:
                best = s
        out.append(min(max(best, d_min), d_max))
    return out
