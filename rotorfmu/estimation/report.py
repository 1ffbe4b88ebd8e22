"""The study's summary and its figure: per-axis RMSE box plot with the 0.5 m/s line."""

import numpy as np

AXES = ("x", "y", "z")
THRESHOLD = 0.5


def summary(frame, threshold=THRESHOLD):
    """Counts and the fraction of per-axis RMSEs under ``threshold``.

    A failed trial counts as three RMSEs not under the threshold in ``fraction_under``;
    ``fraction_under_ok`` counts the trials that ran only.

    Returns
    -------
    dict
        ``trials``, ``ok``, ``failed``, ``under`` (count), ``fraction_under``,
        ``fraction_under_ok``, ``median`` and ``mean`` per axis (m/s, ok trials).
    """
    ok = frame[frame["status"] == "ok"] if len(frame) else frame
    rmse = ok[[f"rmse_{a}" for a in AXES]].to_numpy(dtype=float) if len(ok) else np.zeros((0, 3))
    under = int(np.sum(rmse < threshold))
    n = len(frame)
    return {"trials": n, "ok": len(ok), "failed": n - len(ok), "under": under,
            "fraction_under": under / (3 * n) if n else float("nan"),
            "fraction_under_ok": under / rmse.size if rmse.size else float("nan"),
            "median": dict(zip(AXES, np.median(rmse, axis=0).tolist())) if len(rmse) else {},
            "mean": dict(zip(AXES, np.mean(rmse, axis=0).tolist())) if len(rmse) else {}}


def describe(frame, threshold=THRESHOLD):
    """One line: trials, failures, the fraction under ``threshold`` and the medians."""
    s = summary(frame, threshold)
    medians = ", ".join(f"{a} {m:.3f}" for a, m in s["median"].items())
    return (f"{s['trials']} trials ({s['ok']} ok, {s['failed']} failed): {s['under']}/{3 * s['trials']} per-axis "
            f"wind RMSEs under {threshold:g} m/s ({100 * s['fraction_under']:.1f} %)"
            + (f"; median RMSE {medians} m/s" if medians else ""))


def box_plot(frame, path, threshold=THRESHOLD, title=None):
    """Save the box plot of the per-axis wind RMSE (world frame) of the ok trials as ``path``.

    The y axis is logarithmic so that the 0.5 m/s line and small RMSEs both show;
    each trial is a dot beside its box.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    s = summary(frame, threshold)
    ok = frame[frame["status"] == "ok"]
    data = [ok[f"rmse_{a}"].to_numpy(dtype=float) for a in AXES]
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    if len(ok):
        ax.boxplot(data, tick_labels=[f"wind {a}" for a in AXES], widths=0.5, showfliers=False)
        jitter = np.random.default_rng(0)
        for i, values in enumerate(data, start=1):
            ax.plot(i + 0.28 + 0.06 * jitter.standard_normal(len(values)), values, ".", color="tab:blue", alpha=0.5,
                    markersize=4)
        ax.set_yscale("log")
        ax.set_ylim(top=max(2 * threshold, float(np.max(np.concatenate(data))) * 1.5))
    ax.axhline(threshold, color="tab:red", linestyle="--", label=f"{threshold:g} m/s")
    ax.set_ylabel("RMSE of the wind estimate, m/s (world frame)")
    vehicle = ", ".join(sorted(set(frame["vehicle"].dropna()))) if "vehicle" in frame else ""
    ax.set_title(title or f"Wind UKF, {vehicle}: {s['trials']} trials, {s['failed']} failed, "
                          f"{100 * s['fraction_under']:.1f} % of RMSEs < {threshold:g} m/s", fontsize=10)
    ax.legend(loc="upper left")
    ax.grid(True, which="both", axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
