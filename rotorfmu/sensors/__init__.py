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
from ..models import imu as _imu
from ..models import mocap as _mocap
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

    Attributes
    ----------
    rate_scale : float
        sqrt(sampling_rate / 2): a noise density times this is the per-sample standard deviation.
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
        self.rate_scale = np.sqrt(self.sampling_rate / 2)
        self.gravity_vector = np.array(vector(gravity_vector, 3, "Imu gravity_vector"))

    def measurement(self, state, acceleration, with_noise=True):
        """RotorPy's ``measurement``: one reading, outside a simulation.

        The IMU FMU's equations (:mod:`rotorfmu.models.imu`) with numpy's global generator
        for the noise. As RotorPy does, each call first walks the biases one sample
        (``accel_bias`` and ``gyro_bias`` change when the random walk is non-zero).

        Parameters
        ----------
        state : dict
            ``q`` (4,) body to world, ``w`` (3,) body rates, rad/s.
        acceleration : dict
            ``vdot`` (3,) world-frame acceleration, m/s^2; ``wdot`` (3,) angular
            acceleration, rad/s^2, body frame (rotorfmu's frames; RotorPy's docstring says
            world, and it only matters with a lever arm ``p_BS``).
        with_noise : bool
            Add the white noise.

        Returns
        -------
        dict
            ``accel`` (3,) specific force, m/s^2, and ``gyro`` (3,), rad/s, in the sensor frame.
        """
        gauss = np.random.standard_normal
        self.accel_bias = np.array(_imu.bias_walk(self.accel_bias, self.accel_random_walk, self.sampling_rate, gauss))
        self.gyro_bias = np.array(_imu.bias_walk(self.gyro_bias, self.gyro_random_walk, self.sampling_rate, gauss))
        R_BS = tuple(map(tuple, self.R_BS))
        q, w = np.ravel(state["q"]).tolist(), np.ravel(state["w"]).tolist()
        accel = _imu.specific_force(
            q,
            w,
            np.ravel(acceleration["vdot"]).tolist(),
            np.ravel(acceleration["wdot"]).tolist(),
            self.p_BS.tolist(),
            R_BS,
            self.gravity_vector.tolist(),
        )
        accel = np.array(accel) + self.accel_bias
        gyro = np.array(_imu.angular_rate(w, R_BS)) + self.gyro_bias
        if with_noise:
            accel = accel + self.rate_scale * np.random.normal(scale=self.accel_variance)
            gyro = gyro + self.rate_scale * np.random.normal(scale=self.gyro_variance)
        return {"accel": accel, "gyro": gyro}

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

    Attributes
    ----------
    rate_scale : float
        sqrt(sampling_rate / 2): a noise density times this is the per-sample standard deviation.
    initialized : bool
        True (RotorPy's flag).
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
        self.rate_scale = np.sqrt(self.sampling_rate / 2)
        self.initialized = True

    def measurement(self, state, with_noise=False, with_artifacts=False):
        """RotorPy's ``measurement``: one reading, outside a simulation.

        The Mocap FMU's equations (:mod:`rotorfmu.models.mocap`) with numpy's global
        generator for the noise and the spikes.

        Parameters
        ----------
        state : dict
            ``x`` (3,), ``v`` (3,) world; ``q`` (4,) body to world; ``w`` (3,) body rates.
        with_noise : bool
            Add the white noise (the attitude's as a small body-frame rotation).
        with_artifacts : bool
            Add the velocity and rate spikes.

        Returns
        -------
        dict
            ``x``, ``q`` (unit, qw >= 0), ``v``, ``w`` as measured.
        """
        x, v, w = (np.array(np.ravel(state[k]), dtype=float) for k in ("x", "v", "w"))
        q = np.array(np.ravel(state["q"]), dtype=float)
        q = q / np.linalg.norm(q) * (1.0 if q[3] >= 0 else -1.0)
        if with_noise:
            x = x + self.rate_scale * np.random.normal(scale=self.pos_density)
            v = v + self.rate_scale * np.random.normal(scale=self.vel_density)
            w = w + self.rate_scale * np.random.normal(scale=self.rate_density)
            q = np.array(
                _mocap.perturb_attitude(q.tolist(), self.rate_scale * self.att_density, np.random.standard_normal)
            )
        if with_artifacts:
            v = v + np.array(_mocap.spike(self.vel_artifact_prob, self.vel_artifact_max, np.random.uniform))
            w = w + np.array(_mocap.spike(self.rate_artifact_prob, self.rate_artifact_max, np.random.uniform))
        return {"x": x, "q": q, "v": v, "w": w}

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
