"""Figures of a run: panels of recorded variables against time, as the caller names them.

The engine does not know what the components are: :func:`plot_results` draws the
panels it is given (:mod:`rotorfmu.systems.plots` names the quadrotor's: position and
desired position, attitude, rotor speeds, wind, and the x-y view), and without any, the
first recorded columns.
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


def plot_results(results, path, title=None, panels=None, plane=None):
    """Save a figure of ``results`` to ``path`` (PNG via matplotlib's Agg backend).

    Parameters
    ----------
    results : rotorfmu.cosim.results.Results
    path : path-like
    title : str, optional
    panels : list of (str, list), optional
        ``(y label, lines)`` per panel, each line ``(label, values[, matplotlib style])``;
        panels without lines are left out. Default: one panel of the first 8 columns.
    plane : (str, str, list), optional
        ``(x label, y label, lines)``: one more panel, to the right, of one variable against
        another at equal scales (a path seen from above), each line
        ``(label, xs, ys[, matplotlib style])``.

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
    rows = len(panels)
    if plane is None:
        fig, axes = plt.subplots(rows, 1, sharex=True, figsize=(8, 2.6 * rows), squeeze=False)
        axes = list(axes[:, 0])
    else:
        fig = plt.figure(figsize=(13, max(2.6 * rows, 5.2)))
        grid = fig.add_gridspec(rows, 2, width_ratios=(1.6, 1))
        axes = [fig.add_subplot(grid[0, 0])]
        axes += [fig.add_subplot(grid[i, 0], sharex=axes[0]) for i in range(1, rows)]
        _plane(fig.add_subplot(grid[: min(rows, 2), 1]), *plane)
    for ax, (label, lines) in zip(axes, panels):
        colours = {}
        for name, values, *style in lines:
            drawn = ax.plot(t, values, *style, label=name, linewidth=1.2, color=_colour_of(name, colours))
            colours.setdefault(name, drawn[0].get_color())
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small", ncol=min(3 if len(lines) > 4 else 4, len(lines)))
    for ax in axes[:-1]:
        ax.tick_params(labelbottom=False)
    axes[-1].set_xlabel("time (s)")
    suffix = f" ({results.algorithm})" if results.algorithm else ""
    fig.suptitle((title or "rotorfmu simulation") + suffix)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _colour_of(name, colours):
    """The colour of the earlier line that ``name`` qualifies ("x desired" of "x"), or None for a new one."""
    owners = [label for label in colours if name.startswith(label + " ")]
    return colours[max(owners, key=len)] if owners else None


def _plane(ax, x_label, y_label, lines):
    for name, xs, ys, *style in lines:
        ax.plot(xs, ys, *style, label=name, linewidth=1.2)
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    ax.set_title("seen from above", fontsize="medium")
