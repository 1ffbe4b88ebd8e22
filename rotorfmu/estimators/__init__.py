"""Estimators for :class:`rotorfmu.Environment`.

With the null estimator ``results['state_estimate']`` holds empty ``filter_state`` and
``covariance`` arrays of shape (N, 0), as RotorPy's. :class:`WindUKF` adds the
``estimator`` component (the WindUKF FMU) to the system: it reads the mocap attitude,
body rates and velocity (or the true state), the IMU accelerometer and the motors'
rotor speeds, and fills ``filter_state`` (N, 6) = (v, wind) in the world frame and
``covariance`` (N, 6, 6). The extension point is :meth:`NullEstimator.fmu_component`:
an estimator returns the component it adds to the system (None for none).

Any other object with RotorPy's ``step(ground_truth_state, controller_command,
imu_measurement, mocap_measurement)`` (RotorPy's ``WindUKF`` and ``WindEKF``, ours of
:mod:`.wind_ukf` and :mod:`.wind_ekf`, a user's) is wrapped in a :class:`StepEstimator`
and runs during the flight as in-process components of the master, on RotorPy's
schedule (:mod:`.online`).
"""

import numpy as np

from ..errors import UserError
from ..frontend.arguments import flag, indexed, number, vector
from ..frontend.vehicle import checked_params
from ..models.wind_estimation import TUNING
from ..parameters.fmu_parameters import estimator as estimator_parameters


class NullEstimator:
    """The estimator that estimates nothing (RotorPy's default)."""

    component = None

    def fmu_component(self):
        """The FMU component this estimator adds to the system: None."""
        return None

    def state_estimate(self, n_points):
        """``{'filter_state': (N, 0), 'covariance': (N, 0)}``."""
        return {"filter_state": np.zeros((n_points, 0)), "covariance": np.zeros((n_points, 0))}


class WindUKF:
    """rotorfmu's wind UKF: (v, wind) in the world frame on the vehicle's own drag model.

    Unlike RotorPy's ``WindUKF`` (Euler angles, body velocity and wind, parasitic drag
    only), the process model is the vehicle's translational dynamics with parasitic
    drag c_D, rotor drag k_d, k_z and translational lift k_h (:mod:`rotorfmu.models.wind_estimation`),
    so the wind is observable on the Crazyflie too. See ``rotorfmu/estimation/README.md``.

    Parameters
    ----------
    quad_params : dict
        The vehicle as the filter believes it to be: mass, geometry, k_eta and the drag
        coefficients (e.g. from :func:`rotorfmu.estimation.calibrate`).
    Q_velocity, Q_wind : float
        Process noise variances per 1/sim_rate step of each velocity and wind component.
    R_velocity, R_accel : float
        Measurement noise variances: mocap velocity (m2/s2), accelerometer (m2/s4).
    wind0 : array_like, shape (3,)
        Initial wind estimate, world frame, m/s.
    P0_velocity, P0_wind : float
        Initial variances.
    alpha, beta, kappa : float
        Scaled sigma-point parameters.
    use_mocap : bool
        Read attitude, body rates and velocity from the mocap (default) or from the
        vehicle's true state.
    """

    component = "estimator"

    def __init__(
        self,
        quad_params,
        Q_velocity=TUNING["Q_velocity"],
        Q_wind=TUNING["Q_wind"],
        R_velocity=TUNING["R_velocity"],
        R_accel=TUNING["R_accel"],
        wind0=(0.0, 0.0, 0.0),
        P0_velocity=TUNING["P0_velocity"],
        P0_wind=TUNING["P0_wind"],
        alpha=TUNING["alpha"],
        beta=TUNING["beta"],
        kappa=TUNING["kappa"],
        use_mocap=True,
    ):
        self.quad_params = checked_params(quad_params, "WindUKF")
        self.num_rotors = int(self.quad_params["num_rotors"])
        self.tuning = {
            name: number(value, f"WindUKF {name}", positive=True)
            for name, value in (
                ("Q_velocity", Q_velocity),
                ("Q_wind", Q_wind),
                ("R_velocity", R_velocity),
                ("R_accel", R_accel),
                ("P0_velocity", P0_velocity),
                ("P0_wind", P0_wind),
                ("alpha", alpha),
            )
        }
        self.tuning["beta"] = number(beta, "WindUKF beta")
        self.tuning["kappa"] = number(kappa, "WindUKF kappa")
        if alpha**2 * (6 + kappa) <= 0:
            raise UserError(f"WindUKF kappa = {kappa!r} violates alpha^2 (6 + kappa) > 0")
        self.wind0 = np.array(vector(wind0, 3, "WindUKF wind0"))
        self.use_mocap = flag(use_mocap, "WindUKF use_mocap")
        self.measurements = "mocap" if self.use_mocap else "state"

    def fmu_component(self):
        """The FMU component this estimator adds: ``"estimator"``."""
        return self.component

    def state_estimate(self, n_points):
        """Placeholder arrays; a run replaces them by the recorded (N, 6) and (N, 6, 6) estimates."""
        return NullEstimator().state_estimate(n_points)

    def fmu_parameters(self):
        """The WindUKF FMU's parameters, ``{name: value}``."""
        return {**estimator_parameters(self.quad_params), **self.tuning, **indexed("wind0", self.wind0)}


class StepEstimator:
    """A RotorPy-style estimator (``step(state, control, imu, mocap)`` -> dict), run during the flight.

    In an :class:`~rotorfmu.Environment` the object runs online, in the master's process
    (:mod:`rotorfmu.estimators.online`), on RotorPy's schedule: ``step(state_0,
    control_0, imu_0, mocap_0)`` at t_0, then at each t_k ``step(state_k, control_k-1,
    imu_k-1, mocap_k)`` before the controller's update at t_k, so a user-written
    controller holding the estimator reads the estimate of t_k, as in RotorPy. The dicts
    it returns are stacked into ``results['state_estimate']`` as RotorPy's
    ``merge_dicts`` does. :meth:`replay` makes the same calls over a recorded flight
    afterwards (RotorPy never feeds an estimate back into the flight, so the estimates
    are the same).

    Parameters
    ----------
    obj : object
        The user's estimator (e.g. :class:`rotorfmu.estimators.wind_ukf.WindUKF`).
    online : bool
        Run it during the flight (default), or with False over the recorded flight
        afterwards (:meth:`replay`).
    """

    component = None

    def __init__(self, obj, online=True):
        self.obj = obj
        self.online = flag(online, "StepEstimator online")

    def fmu_component(self):
        """No FMU component: None."""
        return None

    def state_estimate(self, n_points):
        """Placeholder arrays, replaced by the estimates of the run."""
        return NullEstimator().state_estimate(n_points)

    def in_process(self, layout, control_keys=None):
        """The :class:`~rotorfmu.estimators.online.OnlineEstimator` running ``obj`` in a run of ``layout``."""
        from .online import OnlineEstimator

        return OnlineEstimator(self.obj, layout, control_keys)

    def replay(self, result):
        """``{key: (N, ...) array}``: the estimator's outputs over ``result`` (RotorPy's results dict).

        The calls of a run, made afterwards on the recorded samples: ``step(state_0,
        control_0, imu_0, mocap_0)``, then ``step(state_k, control_k-1, imu_k-1, mocap_k)``.
        """
        from .online import stack

        n = len(result["time"])

        def sample(group, k):
            return {key: np.array(value[k]) for key, value in group.items()}

        outputs = []
        for k in range(n):
            j = max(k - 1, 0)  # the command and IMU sample of the step that led to k (k = 0: the first)
            outputs.append(
                self.obj.step(
                    sample(result["state"], k),
                    sample(result["control"], j),
                    sample(result["imu_measurements"], j),
                    sample(result["mocap_measurements"], k),
                )
            )
        return stack(outputs)


def resolve(estimator):
    """The estimator to use for ``estimator=``: None, a null estimator, a :class:`WindUKF`, or an object with
    RotorPy's ``step`` (wrapped in a :class:`StepEstimator`); else a UserError."""
    if isinstance(estimator, (WindUKF, StepEstimator)):
        return estimator
    if estimator is None or isinstance(estimator, NullEstimator):
        return estimator or NullEstimator()
    if type(estimator).__name__ == "NullEstimator":  # rotorpy.estimators.nullestimator.NullEstimator
        return NullEstimator()
    if callable(getattr(estimator, "step", None)):
        return StepEstimator(estimator)
    raise UserError(
        f"estimator={type(estimator).__name__}: expected None, a NullEstimator, "
        "rotorfmu.estimators.WindUKF(quad_params) or an object with RotorPy's "
        "step(state, control, imu_measurement, mocap_measurement)"
    )


__all__ = ["NullEstimator", "WindUKF", "StepEstimator"]
