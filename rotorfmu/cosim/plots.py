"""Figures of a run: panels of recorded variables against time, as the caller names them.

The engine does not know what the components are: :func:`plot_results` draws the
panels it is given (:mod:`rotorfmu.systems.plots` names the quadrotor's: position and
desired position, attitude, rotor speeds, wind), and without any, the first recorded
columns.
"""

import numpy as np


def columns(results, component, base):
    """The recorded names ``<component>.<base>[i]`` (or ``<component>.<base>``) in order; [] if none."""
    scalar = f"{component}.{base}"
    if scalar in results.names:
        return [scalar]
    prefix = scalar + "["
    return [n for n in results.names if n.startswith(prefix) and n[len(prefix) : -1].replace(",", "").isdigit()]


def euler_angles(q):
    """Roll, pitch, yaw (rad, z-y-x) of scalar-last quaternions ``q`` of shape (n, 4)."""
    x, y, z, w = q.T
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def plot_results(results, path, title=None, panels=None):
    """Save a figure of ``results`` to ``path`` (PNG via matplotlib's Agg backend).

    Parameters
    ----------
    results : rotorfmu.cosim.results.Results
    path : path-like
    title : str, optional
    panels : list of (str, list), optional
        ``(y label, lines)`` per panel, each line ``(label, values[, matplotlib style])``;
        panels without lines are left out. Default: one panel of the first 8 columns.

    Returns
    -------
    path
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = results.time
    panels = [(label, lines) for label, lines in (panels or []) if lines]
    if not panels:
        panels = [("value", [(n, results[n]) for n in results.names[:8]])]
    fig, axes = plt.subplots(len(panels), 1, sharex=True, figsize=(8, 2.6 * len(panels)), squeeze=False)
    for ax, (label, lines) in zip(axes[:, 0], panels):
        colours = {}
        for name, values, *style in lines:
            key = name.split(" ")[0]
            drawn = ax.plot(t, values, *style, label=name, linewidth=1.2, color=colours.get(key))
            colours.setdefault(key, drawn[0].get_color())
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small", ncol=min(3 if len(lines) > 4 else 4, len(lines)))
    axes[-1, 0].set_xlabel("time (s)")
    suffix = f" ({results.algorithm})" if results.algorithm else ""
    fig.suptitle((title or "rotorfmu simulation") + suffix)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
