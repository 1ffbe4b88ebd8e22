"""Figures of a run: position, attitude and rotor speeds of the vehicle, against time."""

import numpy as np


def _vehicle(results):
    """The component with both a position ``x`` and an attitude ``q`` (the vehicle), else None."""
    for name in results.names:
        component, _, variable = name.partition(".")
        if variable == "x[1]" and f"{component}.q[1]" in results:
            return component
    return None


def _find(results, suffix, component=None):
    """Names of the columns ``<component>.<suffix>[i]`` (of ``component`` or the first that has them)."""
    for name in results.names:
        if name.endswith(f".{suffix}[1]") and (component is None or name.startswith(component + ".")):
            prefix = name[: -len("[1]")]
            return [n for n in results.names if n.startswith(prefix + "[") and n[len(prefix) + 1:-1].isdigit()]
    return []


def euler_angles(q):
    """Roll, pitch, yaw (rad, z-y-x) of scalar-last quaternions ``q`` of shape (n, 4)."""
    x, y, z, w = q.T
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def plot_results(results, path, title=None):
    """Save a figure of ``results`` to ``path`` (PNG via matplotlib's Agg backend).

    Panels: position ``x[1..3]``, attitude (roll, pitch, yaw from ``q[1..4]``) and the
    rotor speeds ``rotor_speeds[i]``; panels whose variables were not recorded are left
    out, and a results set with none of them gets one panel of its first columns.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = results.time
    panels = []
    vehicle = _vehicle(results)
    position = _find(results, "x", vehicle)
    if position:
        panels.append(("position (m)", [(n.split(".", 1)[1], results[n]) for n in position]))
    quaternion = _find(results, "q", vehicle)
    if len(quaternion) == 4:
        angles = euler_angles(np.column_stack([results[n] for n in quaternion]))
        panels.append(("attitude (deg)", [(label, np.degrees(a)) for label, a in zip(("roll", "pitch", "yaw"), angles)]))
    rotors = _find(results, "rotor_speeds")
    rotors = [n for n in rotors if np.any(results[n] != 0.0)]  # unused rotor slots stay at 0
    if rotors:
        panels.append(("rotor speed (rad/s)", [(n.split(".", 1)[1], results[n]) for n in rotors]))
    if not panels:
        panels.append(("value", [(n, results[n]) for n in results.names[:8]]))
    fig, axes = plt.subplots(len(panels), 1, sharex=True, figsize=(8, 2.6 * len(panels)), squeeze=False)
    for ax, (label, lines) in zip(axes[:, 0], panels):
        for name, values in lines:
            ax.plot(t, values, label=name, linewidth=1.2)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small", ncol=min(4, len(lines)))
    axes[-1, 0].set_xlabel("time (s)")
    suffix = f" ({results.algorithm})" if results.algorithm else ""
    fig.suptitle((title or "rotorfmu simulation") + suffix)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
