"""The sweep's figure: each headline metric against each varied value."""

from pathlib import Path

HEADLINE = (("tracking_error_rms", "tracking error (RMS), m"), ("peak_rotor_speed", "peak rotor speed, rad/s"))


def headline_metrics(frame):
    """The metrics the figure shows: tracking error and peak rotor speed where present, else the final position."""
    chosen = [(c, label) for c, label in HEADLINE if c in frame and frame[c].notna().any()]
    for axis in ("x[1]", "x[2]", "x[3]"):
        name = f"final.vehicle.{axis}"
        if name in frame and len(chosen) < 3:
            chosen.append((name, f"final {axis}, m"))
    return chosen


def sweep_plot(frame, varied, path, title=None):
    """Save a grid of scatter plots (rows: metrics; columns: varied values; colour: the next varied value).

    Failed runs are drawn as red crosses on the x axis of each panel. Returns the path.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = headline_metrics(frame)
    ok = frame[frame["status"] == "ok"]
    failed = frame[frame["status"] != "ok"]
    fig, axes = plt.subplots(
        len(rows), len(varied), figsize=(4.2 * len(varied), 2.8 * len(rows)), squeeze=False, constrained_layout=True
    )
    for j, name in enumerate(varied):
        other = varied[(j + 1) % len(varied)] if len(varied) > 1 else None
        for i, (metric, label) in enumerate(rows):
            ax = axes[i][j]
            if other is None:
                ax.plot(ok[name], ok[metric], "o-", color="C0", markersize=4)
            else:
                points = ax.scatter(ok[name], ok[metric], c=ok[other], cmap="viridis", s=18)
                if i == 0:
                    fig.colorbar(points, ax=ax, label=other)
            if len(failed):
                ax.plot(failed[name], [ax.get_ylim()[0]] * len(failed), "x", color="red", label=f"{len(failed)} failed")
                ax.legend(loc="best", fontsize=8)
            ax.set_ylabel(label if j == 0 else "")
            ax.grid(True, alpha=0.3)
            if i == len(rows) - 1:
                ax.set_xlabel(name)
    fig.suptitle(title or f"sweep: {len(frame)} runs, {len(ok)} ok")
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
