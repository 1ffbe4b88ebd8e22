"""The fit report: accelerometer residuals per log and axis before and after, as a table and figures."""

import numpy as np

from . import model

AXES = ("x", "y", "z")


def accel_rmse(vehicle, values, log):
    """Per-axis accelerometer RMSE (3,) of ``values`` on the flying rows of ``log``, m/s^2."""
    accel, _, _ = model.predict(vehicle, values, log)
    flying = log.flying
    return np.sqrt(np.mean((accel[flying] - log.accel[flying]) ** 2, axis=0))


def residual_table(fit, logs):
    """``[(log, axis, before, after)]``: RMSE with the start values (RotorPy's Crazyflie) and with the fit."""
    before_values = model.as_dict(model.start_vector())
    rows = []
    for log in logs:
        before = accel_rmse(fit.vehicle, before_values, log)
        after = accel_rmse(fit.vehicle, fit.values, log)
        rows += [(log.name, axis, float(b), float(a)) for axis, b, a in zip(AXES, before, after)]
    return rows


def format_table(fit, rows):
    """The parameters (value, standard deviation, unit) and the residual table as text."""
    lines = ["parameter        value          std        unit"]
    for p in model.PARAMETERS:
        flag = "  (at a bound)" if p.name in fit.at_bound else ""
        lines.append(
            f"{p.name:<14} {fit.values[p.name]:>12.5g} {fit.std.get(p.name, float('nan')):>12.3g}  {p.unit}{flag}"
        )
    lines.append("")
    lines.append("accelerometer RMSE, m/s^2 (flying rows)")
    lines.append(f"{'log':<24} axis   before     after")
    for name, axis, before, after in rows:
        lines.append(f"{name:<24} {axis:<4} {before:>8.3f} {after:>9.3f}")
    return "\n".join(lines)


def plot_residuals(rows, path):
    """Bar chart of the per-axis RMSE, before and after, per log; saved to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(dict.fromkeys(r[0] for r in rows))
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8), sharey=False)
    width = 0.38
    for a, (ax, axis) in enumerate(zip(axes, AXES)):
        before = [r[2] for r in rows if r[1] == axis]
        after = [r[3] for r in rows if r[1] == axis]
        x = np.arange(len(names))
        ax.bar(x - width / 2, before, width, label="before (RotorPy's Crazyflie, Forster's PWM map)")
        ax.bar(x + width / 2, after, width, label="after (fitted)")
        ax.set_xticks(x, [n.split("_")[1] if "_" in n else n for n in names], rotation=20)
        ax.set_yscale("log")
        ax.set_title(f"accelerometer {axis}: RMSE, m/s$^2$")
        if a == 0:
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_imu(log, table, path, window=(10.0, 20.0)):
    """The RotorPy paper's Fig. 4 for a real log: simulated vs measured accelerometer and gyroscope.

    The simulated accelerometer is the replay's ``accel``; the gyroscope panel shows the
    measured rates against the motion capture's (the state the replay starts from).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = table["time"]
    pick = (t >= window[0]) & (t <= window[1])
    fig, axes = plt.subplots(2, 3, figsize=(13, 6), sharex=True)
    for i, axis in enumerate(AXES):
        ax = axes[0, i]
        ax.plot(t[pick], table["accel_measured"][pick, i], lw=0.8, label="real (IMU)")
        ax.plot(t[pick], table["accel"][pick, i], lw=0.8, label="simulated (fitted model)")
        ax.set_title(f"accelerometer {axis}, m/s$^2$")
        ax = axes[1, i]
        ax.plot(t[pick], log.gyro[pick, i], lw=0.8, label="real (IMU)")
        ax.plot(t[pick], log.mocap_rates[pick, i], lw=0.8, label="motion capture")
        ax.set_title(f"gyroscope {axis}, rad/s")
        ax.set_xlabel("time, s")
    axes[0, 0].legend(fontsize=7)
    axes[1, 0].legend(fontsize=7)
    fig.suptitle(f"{log.name}: simulated vs real IMU (body frame)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
