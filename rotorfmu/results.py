"""RotorPy's results dict as a pandas DataFrame (RotorPy's ``unpack_sim_data`` columns)."""

import numpy as np

_HEADERS = (
    [
        "time",
        "x",
        "y",
        "z",
        "xdot",
        "ydot",
        "zdot",
        "qx",
        "qy",
        "qz",
        "qw",
        "wx",
        "wy",
        "wz",
        "windx",
        "windy",
        "windz",
    ],
    [
        "xdes",
        "ydes",
        "zdes",
        "xdotdes",
        "ydotdes",
        "zdotdes",
        "xddotdes",
        "yddotdes",
        "zddotdes",
        "xdddotdes",
        "ydddotdes",
        "zdddotdes",
        "xddddotdes",
        "yddddotdes",
        "zddddotdes",
        "yawdes",
        "yawdotdes",
        "ax",
        "ay",
        "az",
        "ax_gt",
        "ay_gt",
        "az_gt",
        "gx",
        "gy",
        "gz",
        "mocap_x",
        "mocap_y",
        "mocap_z",
        "mocap_xdot",
        "mocap_ydot",
        "mocap_zdot",
        "mocap_qx",
        "mocap_qy",
        "mocap_qz",
        "mocap_qw",
        "mocap_wx",
        "mocap_wy",
        "mocap_wz",
    ],
)


def results_to_dataframe(results):
    """One row per sample, RotorPy's columns.

    Parameters
    ----------
    results : dict
        What :meth:`rotorfmu.Environment.run` returns (RotorPy's results dict).

    Returns
    -------
    pandas.DataFrame
        ``time``, the state (``x .. windz``, rotor speeds ``r1 .. rn``), the flat outputs
        (``xdes .. yawdotdes``), the IMU (``ax .. gz``, ``ax_gt ..``), the mocap
        (``mocap_*``), the commands (``r1des .. rndes``, ``thrustdes``, ``qxdes .. qwdes``,
        ``mxdes .. mzdes``), and with an estimator ``xhat_i`` and ``sigma_i`` (3 sigma).
    """
    import pandas as pd

    state, flat, control = results["state"], results["flat"], results["control"]
    imu, imu_gt, mocap = results["imu_measurements"], results["imu_gt"], results["mocap_measurements"]
    n_rotors = state["rotor_speeds"].shape[1]
    col = lambda a: np.asarray(a, dtype=float).reshape(len(results["time"]), -1)  # noqa: E731
    blocks = [
        col(results["time"]),
        state["x"],
        state["v"],
        state["q"],
        state["w"],
        state["wind"],
        state["rotor_speeds"],
        flat["x"],
        flat["x_dot"],
        flat["x_ddot"],
        flat["x_dddot"],
        flat["x_ddddot"],
        col(flat["yaw"]),
        col(flat["yaw_dot"]),
        imu["accel"],
        imu_gt["accel"],
        imu["gyro"],
        mocap["x"],
        mocap["v"],
        mocap["q"],
        mocap["w"],
        control["cmd_motor_speeds"],
        col(control["cmd_thrust"]),
        control["cmd_q"],
        control["cmd_moment"],
    ]
    headers = (
        _HEADERS[0]
        + [f"r{i}" for i in range(1, n_rotors + 1)]
        + _HEADERS[1]
        + [f"r{i}des" for i in range(1, n_rotors + 1)]
        + ["thrustdes", "qxdes", "qydes", "qzdes", "qwdes", "mxdes", "mydes", "mzdes"]
    )
    estimate = results.get("state_estimate") or {}
    filter_state = np.asarray(estimate.get("filter_state", np.zeros((len(results["time"]), 0))))
    if filter_state.ndim == 2 and filter_state.shape[1] > 0:
        covariance = np.asarray(estimate["covariance"])
        blocks += [filter_state, 3 * np.sqrt(np.diagonal(covariance, axis1=1, axis2=2))]
        headers += [f"xhat_{i}" for i in range(filter_state.shape[1])]
        headers += [f"sigma_{i}" for i in range(filter_state.shape[1])]
    return pd.DataFrame(np.hstack([col(b) for b in blocks]), columns=headers)


__all__ = ["results_to_dataframe"]
