"""How the modes move with forward speed: trim, linearise and track each eigenvalue.

Sorting the eigenvalues at each speed mixes modes up where two cross. :func:`sweep`
tracks them by continuity instead: the eigenvalues at each speed are matched to
those at the previous one by the assignment (scipy's ``linear_sum_assignment``) that
moves them least and keeps the same states taking part (participation factors, the
products of left and right eigenvectors). Each track keeps the label its
mode had at the first speed, and each row also carries the label at its own speed.
"""

import math
import warnings

import numpy as np
import pandas as pd
import scipy.linalg
from scipy.optimize import linear_sum_assignment

from .analysis import modes
from .linearize import linearize
from .trim import TrimError, trim


def _labelled(sys):
    """Eigenvalues of sys (with conjugates), their participation vectors and mode labels."""
    found = modes(sys)
    lam, left, right = scipy.linalg.eig(np.asarray(sys.A, dtype=float), left=True, right=True)
    share = np.abs(left.conj() * right).T  # participation factors, one row per eigenvalue
    share /= np.maximum(share.sum(axis=1, keepdims=True), 1e-300)
    labels = []
    for z in lam:
        best = min(found, key=lambda m: min(abs(z - m.eigenvalue), abs(z - np.conj(m.eigenvalue))))
        labels.append(best.label)
    return lam, share, labels


def _matching(previous, lam, previous_share, share):
    """The order of ``lam`` that continues ``previous``: least eigenvalue movement, and
    among equal movements the same states taking part (two modes of different states
    can cross on the real axis, where the eigenvalues alone cannot tell them apart)."""
    scale = 1.0 + np.abs(previous)[:, None] + np.abs(lam)[None, :]
    cost = np.abs(previous[:, None] - lam[None, :]) / scale + (1.0 - previous_share @ share.T)
    return linear_sum_assignment(cost)[1]


def sweep(vehicle, speeds, wind=(0.0, 0.0, 0.0), direction=(1.0, 0.0, 0.0), *, yaw=0.0, motors=True):
    """The modes of ``vehicle`` trimmed at each forward speed, tracked by continuity.

    Parameters
    ----------
    vehicle : str or dict
    speeds : sequence of float
        Ground speeds along ``direction``, m/s, in the order to track them (usually increasing).
    wind : 3-sequence, optional
        Steady world wind, m/s, the same at every speed.
    direction : 3-sequence, optional
        Direction of flight in the world frame (normalised; default +x).
    yaw : float, optional
        Heading, rad.
    motors : bool, optional
        16-state model (default) or 12-state.

    Returns
    -------
    pandas.DataFrame
        One row per speed and mode (a complex pair once, with Im > 0): ``speed``,
        ``track`` (integer, the same mode at every speed), ``mode`` (the track's label
        at the first speed), ``label`` (at this speed), ``real``, ``imag`` (rad/s),
        ``natural_frequency`` (rad/s), ``damping`` (NaN for an integrator),
        ``time_constant`` (s, inf for an integrator), ``roll_deg``, ``pitch_deg`` and ``mean_rotor_speed``
        of the trim. Speeds without a trim are left out with a warning.

    Examples
    --------
    >>> from rotorfmu.linear.analysis import sweep
    >>> table = sweep("hummingbird", [0, 2, 4])
    >>> len(table) >= 3 * 10, sorted(table.speed.unique().tolist())
    (True, [0.0, 2.0, 4.0])
    """
    direction = np.asarray(direction, dtype=float)
    if direction.shape != (3,) or not np.linalg.norm(direction) > 0:
        raise ValueError(f"direction = {direction!r} is not a non-zero 3-vector")
    direction = direction / np.linalg.norm(direction)
    rows, previous, previous_share, names, skipped = [], None, None, None, []
    for speed in speeds:
        speed = float(speed)
        try:
            op = trim(vehicle, velocity=tuple(speed * direction), wind=tuple(wind), yaw=yaw)
        except TrimError as error:
            skipped.append((speed, str(error)))
            continue
        lam, share, labels = _labelled(linearize(vehicle, op, motors=motors))
        if previous is None:
            order = np.arange(len(lam))
            names = [labels[i] for i in order]
        else:
            order = _matching(previous, lam, previous_share, share)
        lam, share = lam[order], share[order]
        labels = [labels[i] for i in order]
        previous, previous_share = lam, share
        scale = max(1.0, float(np.max(np.abs(lam))))
        for track, (s, label) in enumerate(zip(lam, labels)):
            if s.imag < -1e-9 * scale:
                continue
            pair = abs(s.imag) > 1e-9 * scale
            integrator = abs(s) < 1e-7
            wn = abs(s)
            rows.append(
                {
                    "speed": speed,
                    "track": track,
                    "mode": names[track],
                    "label": label,
                    "real": 0.0 if integrator else float(s.real),
                    "imag": float(s.imag) if pair else 0.0,
                    "natural_frequency": 0.0 if integrator else float(wn),
                    "damping": math.nan if integrator else float(-s.real / wn),
                    "time_constant": math.inf if integrator or s.real == 0 else float(-1.0 / s.real),
                    "roll_deg": math.degrees(op.roll),
                    "pitch_deg": math.degrees(op.pitch),
                    "mean_rotor_speed": float(np.mean(op.rotor_speeds)),
                }
            )
    if skipped:
        warnings.warn(
            f"sweep: no trim at {len(skipped)} speed(s) {[s for s, _ in skipped]} m/s, left out; "
            f"first: {skipped[0][1]}",
            stacklevel=2,
        )
    return pd.DataFrame(rows)


