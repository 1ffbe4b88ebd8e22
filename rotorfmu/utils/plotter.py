"""``rotorpy.utils.plotter``: RotorPy's ``Plotter`` over rotorfmu's figures and animation (files, headless)."""

from pathlib import Path

import numpy as np


class Plotter:
    """Figures and animations of one results dict.

    Parameters
    ----------
    results : dict
        What :meth:`rotorfmu.Environment.run` returns.
    world : World or None
        Drawn under the path.
    camera : object, optional
        Accepted for RotorPy's signature.

    Attributes
    ----------
    saved : list of pathlib.Path
        Every file written so far.
    """

    def __init__(self, results, world, camera=None):
        self.results = results
        self.world = world
        self.camera = camera
        self.time = np.asarray(results["time"])
        self.x = np.asarray(results["state"]["x"])
        self.wind = np.asarray(results["state"]["wind"])
        self.saved = []

    def plot_results(self, plot_mocap, plot_estimator, plot_imu, plot_camera=True, fname=None):
        """Save RotorPy's figures as ``<fname or 'rotorfmu'>_<figure>.png``; returns their paths."""
        from ..frontend.plots import plot_results

        paths = plot_results(
            self.results, self.world, prefix=fname or "rotorfmu", plot_mocap=plot_mocap, plot_imu=plot_imu
        )
        self.saved += [Path(p) for p in paths]
        return paths

    def animate_results(self, animate_wind, fname=None):
        """Save the 3-D animation to ``fname`` (.mp4 or .gif; default ``rotorfmu_animation.mp4``); returns its path."""
        from .animate import animate_results, default_animation_file

        path = animate_results(self.results, self.world, default_animation_file(fname), animate_wind)
        self.saved.append(Path(path))
        return path


def plot_map(ax, world_data, equal_aspect=True, color=None, edgecolor=None, alpha=1, world_bounds=True, axes=True):
    """Draw the blocks of ``world_data`` (RotorPy's world dict) top-down on a 2-D matplotlib axes."""
    from matplotlib.patches import Rectangle

    for block in world_data.get("blocks", []):
        x0, x1, y0, y1 = block["extents"][:4]
        ax.add_patch(
            Rectangle(
                (x0, y0),
                x1 - x0,
                y1 - y0,
                facecolor=color or block.get("color", "tab:red"),
                edgecolor=edgecolor,
                alpha=alpha,
            )
        )
    if world_bounds:
        x0, x1, y0, y1 = world_data["bounds"]["extents"][:4]
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
    if equal_aspect:
        ax.set_aspect("equal")
    if not axes:
        ax.set_axis_off()


__all__ = ["Plotter", "plot_map"]
