"""RotorPy's ``BatchedImu``: accelerometer and gyroscope of every vehicle from its state and accelerations.

The measurement model of :mod:`rotorfmu.sensors.imu` (lever arm and mounting rotation
in the body frame, applied to the gyroscope too; the bias walks once per measurement),
vectorised over the batch; the noise is numpy's (``seed``), so it is not RotorPy's
stream.
"""

import numpy as np

from .arrays import Kind, to_numpy


def rotation_matrices(q):
    """(B, 3, 3) rotation matrices of the (B, 4) quaternions (qx, qy, qz, qw)."""
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    R = np.empty((len(q), 3, 3))
    R[:, 0, 0] = 1 - 2 * (y**2 + z**2)
    R[:, 0, 1] = 2 * (x * y - z * w)
    R[:, 0, 2] = 2 * (x * z + y * w)
    R[:, 1, 0] = 2 * (x * y + z * w)
    R[:, 1, 1] = 1 - 2 * (x**2 + z**2)
    R[:, 1, 2] = 2 * (y * z - x * w)
    R[:, 2, 0] = 2 * (x * z - y * w)
    R[:, 2, 1] = 2 * (y * z + x * w)
    R[:, 2, 2] = 1 - 2 * (x**2 + y**2)
    return R


def _to_body(q, f):
    """R(q)^T f row by row, without forming R: the world vectors ``f`` (B, 3) in the body frame."""
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    fx, fy, fz = f[:, 0], f[:, 1], f[:, 2]
    out = np.empty_like(f)
    out[:, 0] = (1 - 2 * (y * y + z * z)) * fx + 2 * (x * y + z * w) * fy + 2 * (x * z - y * w) * fz
    out[:, 1] = 2 * (x * y - z * w) * fx + (1 - 2 * (x * x + z * z)) * fy + 2 * (y * z + x * w) * fz
    out[:, 2] = 2 * (x * z + y * w) * fx + 2 * (y * z - x * w) * fy + (1 - 2 * (x * x + y * y)) * fz
    return out


