"""The study's summary and its figure: per-axis RMSE box plot with the 0.5 m/s line."""

import textwrap

import numpy as np

AXES = ("x", "y", "z")
THRESHOLD = 0.5


def by_filter(frame, requested="both"):
    """The table with one row per trial and filter: a ``filter="both"`` row becomes an ``ours`` and a ``rotorpy`` row.

    RotorPy's RMSEs (``rotorpy_rmse_*``) move into ``rmse_*`` of its row. A failed trial
    (no ``filter`` of its own) is a failed row of the ``requested`` filter, or of each
    filter when ``requested`` is ``"both"``. Other tables pass unchanged.
    """
    import pandas as pd

    theirs = [f"rotorpy_rmse_{a}" for a in AXES]
    if "filter" in frame:
        frame = frame.assign(filter=frame["filter"].fillna(requested))
    elif requested == "both":
        frame = frame.assign(filter=requested)  # every trial failed: none has a filter of its own
    if "filter" not in frame or requested != "both":
        return frame
    for column in theirs + [f"rmse_{a}" for a in AXES]:
        if column not in frame:
            frame = frame.assign(**{column: float("nan")})
    both = frame["filter"] == "both"
    ours = frame[both].drop(columns=theirs).assign(filter="ours")
    rotorpy = (
        frame[both]
        .drop(columns=[f"rmse_{a}" for a in AXES])
        .rename(columns=dict(zip(theirs, (f"rmse_{a}" for a in AXES))))
        .assign(filter="rotorpy")
    )
    rest = frame[~both].drop(columns=theirs)
    return pd.concat([rest, ours, rotorpy]).sort_values(["seed", "filter"], kind="stable").reset_index(drop=True)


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
    return {
        "trials": n,
        "ok": len(ok),
        "failed": n - len(ok),
        "under": under,
        "fraction_under": under / (3 * n) if n else float("nan"),
        "fraction_under_ok": under / rmse.size if rmse.size else float("nan"),
        "median": dict(zip(AXES, np.median(rmse, axis=0).tolist())) if len(rmse) else {},
        "mean": dict(zip(AXES, np.mean(rmse, axis=0).tolist())) if len(rmse) else {},
    }


def describe(frame, threshold=THRESHOLD):
    """One line: trials, failures, the fraction under ``threshold`` and the medians."""
    s = summary(frame, threshold)
    medians = ", ".join(f"{a} {m:.3f}" for a, m in s["median"].items())
    return (
        f"{s['trials']} trials ({s['ok']} ok, {s['failed']} failed): {s['under']}/{3 * s['trials']} per-axis "
        f"wind RMSEs under {threshold:g} m/s ({100 * s['fraction_under']:.1f} %)"
        + (f"; median RMSE {medians} m/s" if medians else "")
    )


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
    groups = sorted(set(ok["filter"])) if "filter" in ok and len(ok) else [None]
    data, labels = [], []
    for group in groups:
        rows = ok if group is None else ok[ok["filter"] == group]
        for a in AXES:
            values = rows[f"rmse_{a}"].to_numpy(dtype=float) if f"rmse_{a}" in rows else np.zeros(0)
            data.append(values[np.isfinite(values)])
            labels.append(f"wind {a}" if group is None else f"{group}\n{a}")
    fig, ax = plt.subplots(figsize=(6.4 if len(groups) == 1 else 8.0, 4.4))
    if len(ok) and any(len(d) for d in data):
        ax.boxplot(data, tick_labels=labels, widths=0.5, showfliers=False)
        jitter = np.random.default_rng(0)
        colours = ("tab:blue", "tab:orange", "tab:green")
        for i, values in enumerate(data, start=1):
            ax.plot(
                i + 0.28 + 0.06 * jitter.standard_normal(len(values)),
                values,
                ".",
                color=colours[(i - 1) // 3 % 3],
                alpha=0.5,
                markersize=4,
            )
        ax.set_yscale("log")
        ax.set_ylim(top=max(2 * threshold, float(np.max(np.concatenate(data))) * 1.5))
    ax.axhline(threshold, color="tab:red", linestyle="--", label=f"{threshold:g} m/s")
    ax.set_ylabel("RMSE of the wind estimate, m/s")
    ax.set_xlabel("world frame" if groups in ([None], ["ours"]) else "ours: world frame; RotorPy's: body frame")
    vehicle = ", ".join(sorted(set(frame["vehicle"].dropna()))) if "vehicle" in frame else ""
    if groups == [None]:
        default = (
            f"Wind UKF, {vehicle}: {s['trials']} trials, {s['failed']} failed, "
            f"{100 * s['fraction_under']:.1f} % of RMSEs < {threshold:g} m/s"
        )
    else:
        parts = [f"{g} {100 * summary(frame[frame['filter'] == g], threshold)['fraction_under']:.1f} %" for g in groups]
        n = summary(frame[frame["filter"] == groups[0]], threshold)["trials"]
        default = f"Wind UKF, {vehicle}: {n} trials; RMSEs < {threshold:g} m/s: " + ", ".join(parts)
    # a title wider than the figure is wrapped (about 0.6 em per character), not clipped
    width = int(fig.get_figwidth() * 72 / (0.62 * 10))
    ax.set_title("\n".join(textwrap.wrap(title or default, width)), fontsize=10)
    ax.legend(loc="upper left")
    ax.grid(True, which="both", axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
