"""RotorPy's IMU and motion capture, as descriptions of the ``IMU`` and ``Mocap`` FMUs.

Same names and constructor arguments as ``rotorpy.sensors``::

    from rotorfmu.sensors import Imu, MotionCapture

A noise density N (unit/sqrt(Hz)) at the sampling rate f_s gives a per-sample standard
deviation N sqrt(f_s/2), as in RotorPy. Deliberate differences from RotorPy 3.0.0
(:mod:`rotorfmu.models.imu`): the IMU works in the body frame throughout, so the lever
arm ``p_BS`` is used consistently with the body rates, the gyro is rotated by ``R_BS``
like the accelerometer, and each bias walks once per sample (RotorPy: twice per step,
by N(0, rw)/sqrt(f_s/2)); the noise comes from each FMU's own seeded generator.
"""

import numpy as np

from ..frontend.arguments import flag, indexed, indexed_matrix, matrix, number, vector
from ..systems.quadrotor import IMU_DEFAULTS

# RotorPy's Imu defaults, the densities of the default system (rotorfmu.systems.quadrotor)
_ACCEL = {
    "initial_bias": np.array([0.0, 0.0, 0.0]),
    "noise_density": IMU_DEFAULTS["accel_noise_density"]
    * np.ones(
        3,
    ),
    "random_walk": np.zeros(
        3,
    ),
}
_GYRO = {
    "initial_bias": np.array([0.0, 0.0, 0.0]),
    "noise_density": IMU_DEFAULTS["gyro_noise_density"]
    * np.ones(
        3,
    ),
    "random_walk": np.zeros(
        3,
    ),
}
_MOCAP = {
    "pos_noise_density": 0.0005 * np.ones((3,)),
    "vel_noise_density": 0.005 * np.ones((3,)),
    "att_noise_density": 0.0005 * np.ones((3,)),
    "rate_noise_density": 0.0005 * np.ones((3,)),
    "vel_artifact_max": 5,
    "vel_artifact_prob": 0.001,
    "rate_artifact_max": 1,
    "rate_artifact_prob": 0.0002,
}


def _get(params, key, owner):
    from ..errors import UserError

    try:
        return params[key]
    except (KeyError, TypeError):
        raise UserError(f"{owner} needs the key {key!r}") from None


class Imu:
    """Accelerometer (specific force) and gyroscope with white noise and bias random walk.

    Parameters
    ----------
    accelerometer_params, gyroscope_params : dict
        Keys ``initial_bias``, ``noise_density``, ``random_walk`` (arrays of 3).
    R_BS : array_like, shape (3, 3)
        Sensor axes in body coordinates.
    p_BS : array_like, shape (3,)
        Sensor position in the body frame, m.
    sampling_rate : float
        Hz.
    gravity_vector : array_like, shape (3,)
        World frame, m/s^2.
    """

    component = "imu"

    def __init__(
        self,
        accelerometer_params=_ACCEL,
        gyroscope_params=_GYRO,
        R_BS=np.eye(3),
        p_BS=np.zeros(
            3,
        ),
        sampling_rate=500,
        gravity_vector=np.array([0, 0, -9.81]),
    ):
        a, g = accelerometer_params, gyroscope_params
        self.accel_bias = np.array(
            vector(_get(a, "initial_bias", "accelerometer_params"), 3, "accelerometer initial_bias")
        )
        self.accel_variance = np.array(
            vector(_get(a, "noise_density", "accelerometer_params"), 3, "accelerometer noise_density", nonnegative=True)
        )
        self.accel_random_walk = np.array(
            vector(_get(a, "random_walk", "accelerometer_params"), 3, "accelerometer random_walk", nonnegative=True)
        )
        self.gyro_bias = np.array(vector(_get(g, "initial_bias", "gyroscope_params"), 3, "gyroscope initial_bias"))
        self.gyro_variance = np.array(
            vector(_get(g, "noise_density", "gyroscope_params"), 3, "gyroscope noise_density", nonnegative=True)
        )
        self.gyro_random_walk = np.array(
            vector(_get(g, "random_walk", "gyroscope_params"), 3, "gyroscope random_walk", nonnegative=True)
        )
        self.R_BS = np.array(matrix(R_BS, 3, 3, "Imu R_BS"))
        self.p_BS = np.array(vector(p_BS, 3, "Imu p_BS"))
        self.sampling_rate = number(sampling_rate, "Imu sampling_rate", positive=True)
        self.gravity_vector = np.array(vector(gravity_vector, 3, "Imu gravity_vector"))

    def fmu_parameters(self):
        """The IMU FMU's parameters, ``{name: value}``."""
        return {
            "sampling_rate": self.sampling_rate,
            **indexed("accel_noise_density", self.accel_variance),
            **indexed("accel_random_walk", self.accel_random_walk),
            **indexed("accel_bias0", self.accel_bias),
            **indexed("gyro_noise_density", self.gyro_variance),
            **indexed("gyro_random_walk", self.gyro_random_walk),
            **indexed("gyro_bias0", self.gyro_bias),
            **indexed_matrix("R_BS", self.R_BS),
            **indexed("p_BS", self.p_BS),
            **indexed("gravity", self.gravity_vector),
        }


