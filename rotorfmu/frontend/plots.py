"""RotorPy-like figures of a results dict, saved as PNG files (matplotlib, Agg)."""

from pathlib import Path

import numpy as np


def _figure(rows, title):
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(rows, 1, sharex=True, figsize=(8, 2.4 * rows), squeeze=False)
    fig.suptitle(title)
    return plt, fig, axes[:, 0]


def _lines(ax, t, data, labels, style="-", ylabel=None, **kw):
    data = np.asarray(data).reshape(len(t), -1)
    for i, label in enumerate(labels[: data.shape[1]]):
        ax.plot(t, data[:, i], style, label=label, color=f"C{i}", **kw)
    if ylabel:
        ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)


def _save(plt, fig, path, saved):
    fig.axes[-1].set_xlabel("time, s")
    for ax in fig.axes:
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="upper right", fontsize="small", ncol=4)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    saved.append(path)


def plot_results(results, world=None, prefix="rotorfmu", plot_mocap=True, plot_imu=True):
    """Save RotorPy's result figures: position, velocity, attitude, rates, commands, path.

    Parameters
    ----------
    results : dict
        RotorPy's results dict.
    world : World, optional
        Drawn under the 3-D path.
    prefix : str
        Files are ``<prefix>_<figure>.png``.
    plot_mocap, plot_imu : bool
        Also save the mocap and IMU figures.

    Returns
    -------
    list of pathlib.Path
    """
    t = results["time"]
    s, c, f = results["state"], results["control"], results["flat"]
    xyz = ["x", "y", "z"]
    saved = []

    plt, fig, ax = _figure(2, "Position and velocity")
    _lines(ax[0], t, f["x"], [f"{a} desired" for a in xyz], "--", "position, m")
    _lines(ax[0], t, s["x"], xyz)
    _lines(ax[1], t, f["x_dot"], [f"{a} desired" for a in xyz], "--", "velocity, m/s")
    _lines(ax[1], t, s["v"], xyz)
    _save(plt, fig, Path(f"{prefix}_position.png"), saved)

    plt, fig, ax = _figure(2, "Attitude and body rates")
    quaternion = ["qx", "qy", "qz", "qw"]
    _lines(ax[0], t, c["cmd_q"], [f"{q} commanded" for q in quaternion], "--", "quaternion")
    _lines(ax[0], t, s["q"], quaternion)
    _lines(ax[1], t, s["w"], ["wx", "wy", "wz"], ylabel="body rates, rad/s")
    _save(plt, fig, Path(f"{prefix}_attitude.png"), saved)

    plt, fig, ax = _figure(3, "Commands, rotor speeds and wind")
    n = s["rotor_speeds"].shape[1]
    _lines(ax[0], t, c["cmd_motor_speeds"], [f"r{i} commanded" for i in range(1, n + 1)], "--", "rad/s")
    _lines(ax[0], t, s["rotor_speeds"], [f"r{i}" for i in range(1, n + 1)])
    _lines(ax[1], t, c["cmd_thrust"], ["thrust"], ylabel="thrust, N")
    _lines(ax[2], t, s["wind"], [f"wind {a}" for a in xyz], ylabel="wind, m/s")
    _save(plt, fig, Path(f"{prefix}_commands.png"), saved)

    if plot_mocap:
        m = results["mocap_measurements"]
        plt, fig, ax = _figure(2, "Motion capture")
        _lines(ax[0], t, m["x"], [f"{a} mocap" for a in xyz], ".", "position, m", markersize=2)
        _lines(ax[0], t, s["x"], xyz)
        _lines(ax[1], t, m["v"], [f"{a} mocap" for a in xyz], ".", "velocity, m/s", markersize=2)
        _lines(ax[1], t, s["v"], xyz)
        _save(plt, fig, Path(f"{prefix}_mocap.png"), saved)

    if plot_imu:
        imu, gt = results["imu_measurements"], results["imu_gt"]
        plt, fig, ax = _figure(2, "IMU")
        _lines(ax[0], t, imu["accel"], ["ax", "ay", "az"], ".", "specific force, m/s2", markersize=2)
        _lines(ax[0], t, gt["accel"], ["ax true", "ay true", "az true"])
        _lines(ax[1], t, imu["gyro"], ["gx", "gy", "gz"], ".", "rate, rad/s", markersize=2)
        _lines(ax[1], t, gt["gyro"], ["gx true", "gy true", "gz true"])
        _save(plt, fig, Path(f"{prefix}_imu.png"), saved)

    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(6, 6))
    ax = fig.add_subplot(projection="3d")
    if world is not None:
        world.draw(ax)
    ax.plot(*np.asarray(f["x"]).T, "k--", linewidth=1, label="desired")
    ax.plot(*np.asarray(s["x"]).T, "b", linewidth=1.5, label="flown")
    ax.set_xlabel("x, m")
    ax.set_ylabel("y, m")
    ax.set_zlabel("z, m")
    ax.legend()
    ax.set_title(f"Path ({results['exit'].name if results.get('exit') else ''})")
    path = Path(f"{prefix}_path.png")
    fig.savefig(path, dpi=100)
    plt.close(fig)
    saved.append(path)
    return saved
