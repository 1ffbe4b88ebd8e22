"""``rotorpy.utils.shapes``: artists for matplotlib 3-D axes, moved with ``transform``.

:class:`Face` (a polygon), :class:`Cuboid` and :class:`Cylinder` are polygon collections
with RotorPy's constructors and shading; :class:`Quadrotor` draws a multirotor as arms and
rotor discs (RotorPy draws flat cylinders).

Shading (RotorPy's light): face i with normal n_i (from its first three corners, turned
with the shape) gets s_i = n_i . (-1, -1, 0.5) / |n_i|; with s scaled linearly to [0, 1]
over the shape's faces (all 0 when they are equal), its colour is c (0.5 + 0.5 s_i), the
alpha unchanged.
"""

import numpy as np

LIGHT = np.array([-1.0, -1.0, 0.5])


def _rgba(ax, color):
    """``color`` as an RGBA array; None takes the axes' next colour of its cycle."""
    from matplotlib import colors

    if color is None:
        lines = getattr(ax, "_get_lines", None)
        color = lines.get_next_color() if lines is not None else "C0"
    return np.array(colors.to_rgba(color))


def _normals(verts):
    """The normal (v0 - v1) x (v2 - v0) of each polygon of ``verts`` (n, k, 3)."""
    return np.cross(verts[:, 0] - verts[:, 1], verts[:, 2] - verts[:, 0])


def shade_colors(color, normals):
    """RotorPy's shading of one RGBA ``color`` over faces with ``normals`` (n, 3): (n, 4) colours.

    Parameters
    ----------
    color : array_like, shape (4,)
        RGBA in [0, 1].
    normals : array_like, shape (n, 3)
        Face normals; a zero normal gets the darkest shade.

    Returns
    -------
    ndarray, shape (n, 4)
    """
    normals = np.asarray(normals, dtype=float)
    length = np.linalg.norm(normals, axis=1)
    lit = length > 0
    color = np.broadcast_to(np.asarray(color, dtype=float), (len(normals), 4))
    if not lit.any():
        return color.copy()
    s = np.full(len(normals), np.nan)
    s[lit] = normals[lit] @ LIGHT / length[lit]
    low, high = s[lit].min(), s[lit].max()
    s[~lit] = low
    scale = (s - low) / (high - low) if high > low else np.zeros_like(s)
    out = (0.5 + 0.5 * scale)[:, None] * color
    out[:, 3] = color[:, 3]
    return out


class _Polygons:
    """Polygons ``verts`` (n, k, 3) in the shape's own frame, drawn as one Poly3DCollection."""

    def __init__(self, ax, verts, color, shade, **style):
        from mpl_toolkits.mplot3d import art3d

        self.ax = ax
        self.shade = shade
        self.facecolors = _rgba(ax, color)
        self.verts = np.asarray(verts, dtype=float)
        self.normals = _normals(self.verts)
        self.polyc = art3d.Poly3DCollection(self.verts, facecolors=self.facecolors, **style)
        self.artists = (self.polyc,)
        self.transform(np.zeros(3), np.identity(3))
        ax.add_collection(self.polyc)

    def transform(self, position, rotation=None):
        """Turn the shape by ``rotation`` (3, 3) about its origin, then move that to ``position``.

        Parameters
        ----------
        position : array_like, 3 numbers (any shape: (3,), (1, 3), (3, 1))
            m, world.
        rotation : array_like, shape (3, 3)
            Shape frame to world; default the identity.

        Returns
        -------
        tuple
            The artists (for blitting).
        """
        p = np.asarray(position, dtype=float).reshape(3)
        R = np.identity(3) if rotation is None else np.asarray(rotation, dtype=float)
        self.polyc.set_verts(self.verts @ R.T + p)
        colors = shade_colors(self.facecolors, self.normals @ R.T) if self.shade else self.facecolors
        self.polyc.set_facecolors(colors)
        return self.artists


class Face(_Polygons):
    """One planar polygon.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    corners : array_like, shape (N, 3)
        The polygon's corners in its own frame, m.
    shade : bool
        Shade by the face's orientation (one face alone always gets half its colour).
    alpha, facecolors, edgecolors, linewidth, antialiased
        matplotlib's; ``facecolors`` None takes the axes' next colour.
    """

    def __init__(
        self, ax, corners, *, shade=True, alpha=1.0, facecolors=None, edgecolors=None, linewidth=0, antialiased=True
    ):
        verts = np.asarray(corners, dtype=float).reshape(1, -1, 3)
        style = dict(alpha=alpha, edgecolors=edgecolors, linewidth=linewidth, antialiased=antialiased)
        super().__init__(ax, verts, facecolors, shade, **style)


def box_faces(x_span, y_span, z_span):
    """The six faces (6, 4, 3) of the box [0, x] x [0, y] x [0, z]: four sides, bottom, top."""
    corners = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float) * (x_span, y_span, 0)
    bottom, top = corners, corners + (0.0, 0.0, z_span)
    sides = [[bottom[i], bottom[(i + 1) % 4], top[(i + 1) % 4], top[i]] for i in range(4)]
    return np.array([*sides, bottom, top])