def plot_sweep(table, exclude=("motor lag",), title=None):
    """The tracked modes against speed: the real part of each, and the locus of any complex ones.

    Parameters
    ----------
    table : pandas.DataFrame
        From :func:`sweep`.
    exclude : sequence of str
        Leave out tracks whose label contains any of these (default the fast motor
        poles, which squash the rest of the plot).
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
        One panel (Re s against speed, integrators as the line at 0) and, if a mode is
        oscillatory, a second with its locus in the s-plane.
    """
    import matplotlib.pyplot as plt

    shown = table[~table["mode"].apply(lambda m: any(e in m for e in exclude))]
    complex_tracks = sorted(shown.loc[shown["imag"].abs() > 0, "track"].unique())
    fig, axes = plt.subplots(1, 2 if complex_tracks else 1, figsize=(11 if complex_tracks else 8, 4.4), squeeze=False)
    ax = axes[0]
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    seen = {}
    for track, rows in shown.groupby("track"):
        rows = rows.sort_values("speed")
        label = rows["mode"].iloc[0]
        key = (label, round(float(rows["real"].iloc[0]), 6))
        first = key not in seen
        colour = seen.setdefault(key, colours[len(seen) % len(colours)])
        pair = rows["imag"].abs().max() > 0
        legend = f"{label}{' (complex pair)' if pair else ''}" if first else None
        ax[0].plot(rows["speed"], rows["real"], "o-", ms=3, color=colour, label=legend)
        if track in complex_tracks:
            ax[1].plot(rows["real"], rows["imag"], "o-", ms=3, color=colour)
            ax[1].plot(rows["real"].iloc[-1], rows["imag"].iloc[-1], "s", ms=6, color=colour)
    ax[0].axhline(0.0, color="k", lw=0.6)
    ax[0].set_xlabel("forward speed (m/s)")
    ax[0].set_ylabel("Re s (1/s)   (0: integrator)")
    ax[0].set_title("real part of each mode, tracked by continuity")
    ax[0].legend(
        fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), title="mode at the first speed", title_fontsize=7
    )
    if complex_tracks:
        ax[1].axvline(0.0, color="k", lw=0.6)
        ax[1].set_xlabel("Re s (1/s)")
        ax[1].set_ylabel("Im s (rad/s)")
        ax[1].set_title("oscillatory modes in the s-plane (square: last speed)")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig
