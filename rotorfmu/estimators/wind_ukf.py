"""``rotorpy.estimators.wind_ukf``: RotorPy's wind UKF (its arguments, state and model), on rotorfmu's UKF.

Not rotorfmu's own wind UKF (:class:`rotorfmu.estimators.WindUKF`, an FMU on the
vehicle's full drag model). This one is RotorPy 3.0.0's: the model of
:mod:`._rotorpy_wind` with the angles in its UKF order, filtered by the scaled-sigma-point
UKF of :mod:`rotorfmu.models.ukf` (the same algorithm as filterpy's, which RotorPy uses).
An :class:`~rotorfmu.Environment` calls :meth:`WindUKF.step` as RotorPy does, on the
recorded flight.
"""

import numpy as np

from ..models import ukf as _ukf
from . import _rotorpy_wind as model


class WindUKF:
    """RotorPy's ``WindUKF``: xhat = (psi, theta, phi, u, v, w, wind_x, wind_y, wind_z).

    Parameters
    ----------
    quad_params : dict
        ``mass`` and ``c_Dx``, ``c_Dy``, ``c_Dz`` (the filter's belief).
    Q, R : ndarray, shape (9, 9)
        Process and measurement noise covariances.
    xhat0 : ndarray, shape (9,)
    P0 : ndarray, shape (9, 9)
    dt : float
        s between predictions (1/sim_rate).
    alpha, beta, kappa : float
        Scaled sigma-point parameters.
    """

    def __init__(
        self,
        quad_params,
        Q=np.diag(np.concatenate([0.05 * np.ones(3), 0.07 * np.ones(3), 0.01 * np.ones(3)])),
        R=np.diag(
            np.concatenate([0.0005 * np.ones(3), 0.0010 * np.ones(3), np.sqrt(100 / 2) * (0.38**2) * np.ones(3)])
        ),
        xhat0=np.array([0, 0, 0, 0.1, 0.05, 0.02, 1.5, 1.5, 1.5]),
        P0=1 * np.eye(9),
        dt=1 / 100,
        alpha=0.1,
        beta=2.0,
        kappa=-1,
    ):
        self.mass = float(quad_params["mass"])
        self.k = model.drag_gains(quad_params)
        self.Q, self.R = np.asarray(Q, dtype=float), np.asarray(R, dtype=float)
        self.xhat = np.asarray(xhat0, dtype=float).copy()
        self.P = np.asarray(P0, dtype=float).copy()
        self.dt = float(dt)
        self.sigma = _ukf.SigmaPoints(len(self.xhat), alpha, beta, kappa)
        self.uk = np.array([model.GRAVITY, 0.0, 0.0, 0.0])

    def f(self, xk, dt=None):
        """The process model: one Euler step."""
        return model.process(np.asarray(xk, dtype=float), self.uk, self.k, self.dt if dt is None else dt, "ukf")

    def h(self, xk):
        """The measurement model."""
        return model.measurement_model(np.asarray(xk, dtype=float), self.uk, self.k)

    def step(self, ground_truth_state, controller_command, imu_measurement, mocap_measurement):
        """Predict over dt and update with the mocap and IMU measurement; returns ``{filter_state, covariance}``."""
        self.uk = model.control_vector(ground_truth_state, controller_command, self.mass)
        z = model.measurement(imu_measurement, mocap_measurement)
        mean, cov, points, _ = _ukf.predict(
            self.sigma, list(self.xhat), self.P.tolist(), lambda p: list(self.f(p)), self.Q.tolist()
        )
        mean, cov, _ = _ukf.update(self.sigma, mean, cov, points, lambda p: list(self.h(p)), list(z), self.R.tolist())
        self.xhat, self.P = np.array(mean), np.array(cov)
        return {"filter_state": self.xhat.copy(), "covariance": self.P.copy()}


__all__ = ["WindUKF"]
