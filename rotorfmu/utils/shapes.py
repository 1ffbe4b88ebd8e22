"""``rotorpy.utils.shapes``: artists for matplotlib 3-D axes: a multirotor and a cuboid."""

import numpy as np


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
    wind : bool
        Also draw the wind as an arrow from the vehicle.
    wind_scale_factor : float
        m of arrow per m/s of wind.
    color : str
        Colour of the body.
    """

    def __init__(
        self, ax, arm_length=0.125, rotor_radius=0.08, n_rotors=4, wind=True, wind_scale_factor=1.0, color="tab:blue"
    ):
        self.ax = ax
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
        """Place the vehicle at ``position`` (3,) with body-to-world ``rotation`` (3, 3); returns the artists."""
        p, R = np.asarray(position, dtype=float), np.asarray(rotation, dtype=float)
        for arm, disc, r in zip(self.arms, self.discs, self.rotors):
            tip = p + R @ r
            arm.set_data_3d([p[0], tip[0]], [p[1], tip[1]], [p[2], tip[2]])
            ring = tip + self.disc @ R.T
            disc.set_data_3d(ring[:, 0], ring[:, 1], ring[:, 2])
        top = p + R @ np.array([0.0, 0.0, 0.5 * np.linalg.norm(self.rotors[0])])
        self.up.set_data_3d([p[0], top[0]], [p[1], top[1]], [p[2], top[2]])
        artists = [*self.arms, *self.discs, self.up]
        if self.arrow is not None:
            end = p + self.wind_scale_factor * np.asarray(wind, dtype=float)
            self.arrow.set_data_3d([p[0], end[0]], [p[1], end[1]], [p[2], end[2]])
            artists.append(self.arrow)
        return artists


class Cuboid:
    """An axis-aligned box with its negative corner at ``position``; ``transform`` moves it."""

    def __init__(self, ax, x_span, y_span, z_span, alpha=0.6, facecolors="tab:red", edgecolors="k"):
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        self.size = np.array([x_span, y_span, z_span], dtype=float)
        self.collection = Poly3DCollection([], alpha=alpha, facecolors=facecolors, edgecolors=edgecolors)
        ax.add_collection3d(self.collection)
        self.transform(np.zeros(3))

    def transform(self, position, rotation=((1, 0, 0), (0, 1, 0), (0, 0, 1))):
        """Place the box's negative corner at ``position``, rotated by ``rotation`` about it."""
        unit = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]])
        corners = np.asarray(position, dtype=float) + (unit * self.size) @ np.asarray(rotation).T
        faces = [[0, 1, 2, 3], [4, 5, 6, 7], [0, 1, 5, 4], [2, 3, 7, 6], [1, 2, 6, 5], [0, 3, 7, 4]]
        self.collection.set_verts([corners[f] for f in faces])
        return [self.collection]


__all__ = ["Quadrotor", "Cuboid"]
