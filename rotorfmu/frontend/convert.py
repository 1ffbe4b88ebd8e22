"""Master results -> RotorPy's results dict.

Arrays have RotorPy's shapes: (N, 3) vectors, (N, 4) quaternions, (N, n) rotor
quantities, (N,) scalars, with N = k_end + 1 points at exactly t_k = k / sim_rate.
"""

import numpy as np

from .system import column_index


def rotorpy_results(values, layout, sim_rate, exit_status, state_estimate):
    """The results dict of a run.

    Parameters
    ----------
    values : numpy.ndarray
        Recorded values, shape (N, columns), columns as :func:`.system.recorded`.
    layout : Layout
    sim_rate : float
    exit_status : ExitStatus
    state_estimate : dict
        ``filter_state`` and ``covariance`` arrays with N rows, used when the layout
        records no estimator (else the recorded ``filter_state`` (N, n) and
        ``covariance`` (N, n, n)).

    Returns
    -------
    dict
        ``time``, ``state``, ``control``, ``flat``, ``imu_measurements``, ``imu_gt``,
        ``mocap_measurements``, ``state_estimate``, ``exit``.
    """
    index = column_index(layout)
    n_points = len(values)
    groups = {"state": {}, "control": {}, "flat": {}, "imu": {}, "mocap": {}, "state_estimate": {}}
    for (group, name), columns in index.items():
        block = values[:, columns]
        groups[group][name] = block[:, 0].copy() if block.shape[1] == 1 else block.copy()
    imu = groups.pop("imu")
    estimate = groups.pop("state_estimate")
    if estimate:
        n = estimate["filter_state"].shape[1]
        state_estimate = {"filter_state": estimate["filter_state"],
                          "covariance": estimate["covariance"].reshape(n_points, n, n)}
    return {
        "time": np.arange(n_points) / float(sim_rate),
        "state": groups["state"],
        "control": groups["control"],
        "flat": groups["flat"],
        "imu_measurements": {"accel": imu["accel"], "gyro": imu["gyro"]},
        "imu_gt": {"accel": imu["accel_true"], "gyro": imu["gyro_true"]},
        "mocap_measurements": {k: groups["mocap"][k] for k in ("x", "q", "v", "w")},
        "state_estimate": state_estimate,
        "exit": exit_status,
    }