class Cuboid(_Polygons):
    """A box with its negative corner at the shape's origin.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    x_span, y_span, z_span : float
        Edge lengths, m.
    shade, alpha, facecolors, edgecolors, linewidth, antialiased
        As :class:`Face`.
    """

    def __init__(
        self,
        ax,
        x_span,
        y_span,
        z_span,
        *,
        shade=True,
        alpha=1.0,
        facecolors=None,
        edgecolors=None,
        linewidth=0,
        antialiased=True,
    ):
        style = dict(alpha=alpha, edgecolors=edgecolors, linewidth=linewidth, antialiased=antialiased)
        super().__init__(ax, box_faces(x_span, y_span, z_span), facecolors, shade, **style)


def cylinder_triangles(radius, height, n_pts):
    """Triangles (4 n, 3, 3) of a closed prism about z, centred at the origin.

    The bottom rim has ``n_pts`` points at angles 2 pi i / n, the top rim the same turned
    by half a step; the side is 2 n triangles between them, each cap a fan of n.
    """
    step = 2.0 * np.pi / n_pts
    angles = step * np.arange(n_pts)
    bottom = np.column_stack((radius * np.cos(angles), radius * np.sin(angles), np.full(n_pts, -height / 2)))
    top = np.column_stack(
        (radius * np.cos(angles + step / 2), radius * np.sin(angles + step / 2), np.full(n_pts, height / 2))
    )
    i = np.arange(n_pts)
    following, before = (i + 1) % n_pts, (i - 1) % n_pts
    up = np.stack((bottom[i], bottom[following], top[i]), axis=1)
    down = np.stack((bottom[i], top[i], top[before]), axis=1)
    caps_bottom = np.stack((bottom[i], bottom[following], np.tile((0.0, 0.0, -height / 2), (n_pts, 1))), axis=1)
    caps_top = np.stack((top[i], top[following], np.tile((0.0, 0.0, height / 2), (n_pts, 1))), axis=1)
    return np.concatenate((up, down, caps_bottom, caps_top))


class Cylinder(_Polygons):
    """A short closed cylinder (an n-sided prism) about the shape's z axis.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    radius, height : float
        m.
    n_pts : int
        Points on each rim.
    shade : bool
        As :class:`Face`.
    color : optional
        Face colour; None takes the axes' next colour.
    """

    def __init__(self, ax, radius, height, n_pts=8, shade=True, color=None):
        super().__init__(ax, cylinder_triangles(radius, height, n_pts), color, shade, linewidth=0, antialiased=False)


def _circle(radius, n=16):
    a = np.linspace(0.0, 2.0 * np.pi, n + 1)
    return np.column_stack((radius * np.cos(a), radius * np.sin(a), np.zeros_like(a)))


class Quadrotor:
    """A multirotor drawn as arms and rotor discs, moved with :meth:`transform`.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    arm_length, rotor_radius : float
        Drawing size, m (a real Crazyflie is too small to see in a room-sized plot).
    n_rotors : int
        Rotors evenly spaced in an X (4) or star layout.
    shade : bool
        Accepted (RotorPy's; lines are not shaded).
    color : optional
        Colour of the body; None takes the axes' next colour.
    wind : bool
        Also draw the wind as an arrow from the vehicle.
    wind_scale_factor : float
        m/s of wind per m of arrow (RotorPy's meaning).
    """

    def __init__(
        self,
        ax,
        arm_length=0.125,
        rotor_radius=0.08,
        n_rotors=4,
        shade=True,
        color=None,
        wind=True,
        wind_scale_factor=1.0,
    ):
        self.ax = ax
        color = _rgba(ax, color)
        angles = np.pi / n_rotors + 2.0 * np.pi * np.arange(n_rotors) / n_rotors
        self.rotors = arm_length * np.column_stack((np.cos(angles), np.sin(angles), np.zeros(n_rotors)))
        self.disc = _circle(rotor_radius)
        self.wind = wind
        self.wind_scale_factor = wind_scale_factor
        self.arms = [ax.plot([], [], [], color=color, lw=2)[0] for _ in range(n_rotors)]
        self.discs = [ax.plot([], [], [], color="k" if i else "tab:red", lw=1)[0] for i in range(n_rotors)]
        self.up = ax.plot([], [], [], color="tab:green", lw=1)[0]
        self.arrow = ax.plot([], [], [], color="tab:purple", lw=2)[0] if wind else None

    def transform(self, position, rotation, wind=(0.0, 0.0, 0.0)):
        """Place the vehicle at ``position`` (3 numbers, any shape) with body-to-world ``rotation`` (3, 3).

        Returns
        -------
        list
            The artists (for blitting).
        """
        p, R = np.asarray(position, dtype=float).reshape(3), np.asarray(rotation, dtype=float)
        for arm, disc, r in zip(self.arms, self.discs, self.rotors):
            tip = p + R @ r
            arm.set_data_3d([p[0], tip[0]], [p[1], tip[1]], [p[2], tip[2]])
            ring = tip + self.disc @ R.T
            disc.set_data_3d(ring[:, 0], ring[:, 1], ring[:, 2])
        top = p + R @ np.array([0.0, 0.0, 0.5 * np.linalg.norm(self.rotors[0])])
        self.up.set_data_3d([p[0], top[0]], [p[1], top[1]], [p[2], top[2]])
        artists = [*self.arms, *self.discs, self.up]
        if self.arrow is not None:
            end = p + np.asarray(wind, dtype=float).reshape(3) / self.wind_scale_factor
            self.arrow.set_data_3d([p[0], end[0]], [p[1], end[1]], [p[2], end[2]])
            artists.append(self.arrow)
        return artists


__all__ = ["Cuboid", "Cylinder", "Face", "Quadrotor", "box_faces", "cylinder_triangles", "shade_colors"]
