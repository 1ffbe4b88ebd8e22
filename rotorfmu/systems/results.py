"""Master results -> RotorPy's results dict, from the recorded-variable list of :mod:`.quadrotor`.

Arrays have RotorPy's shapes: (N, 3) vectors, (N, 4) quaternions, (N, n) rotor
quantities, (N,) scalars, with N = k_end + 1 points at exactly t_k = k / sim_rate.
"""

import numpy as np

from .quadrotor import column_index, command_sizes


def rotorpy_results(values, layout, sim_rate, exit_status, state_estimate):
    """The results dict of a run.

    Parameters
    ----------
    values : numpy.ndarray
        Recorded values, shape (N, columns), columns as :func:`.quadrotor.recorded`.
    layout : rotorfmu.systems.quadrotor.Layout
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
        ``mocap_measurements``, ``state_estimate``, ``exit``, and one entry per further
        sensor (its :attr:`~rotorfmu.systems.components.Sensor.results` key). Commands a
        controller does not produce (a state feedback gives only ``cmd_motor_speeds``)
        are NaN.
    """
    n_points = len(values)
    groups = {"state": {}, "control": {}, "flat": {}}
    for (group, name), columns in column_index(layout).items():
        block = values[:, columns]
        groups.setdefault(group, {})[name] = block[:, 0].copy() if block.shape[1] == 1 else block.copy()
    for base, size in command_sizes(layout.num_rotors).items():
        if base not in groups["control"]:  # a state feedback commands the rotor speeds only
            groups["control"][base] = np.full((n_points,) if size == 1 else (n_points, size), np.nan)
    estimate = groups.pop("state_estimate", None)
    if estimate:
        n = estimate["filter_state"].shape[1]
        state_estimate = {
            "filter_state": estimate["filter_state"],
            "covariance": estimate["covariance"].reshape(n_points, n, n),
        }
    if "mocap_measurements" in groups:  # RotorPy's key order
        groups["mocap_measurements"] = {k: groups["mocap_measurements"][k] for k in ("x", "q", "v", "w")}
    return {
        "time": np.arange(n_points) / float(sim_rate),
        **groups,
        "state_estimate": state_estimate,
        "exit": exit_status,
    }
