"""Figures of a run: position (and desired), attitude, rotor speeds and wind, against time."""

import numpy as np


def _vehicle(results):
    """The component with both a position ``x`` and an attitude ``q`` (the vehicle), else None."""
    for name in results.names:
        component, _, variable = name.partition(".")
        if variable == "x[1]" and f"{component}.q[1]" in results:
            return component
    return None


def _reference(results, vehicle):
    """The component with a position ``x`` and its derivative ``x_dot`` but no attitude (a trajectory), else None."""
    for name in results.names:
        component, _, variable = name.partition(".")
        if variable == "x[1]" and component != vehicle and f"{component}.x_dot[1]" in results \
                and f"{component}.q[1]" not in results:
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

    Panels: position ``x[1..3]`` (with a trajectory's ``x[1..3]`` dashed as the desired
    position), attitude (roll, pitch, yaw from ``q[1..4]``), the rotor speeds
    ``rotor_speeds[i]`` and the wind ``wind[1..3]``; panels whose variables were not
    recorded are left out, and a results set with none of them gets one panel of its
    first columns.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = results.time
    panels = []
    vehicle = _vehicle(results)
    position = _find(results, "x", vehicle)
    if position:
        lines = [(n.split(".", 1)[1], results[n]) for n in position]
        reference = _reference(results, vehicle)
        if reference is not None:
            lines += [(f"{n.split('.', 1)[1]} desired", results[n], "--")
                      for n in _find(results, "x", reference)]
        panels.append(("position (m)", lines))
    quaternion = _find(results, "q", vehicle)
    if len(quaternion) == 4:
        angles = euler_angles(np.column_stack([results[n] for n in quaternion]))
        panels.append(("attitude (deg)", [(label, np.degrees(a)) for label, a in zip(("roll", "pitch", "yaw"), angles)]))
    rotors = _find(results, "rotor_speeds")
    rotors = [n for n in rotors if np.any(results[n] != 0.0)]  # unused rotor slots stay at 0
    if rotors:
        panels.append(("rotor speed (rad/s)", [(n.split(".", 1)[1], results[n]) for n in rotors]))
    wind = _find(results, "wind")
    if wind:
        panels.append(("wind (m/s)", [(n.split(".", 1)[1], results[n]) for n in wind]))
    if not panels:
        panels.append(("value", [(n, results[n]) for n in results.names[:8]]))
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