class MotionCapture:
    """Noisy position, velocity, attitude and body rates, optionally with spikes.

    Parameters
    ----------
    sampling_rate : float
        Hz.
    mocap_params : dict
        ``pos_noise_density``, ``vel_noise_density``, ``att_noise_density``,
        ``rate_noise_density`` (arrays of 3), ``vel_artifact_max``, ``vel_artifact_prob``,
        ``rate_artifact_max``, ``rate_artifact_prob``.
    with_artifacts : bool
        Add the spikes.
    """

    component = "mocap"

    def __init__(self, sampling_rate, mocap_params=_MOCAP, with_artifacts=False):
        p = mocap_params
        self.sampling_rate = number(sampling_rate, "MotionCapture sampling_rate", positive=True)
        self.pos_density = np.array(
            vector(_get(p, "pos_noise_density", "mocap_params"), 3, "pos_noise_density", nonnegative=True)
        )
        self.vel_density = np.array(
            vector(_get(p, "vel_noise_density", "mocap_params"), 3, "vel_noise_density", nonnegative=True)
        )
        self.att_density = np.array(
            vector(_get(p, "att_noise_density", "mocap_params"), 3, "att_noise_density", nonnegative=True)
        )
        self.rate_density = np.array(
            vector(_get(p, "rate_noise_density", "mocap_params"), 3, "rate_noise_density", nonnegative=True)
        )
        self.vel_artifact_max = number(
            _get(p, "vel_artifact_max", "mocap_params"), "vel_artifact_max", nonnegative=True
        )
        self.vel_artifact_prob = number(
            _get(p, "vel_artifact_prob", "mocap_params"), "vel_artifact_prob", nonnegative=True
        )
        self.rate_artifact_max = number(
            _get(p, "rate_artifact_max", "mocap_params"), "rate_artifact_max", nonnegative=True
        )
        self.rate_artifact_prob = number(
            _get(p, "rate_artifact_prob", "mocap_params"), "rate_artifact_prob", nonnegative=True
        )
        self.with_artifacts = flag(with_artifacts, "MotionCapture with_artifacts")

    def fmu_parameters(self):
        """The Mocap FMU's parameters, ``{name: value}``."""
        return {
            "sampling_rate": self.sampling_rate,
            **indexed("pos_noise_density", self.pos_density),
            **indexed("vel_noise_density", self.vel_density),
            **indexed("att_noise_density", self.att_density),
            **indexed("rate_noise_density", self.rate_density),
            "with_artifacts": self.with_artifacts,
            "vel_artifact_prob": self.vel_artifact_prob,
            "vel_artifact_max": self.vel_artifact_max,
            "rate_artifact_prob": self.rate_artifact_prob,
            "rate_artifact_max": self.rate_artifact_max,
        }


__all__ = ["Imu", "MotionCapture"]
