"""``rotorpy.estimators.wind_ekf``: RotorPy's wind EKF (its arguments, state and model).

The model of :mod:`._rotorpy_wind` with the angles in its EKF order, and RotorPy 3.0.0's
covariance propagation P <- A P A^T + Q with A the Jacobian of the *rates* at the
propagated estimate (not of the Euler step: no identity, no dt). The Jacobians (A, and
H of the measurement) are exact, by central differences; a few of RotorPy's hand-written
entries are not, so the estimates differ slightly from RotorPy's (the wind by about
0.2 m/s after 3 s of hover, ``tests/test_rotorpy_estimators.py``).
``propagation="discrete"`` gives the textbook EKF, F = d(Euler step)/dx at the prior
estimate, which on RotorPy's model (rotor drag unmodelled) drifts in a real flight.
"""

import numpy as np

from . import _rotorpy_wind as model


def jacobian(fn, x, eps=1e-6):
    """d fn / d x by central differences (fn: R^n -> R^m)."""
    columns = []
    for i in range(len(x)):
        step = np.zeros(len(x))
        step[i] = eps * max(1.0, abs(x[i]))
        columns.append((fn(x + step) - fn(x - step)) / (2 * step[i]))
    return np.column_stack(columns)


class WindEKF:
    """RotorPy's ``WindEKF``: xhat = (phi, theta, psi, u, v, w, wind_x, wind_y, wind_z).

    Parameters
    ----------
    quad_params : dict
        ``mass`` and ``c_Dx``, ``c_Dy``, ``c_Dz``.
    Q, R : ndarray, shape (9, 9)
    xhat0 : ndarray, shape (9,)
    P0 : ndarray, shape (9, 9)
    dt : float
        s between predictions.
    propagation : {"rotorpy", "discrete"}
        The covariance propagation (see the module text).
    """

    def __init__(
        self,
        quad_params,
        Q=np.diag(np.concatenate([0.5 * np.ones(3), 0.7 * np.ones(3), 0.1 * np.ones(3)])),
        R=np.diag(
            np.concatenate([0.0005 * np.ones(3), 0.0010 * np.ones(3), np.sqrt(100 / 2) * (0.38**2) * np.ones(3)])
        ),
        xhat0=np.array([0, 0, 0, 0.1, 0.05, 0.02, 1.5, 1.5, 1.5]),
        P0=1 * np.eye(9),
        dt=1 / 100,
        propagation="rotorpy",
    ):
        self.propagation = propagation
        self.mass = float(quad_params["mass"])
        self.k = model.drag_gains(quad_params)
        self.Q, self.R = np.asarray(Q, dtype=float), np.asarray(R, dtype=float)
        self.xhat = np.asarray(xhat0, dtype=float).copy()
        self.P = np.asarray(P0, dtype=float).copy()
        self.dt = float(dt)
        self.innovation = np.zeros(9)

    def process_model(self, xk, uk):
        """One Euler step of the state."""
        return model.process(np.asarray(xk, dtype=float), uk, self.k, self.dt, "ekf")

    def measurement_model(self, xk, uk):
        """The predicted measurement."""
        return model.measurement_model(np.asarray(xk, dtype=float), uk, self.k)

    def propagate(self, ground_truth_state, controller_command):
        """Predict over dt; returns ``{filter_state, covariance}``."""
        uk = model.control_vector(ground_truth_state, controller_command, self.mass)
        if self.propagation == "discrete":
            F = jacobian(lambda x: self.process_model(x, uk), self.xhat)
            self.xhat = self.process_model(self.xhat, uk)
        else:  # RotorPy's: the Jacobian of the rates, at the propagated estimate
            self.xhat = self.process_model(self.xhat, uk)
            F = jacobian(lambda x: (self.process_model(x, uk) - x) / self.dt, self.xhat)
        self.P = F @ self.P @ F.T + self.Q
        return self.pack_results()

    def update(self, ground_truth_state, controller_command, imu_measurement, mocap_measurement):
        """Correct with the mocap and IMU measurement; returns ``{filter_state, covariance}``."""
        uk = model.control_vector(ground_truth_state, controller_command, self.mass)
        H = jacobian(lambda x: self.measurement_model(x, uk), self.xhat)
        S = H @ self.P @ H.T + self.R
        K = np.linalg.solve(S, H @ self.P).T  # P H^T S^-1 (P and S symmetric)
        self.innovation = model.measurement(imu_measurement, mocap_measurement) - self.measurement_model(self.xhat, uk)
        self.xhat = self.xhat + K @ self.innovation
        self.P = (np.eye(len(self.xhat)) - K @ H) @ self.P
        return self.pack_results()

    def step(self, ground_truth_state, controller_command, imu_measurement, mocap_measurement):
        """Propagate, then update; returns ``{filter_state, covariance}``."""
        self.propagate(ground_truth_state, controller_command)
        return self.update(ground_truth_state, controller_command, imu_measurement, mocap_measurement)

    def pack_results(self):
        """``{filter_state, covariance}``."""
        return {"filter_state": self.xhat.copy(), "covariance": self.P.copy()}


__all__ = ["WindEKF"]
