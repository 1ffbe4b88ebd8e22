"""The study across its cells: vehicle x gusts x mismatch x filter, from the studies' CSVs.

A *cell* is one setting of ``rotorfmu montecarlo wind-ukf`` (``--vehicle``, ``--gusts``,
``--mismatch``) and one filter. :func:`collect` reads the studies' CSVs into one
per-trial table of RMSEs (what :data:`STORED` keeps in the repository), :func:`table`
counts each cell as :func:`.report.summary` does, and :func:`figure` draws one box plot
per vehicle that sets the cells side by side.

``python -m rotorfmu.estimation.cells study1.csv study2.csv ... [--out results.csv]``
prints the table as Markdown and rewrites the figures ``docs/img/wind_ukf_cells_<vehicle>.png``.
"""

import argparse
from pathlib import Path

import numpy as np

from .report import AXES, THRESHOLD, by_filter, summary

#: The columns that name a cell.
CELL = ("vehicle", "gusts", "mismatch", "filter")
#: The measured results of the cells (README.md), one row per trial and filter, RMSEs in m/s.
STORED = Path(__file__).with_name("wind_study_results.csv")
#: The ``filter`` of our filter's rows when its calibration took k_eta as given (``--given-thrust``).
GIVEN = "ours-k_eta-given"
GUST_LABELS = {"mil-f-8785c": "MIL-F-8785C gusts", "rotorpy": "RotorPy's gusts"}
FILTER_COLOURS = {"ours": "tab:blue", GIVEN: "tab:gray", "rotorpy": "tab:orange"}
FILTER_NAMES = {"ours": "ours", GIVEN: "ours, k_η given", "rotorpy": "RotorPy's WindUKF"}


def collect(paths):
    """The per-trial RMSEs of the studies in ``paths`` (their CSVs), one row per trial and filter.

    A failed trial keeps its row (``status`` "failed", NaN RMSEs) in each filter's cell.
    Our filter's rows of a study whose calibration took k_eta as given (no ``fit_thrust``,
    or false) are filter :data:`GIVEN`. The RMSEs are rounded to 4 significant digits,
    which changes no count under 0.5 m/s.

    Returns
    -------
    pandas.DataFrame
        :data:`CELL`, ``seed``, ``status``, ``rmse_x``, ``rmse_y``, ``rmse_z``, sorted.
    """
    import pandas as pd

    frames = []
    for path in paths:
        frame = pd.read_csv(path)
        setting = frame[frame["status"] == "ok"].iloc[0] if (frame["status"] == "ok").any() else None
        known = set(frame["filter"].dropna()) if "filter" in frame else set()
        frame = by_filter(frame, known.pop() if len(known) == 1 and "both" not in known else "both")
        fitted = "fit_thrust" in frame and frame["fit_thrust"].dropna().astype(str).eq("True").any()
        if not fitted:
            frame.loc[frame["filter"] == "ours", "filter"] = GIVEN
        for column in ("vehicle", "gusts", "mismatch"):
            if setting is not None:
                frame[column] = frame[column].fillna(setting[column])
        frames.append(frame)
    rows = pd.concat(frames, ignore_index=True)
    columns = [*CELL, "seed", "status", *(f"rmse_{a}" for a in AXES)]
    rows = rows[columns].copy()
    for a in AXES:
        rows[f"rmse_{a}"] = rows[f"rmse_{a}"].map(lambda v: float(f"{v:.4g}") if np.isfinite(v) else np.nan)
    return rows.sort_values(list(CELL) + ["seed"], kind="stable").reset_index(drop=True)


def stored():
    """The measured cells of README.md (:data:`STORED`), as :func:`collect` returns them."""
    import pandas as pd

    return pd.read_csv(STORED)


def table(rows, threshold=THRESHOLD):
    """One row per cell: trials, failed, RMSEs under ``threshold``, the fraction, medians and worst per axis.

    Counted as :func:`.report.summary` counts: a failed trial is three RMSEs not under.
    """
    import pandas as pd

    out = []
    for key, cell in rows.groupby(list(CELL), sort=True):
        s = summary(cell, threshold)
        ok = cell[cell["status"] == "ok"]
        worst = {a: float(ok[f"rmse_{a}"].max()) if len(ok) else np.nan for a in AXES}
        out.append(
            {
                **dict(zip(CELL, key)),
                "trials": s["trials"],
                "failed": s["failed"],
                "under": s["under"],
                "fraction_under": s["fraction_under"],
                **{f"median_{a}": s["median"].get(a, np.nan) for a in AXES},
                **{f"worst_{a}": worst[a] for a in AXES},
            }
        )
    return pd.DataFrame(out)


def markdown(cells):
    """The table of :func:`table` as Markdown, ours and RotorPy's filter side by side per setting.

    A :data:`GIVEN` cell, where measured, is a column of its fraction only.
    """

    def cell_text(row):
        medians = ", ".join(_figure(row[f"median_{a}"]) for a in AXES)
        worst = ", ".join(_figure(row[f"worst_{a}"]) for a in AXES)
        failed = f"; {row['failed']} failed" if row["failed"] else ""
        return (
            f"{row['under']}/{3 * row['trials']} = {100 * row['fraction_under']:.1f} % "
            f"(median {medians}; worst {worst}{failed})"
        )

    given = GIVEN in set(cells["filter"])
    lines = [
        "| vehicle | gusts | mismatch | ours | RotorPy's `WindUKF` (same flights) |"
        + (" ours, k_η given |" if given else ""),
        "|---|---|---|---|---|" + ("---|" if given else ""),
    ]
    for (vehicle, gusts, mismatch), setting in cells.groupby(["vehicle", "gusts", "mismatch"], sort=True):
        by = {row["filter"]: cell_text(row) for _, row in setting.iterrows()}
        level = f"{mismatch:.2f}" if mismatch else "0"
        line = f"| {vehicle} | {gusts} | {level} | {by.get('ours', '')} | {by.get('rotorpy', '')} |"
        if given:
            old = setting[setting["filter"] == GIVEN]
            line += f" {100 * old['fraction_under'].iloc[0]:.1f} % |" if len(old) else " |"
        lines.append(line)
    return "\n".join(lines)


