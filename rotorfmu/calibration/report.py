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
    """``[(log, axis, before, after)]``: RMSE with the start values (RotorPy's Crazyflie) and with the fit.

    "After" uses each fitted flight's own :data:`.fit.PER_FLIGHT` values (a log the fit
    did not see: the fit's mean).
    """
    before_values = model.as_dict(model.start_vector())
    rows = []
    for log in logs:
        before = accel_rmse(fit.vehicle, before_values, log)
        after = accel_rmse(fit.vehicle, {**fit.values, **fit.flights.get(log.name, {})}, log)
        rows += [(log.name, axis, float(b), float(a)) for axis, b, a in zip(AXES, before, after)]
    return rows


def format_table(fit, rows):
    """The parameters (value, standard deviations, unit), each flight's own and the residual table as text.

    ``std`` is autocorrelation consistent (Newey-West, :mod:`.fit`), ``iid`` the textbook
    one that takes the rows as independent; a per-flight parameter's ``std`` is its spread
    over the flights.
    """
    from .fit import PER_FLIGHT

    lines = ["parameter        value          std          iid        unit"]
    for p in model.PARAMETERS:
        if p.name in fit.held:
            flag = "  (held: rest before takeoff)"
        elif p.name in PER_FLIGHT and fit.flights:
            flag = "  (per flight: mean, spread)"
        else:
            flag = "  (at a bound)" if p.name in fit.at_bound else ""
        lines.append(
            f"{p.name:<14} {fit.values[p.name]:>12.5g} {fit.std.get(p.name, float('nan')):>12.3g}"
            f" {fit.std_iid.get(p.name, float('nan')):>12.3g}  {p.unit}{flag}"
        )
    if fit.flights:
        names = sorted({n for own in fit.flights.values() for n in own}, key=model.NAMES.index)
        lines += ["", f"{'flight':<24} " + " ".join(f"{n:>13}" for n in names)]
        for log, own in fit.flights.items():
            lines.append(f"{log:<24} " + " ".join(f"{own[n]:>13.4g}" for n in names))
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


def moment_correlation(vehicle, values, log, lags=range(-5, 16)):
    """Correlation of the model's roll and pitch moment with the gyroscope's angular acceleration, per lag.

    The moment is the rotors' thrust about the centre of mass with no lag and no delay
    (``tau_m`` and ``pwm_delay`` of ``values`` ignored); the angular acceleration is the
    gyroscope's central difference. A peak at a positive lag of j rows says the PWM
    acts j rows later; a positive peak says the rotor numbering, positions and the body
    frame agree with the IMU's.

    Returns
    -------
    lags : ndarray (L,)
        In rows.
    correlation : ndarray (L, 2)
        Roll and pitch, over the flying rows.
    """
    instant = {**values, "tau_m": 1e-9, "pwm_delay": 0.0}
    theta = np.array([instant[name] for name in model.NAMES])
    commands = np.array(model.command_function(vehicle).map(len(log))(theta, model.drive_data(log))).T
    thrust = vehicle.k_eta * commands**2
    arms = np.array([model.multirotor_params(vehicle, instant).rotor_positions[i] for i in range(vehicle.num_rotors)])
    moment = np.stack([thrust @ arms[:, 1], -thrust @ arms[:, 0]], axis=1)
    accel = np.gradient(log.gyro[:, :2], log.time, axis=0)
    lags = np.asarray(list(lags))
    flying = log.flying
    row = np.arange(len(log))
    out = np.zeros((len(lags), 2))
    for a, lag in enumerate(lags):
        k = np.flatnonzero(flying & (row >= max(lag, 0)) & (row < len(log) + min(lag, 0)))
        for i in range(2):
            out[a, i] = np.corrcoef(moment[k - lag, i], accel[k, i])[0, 1]
    return lags, out