def _cross(a, b):
    """Row-wise a x b of (B, 3) arrays (b may be one (3,) vector)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


class BatchedImu:
    """RotorPy's ``BatchedImu(num_drones, accelerometer_params, gyroscope_params, R_BS, p_BS, sampling_rate,
    gravity_vector, device)``.

    ``*_params`` are dicts of ``initial_bias``, ``noise_density`` and ``random_walk`` (3,);
    RotorPy's defaults: accelerometer noise density 0.38**2, gyroscope 0.01**2, no bias,
    no walk.
    """

    def __init__(
        self,
        num_drones,
        accelerometer_params=None,
        gyroscope_params=None,
        R_BS=None,
        p_BS=None,
        sampling_rate=500,
        gravity_vector=None,
        device="cpu",
        seed=None,
    ):
        self.num_drones = int(num_drones)
        self.device = device
        self.kind = Kind(R_BS, p_BS, gravity_vector, device=device)
        self.sampling_rate = sampling_rate
        self.rate_scale = (sampling_rate / 2) ** 0.5
        self.R_BS = np.eye(3) if R_BS is None else to_numpy(R_BS)
        self.p_BS = np.zeros(3) if p_BS is None else to_numpy(p_BS)
        self.gravity_vector = np.array([0, 0, -9.81]) if gravity_vector is None else to_numpy(gravity_vector)
        accel = accelerometer_params or {
            "initial_bias": np.zeros(3),
            "noise_density": 0.38**2 * np.ones(3),
            "random_walk": np.zeros(3),
        }
        gyro = gyroscope_params or {
            "initial_bias": np.zeros(3),
            "noise_density": 0.01**2 * np.ones(3),
            "random_walk": np.zeros(3),
        }
        self.accel_bias = np.tile(to_numpy(accel["initial_bias"]), (self.num_drones, 1))
        self.gyro_bias = np.tile(to_numpy(gyro["initial_bias"]), (self.num_drones, 1))
        self.accel_noise, self.gyro_noise = to_numpy(accel["noise_density"]), to_numpy(gyro["noise_density"])
        self.accel_random_walk, self.gyro_random_walk = to_numpy(accel["random_walk"]), to_numpy(gyro["random_walk"])
        self.rng = np.random.default_rng(seed)

    def bias_step(self):
        """One step of the bias random walk."""
        self.accel_bias += self.rng.standard_normal(self.accel_bias.shape) * (self.accel_random_walk / self.rate_scale)
        self.gyro_bias += self.rng.standard_normal(self.gyro_bias.shape) * (self.gyro_random_walk / self.rate_scale)

    def measurement(self, state, acceleration, idxs=None, with_noise=True, step_bias=True):
        """``{'accel', 'gyro'}`` (B, 3) of the vehicles ``idxs`` (NaN for the others).

        Parameters
        ----------
        state : dict
            ``q`` (B, 4), ``w`` (B, 3).
        acceleration : dict
            ``vdot`` (B, 3) world acceleration, ``wdot`` (B, 3) body angular acceleration.
        idxs : array-like, optional
            The vehicles measured (default all).
        with_noise : bool
        step_bias : bool
            Walk the bias first (once per sample: pass False for the second, noise-free,
            call on the same sample).
        """
        idxs = np.arange(self.num_drones) if idxs is None else np.asarray(idxs, dtype=int)
        q, w = to_numpy(state["q"])[idxs], to_numpy(state["w"])[idxs]
        a = to_numpy(acceleration["vdot"])[idxs]
        alpha_body = to_numpy(acceleration["wdot"])[idxs]
        # world specific force into the body frame, plus the lever arm's alpha x p + w x (w x p)
        accel = _to_body(q, a - self.gravity_vector)
        if self.p_BS.any():
            accel = accel + _cross(alpha_body, self.p_BS) + _cross(w, _cross(w, self.p_BS))
        accel = accel @ self.R_BS
        gyro = w @ self.R_BS
        if step_bias and (self.accel_random_walk.any() or self.gyro_random_walk.any()):
            self.bias_step()
        accel = accel + self.accel_bias[idxs]
        gyro = gyro + self.gyro_bias[idxs]
        if with_noise:
            accel = accel + self.rate_scale * self.rng.standard_normal(accel.shape) * self.accel_noise
            gyro = gyro + self.rate_scale * self.rng.standard_normal(gyro.shape) * self.gyro_noise
        out_a = np.full((self.num_drones, 3), np.nan)
        out_g = np.full((self.num_drones, 3), np.nan)
        out_a[idxs], out_g[idxs] = accel, gyro
        return self.kind.wrap_dict({"accel": out_a, "gyro": out_g})

    def _ideal(self, q, w, vdot, wdot):
        accel = _to_body(q, vdot - self.gravity_vector)
        if self.p_BS.any():
            accel = accel + _cross(wdot, self.p_BS) + _cross(w, _cross(w, self.p_BS))
        if np.array_equal(self.R_BS, np.eye(3)):  # mounted straight: the body frame is the sensor's
            return accel, w.copy()
        return accel @ self.R_BS, w @ self.R_BS

    def measure_flight(self, q, w, vdot, wdot, running):
        """Every sample of a flight at once: what ``measurement`` gives sample by sample.

        Parameters
        ----------
        q, w, vdot, wdot : ndarray
            (N, B, 4) and (N, B, 3): the states and accelerations at the N samples.
        running : ndarray of bool
            (N, B): which vehicles are measured at each sample (NaN for the others).

        Returns
        -------
        tuple of list
            ``(with noise, without)``: N dicts ``{'accel', 'gyro'}`` of (B, 3) each; the bias
            walks once per sample for every vehicle (the same bias in both).
        """
        N, B = running.shape
        accel, gyro = self._ideal(q.reshape(-1, 4), w.reshape(-1, 3), vdot.reshape(-1, 3), wdot.reshape(-1, 3))
        accel, gyro = accel.reshape(N, B, 3), gyro.reshape(N, B, 3)
        walks = self.accel_random_walk.any() or self.gyro_random_walk.any()
        if walks:
            step = self.rng.standard_normal((2, N, B, 3)) / self.rate_scale
            accel_bias = self.accel_bias + np.cumsum(step[0] * self.accel_random_walk, axis=0)
            gyro_bias = self.gyro_bias + np.cumsum(step[1] * self.gyro_random_walk, axis=0)
            self.accel_bias, self.gyro_bias = accel_bias[-1].copy(), gyro_bias[-1].copy()
        else:
            accel_bias, gyro_bias = self.accel_bias, self.gyro_bias
        true_accel, true_gyro = accel + accel_bias, gyro + gyro_bias
        noise = self.rng.standard_normal((2, N, B, 3)) * self.rate_scale
        noisy_accel = true_accel + noise[0] * self.accel_noise
        noisy_gyro = true_gyro + noise[1] * self.gyro_noise
        for array in (true_accel, true_gyro, noisy_accel, noisy_gyro):
            array[~running] = np.nan
        wrap = self.kind.wrap
        noisy = [{"accel": wrap(noisy_accel[k]), "gyro": wrap(noisy_gyro[k])} for k in range(N)]
        truth = [{"accel": wrap(true_accel[k]), "gyro": wrap(true_gyro[k])} for k in range(N)]
        return noisy, truth


__all__ = ["BatchedImu", "rotation_matrices"]