def _figure(value):
    """Two significant digits, and one decimal from 1 on (2.0, not 2)."""
    return f"{value:.1f}" if abs(value) >= 1 else f"{value:.2g}"


def figure(rows, vehicle, path, threshold=THRESHOLD):
    """Save the box plots of ``vehicle``'s cells as ``path``: one panel per gust model.

    In a panel, each mismatch level is a group of six boxes, ours (world x, y, z) and
    RotorPy's filter (body x, y, z), over the ok trials; the fraction under
    ``threshold`` of each cell (failed trials counted as misses) is written above it.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    mine = rows[rows["vehicle"] == vehicle]
    gusts = [g for g in GUST_LABELS if g in set(mine["gusts"])]
    filters = [f for f in FILTER_COLOURS if f in set(mine["filter"])]
    size = (4.0 + 3.0 * len(filters), 3.6 * len(gusts))
    fig, axes = plt.subplots(len(gusts), 1, figsize=size, sharey=True, squeeze=False)
    top = 2 * threshold
    levels = sorted(set(mine["mismatch"]))
    for ax, gust in zip(axes[:, 0], gusts):
        panel = mine[mine["gusts"] == gust]
        ticks, labels = [], []
        for g, level in enumerate(levels):
            base = g * (3 * len(filters) + 1.5)
            for f, name in enumerate(filters):
                cell = panel[(panel["mismatch"] == level) & (panel["filter"] == name)]
                ok = cell[cell["status"] == "ok"]
                positions = base + 3 * f + np.arange(3)
                data = [ok[f"rmse_{a}"].dropna().to_numpy(float) for a in AXES]
                if not len(cell):
                    continue
                box = ax.boxplot(
                    data, positions=positions, widths=0.6, showfliers=False, patch_artist=True, manage_ticks=False
                )
                for patch in box["boxes"]:
                    patch.set(facecolor=FILTER_COLOURS[name], alpha=0.35)
                for median in box["medians"]:
                    median.set(color="black")
                jitter = np.random.default_rng(g)
                for p, values in zip(positions, data):
                    x = p + 0.08 * jitter.standard_normal(len(values))
                    ax.plot(x, values, ".", color=FILTER_COLOURS[name], markersize=2.5, alpha=0.6)
                    if len(values):
                        top = max(top, float(values.max()) * 1.5)
                fraction = summary(cell, threshold)["fraction_under"]
                ax.text(
                    positions[1],
                    1.0,
                    f"{100 * fraction:.1f} %",
                    transform=ax.get_xaxis_transform(),
                    ha="center",
                    va="bottom",
                    fontsize=8,
                    color=FILTER_COLOURS[name],
                )
                ticks.extend(positions)
                labels.extend(AXES)
            ax.text(
                base + 1.5 * len(filters) - 0.5,
                -0.16,
                f"mismatch {level:.2f}" if level else "mismatch 0",
                transform=ax.get_xaxis_transform(),
                ha="center",
                va="top",
                fontsize=9,
            )
        ax.set_xticks(ticks, labels, fontsize=8)
        ax.set_xlim(-1, (len(levels) - 1) * (3 * len(filters) + 1.5) + 3 * len(filters))
        ax.axhline(threshold, color="tab:red", linestyle="--", linewidth=1)
        ax.set_yscale("log")
        ax.set_ylabel("wind RMSE, m/s")
        ax.set_title(GUST_LABELS[gust], fontsize=10, loc="left", pad=14)
        ax.grid(True, which="both", axis="y", alpha=0.3)
    for ax in axes[:, 0]:
        ax.set_ylim(top=top)
    handles = [Patch(facecolor=FILTER_COLOURS[f], alpha=0.35, edgecolor="black") for f in filters]
    names = {f: FILTER_NAMES[f] + (" (body x, y, z)" if f == "rotorpy" else " (world x, y, z)") for f in filters}
    handles.append(plt.Line2D([], [], color="tab:red", linestyle="--"))
    labels = [names[f] for f in filters] + [f"{threshold:g} m/s"]
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    n = int(mine.groupby(list(CELL)).size().max())
    fig.suptitle(
        f"Wind UKF, {vehicle}: {n} trials per cell; % = RMSEs < {threshold:g} m/s", x=0.01, ha="left", fontsize=10
    )
    fig.tight_layout(h_pad=2.0, rect=(0, 0.035, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv=None):
    """The command line: ``python -m rotorfmu.estimation.cells [CSV [CSV]] [--out results.csv] [--img DIR]``."""
    parser = argparse.ArgumentParser(prog="python -m rotorfmu.estimation.cells", description=__doc__.split("\n")[0])
    parser.add_argument("csv", nargs="*", help="the studies' CSVs (default: the stored results)")
    parser.add_argument("--out", help="write the per-trial table here (e.g. the stored results)")
    parser.add_argument("--img", default="docs/img", help="folder of the figures (default docs/img)")
    args = parser.parse_args(argv)
    rows = collect(args.csv) if args.csv else stored()
    if args.out:
        rows.to_csv(args.out, index=False)
    print(markdown(table(rows)))
    for vehicle in sorted(set(rows["vehicle"])):
        print(figure(rows, vehicle, Path(args.img) / f"wind_ukf_cells_{vehicle}.png"))


if __name__ == "__main__":
    main()
