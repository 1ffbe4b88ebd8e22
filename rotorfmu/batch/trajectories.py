"""RotorPy's batched trajectories: ``update(t)`` gives every vehicle's flat outputs at once.

``t`` is a number or one time per vehicle (``simulate_batch`` passes each vehicle's own
time, which differs with ``start_times``). The outputs are (B, 3) and (B,) arrays (torch
tensors when the trajectory was made from tensors or for a torch device). A user-written
subclass overrides ``update`` and returns the same dict; ``simulate_batch`` reads any
array-like values. Deliberate differences from RotorPy 3.0.0: ``BatchedThreeDCircularTraj``
accepts per-vehicle times (RotorPy's fails on them), values are float64 throughout
(RotorPy's ``BatchedTrajectory`` stores float32), and the circle's and Lissajous'
``yaw_ddot`` is the true second derivative.
"""

import numpy as np

from ..errors import UserError
from .arrays import Kind, to_numpy

FLAT_KEYS = ("x", "x_dot", "x_ddot", "x_dddot", "x_ddddot", "yaw", "yaw_dot", "yaw_ddot")


def _times(t, n):
    t = to_numpy(t)
    return np.full(n, float(t)) if t.ndim == 0 else t.reshape(-1)


class BatchedTrajectory:
    """RotorPy's ``BatchedTrajectory(trajectories, device)``: a list of single-vehicle trajectories.

    Each vehicle's ``update`` is called with that vehicle's time; the results are
    collected into ``x_out`` (B, 3) ... ``yaw_ddot_out`` (B,).
    """

    def __init__(self, trajectories, device="cpu"):
        self.trajectories = list(trajectories)
        self.num_uavs = len(self.trajectories)
        self.kind = Kind(device=device)
        n = self.num_uavs
        self.x_out, self.x_dot_out, self.x_ddot_out = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
        self.x_dddot_out, self.x_ddddot_out = np.zeros((n, 3)), np.zeros((n, 3))
        self.yaw_out, self.yaw_dot_out, self.yaw_ddot_out = np.zeros(n), np.zeros(n), np.zeros(n)

    def update(self, t):
        """Every vehicle's flat outputs at ``t`` (a number or one time per vehicle)."""
        times = _times(t, self.num_uavs)
        outs = (self.x_out, self.x_dot_out, self.x_ddot_out, self.x_dddot_out, self.x_ddddot_out)
        for i, trajectory in enumerate(self.trajectories):
            flat = trajectory.update(times[i])
            for key, out in zip(FLAT_KEYS[:5], outs):
                out[i] = to_numpy(flat[key])
            self.yaw_out[i] = float(to_numpy(flat["yaw"]))
            self.yaw_dot_out[i] = float(to_numpy(flat["yaw_dot"]))
            self.yaw_ddot_out[i] = float(to_numpy(flat.get("yaw_ddot", 0.0)))
        values = outs + (self.yaw_out, self.yaw_dot_out, self.yaw_ddot_out)
        return self.kind.wrap_dict({key: v.copy() for key, v in zip(FLAT_KEYS, values)})


class BatchedHoverTraj:
    """RotorPy's ``BatchedHoverTraj(num_uavs, x0=None, device)``: hold ``x0`` (num_uavs, 3), default the origin."""

    def __init__(self, num_uavs, x0=None, device="cpu"):
        self.num_uavs = int(num_uavs)
        self.kind = Kind(x0, device=device)
        x0 = np.zeros((self.num_uavs, 3)) if x0 is None else to_numpy(x0)
        if x0.shape != (self.num_uavs, 3):
            raise UserError(f"BatchedHoverTraj x0: shape {tuple(x0.shape)}, expected ({self.num_uavs}, 3)")
        self.x0 = x0
        zeros3, zeros = np.zeros((self.num_uavs, 3)), np.zeros(self.num_uavs)
        self.flat_outputs = self.kind.wrap_dict(
            {"x": x0, "x_dot": zeros3, "x_ddot": zeros3, "x_dddot": zeros3, "x_ddddot": zeros3}
            | {"yaw": zeros, "yaw_dot": zeros, "yaw_ddot": zeros}
        )

    def update(self, t):
        """The hover point for every vehicle."""
        return self.flat_outputs


class BatchedThreeDCircularTraj:
    """RotorPy's ``BatchedThreeDCircularTraj(centers, radii, freqs, yaw_bools, device)``: one circle per vehicle.

    x = c + (r_x cos w_x t, r_y sin w_y t, r_z sin w_z t), w = 2 pi f; yaw 0.4 pi sin 2.5 t where
    ``yaw_bools``.
    """

    def __init__(self, centers, radii, freqs, yaw_bools, device="cpu"):
        if not len(centers) == len(radii) == len(freqs) == len(yaw_bools):
            raise UserError(
                f"BatchedThreeDCircularTraj: {len(centers)} centers, {len(radii)} radii, {len(freqs)} freqs and "
                f"{len(yaw_bools)} yaw_bools: one each per vehicle"
            )
        self.kind = Kind(centers, radii, freqs, device=device)
        self.M = len(centers)
        self.centers, self.radii = to_numpy(centers).reshape(self.M, 3), to_numpy(radii).reshape(self.M, 3)
        self.freqs = to_numpy(freqs).reshape(self.M, 3)
        self.yaw_bools = to_numpy(yaw_bools).reshape(self.M).astype(float)
        self.omegas = 2 * np.pi * self.freqs

    def update(self, t):
        """Every vehicle's flat outputs at ``t``."""
        t = _times(t, self.M)[:, None]
        c, r, w = self.centers, self.radii, self.omegas
        phase = w * t
        cos, sin = np.cos(phase), np.sin(phase)
        # x follows the cosine, y and z the sine
        f = np.concatenate([cos[:, :1], sin[:, 1:]], axis=1)
        g = np.concatenate([-sin[:, :1], cos[:, 1:]], axis=1)
        x = c + r * f
        x_dot = r * w * g
        x_ddot = -r * w**2 * f
        x_dddot = -r * w**3 * g
        x_ddddot = r * w**4 * f
        tt, on = t[:, 0], self.yaw_bools
        yaw = 0.8 * np.pi / 2 * np.sin(2.5 * tt) * on
        yaw_dot = 0.8 * 2.5 * np.pi / 2 * np.cos(2.5 * tt) * on
        yaw_ddot = -0.8 * 2.5**2 * np.pi / 2 * np.sin(2.5 * tt) * on
        values = (x, x_dot, x_ddot, x_dddot, x_ddddot, yaw, yaw_dot, yaw_ddot)
        return self.kind.wrap_dict(dict(zip(FLAT_KEYS, values)))


class BatchedTwoDLissajous:
    """RotorPy's ``BatchedTwoDLissajous(A_s, B_s, a_s, b_s, delta_s, x_offset_s, y_offset_s, height_s, yaw_bool_s,
    device)``: x = (x_offset + A sin(a t + delta), y_offset + B sin(b t), height) per vehicle."""

    def __init__(self, A_s, B_s, a_s, b_s, delta_s, x_offset_s, y_offset_s, height_s, yaw_bool_s, device="cpu"):
        arrays = (A_s, B_s, a_s, b_s, delta_s, x_offset_s, y_offset_s, height_s, yaw_bool_s)
        if len({len(a) for a in arrays}) != 1:
            raise UserError(f"BatchedTwoDLissajous: lengths {[len(a) for a in arrays]}; one value per vehicle each")
        self.kind = Kind(*arrays, device=device)
        self.num_uavs = len(A_s)
        values = [to_numpy(a).reshape(-1) for a in arrays]
        self.A_s, self.B_s, self.a_s, self.b_s, self.delta_s = values[:5]
        self.x_offset_s, self.y_offset_s, self.height_s = values[5:8]
        self.yaw_bool_s = values[8].astype(float)

    def update(self, t):
        """Every vehicle's flat outputs at ``t``."""
        t = _times(t, self.num_uavs)
        A, B, a, b, d = self.A_s, self.B_s, self.a_s, self.b_s, self.delta_s
        sx, cx, sy, cy = np.sin(a * t + d), np.cos(a * t + d), np.sin(b * t), np.cos(b * t)
        zero = np.zeros(self.num_uavs)
        x = np.stack([self.x_offset_s + A * sx, self.y_offset_s + B * sy, self.height_s], axis=1)
        x_dot = np.stack([a * A * cx, b * B * cy, zero], axis=1)
        x_ddot = np.stack([-(a**2) * A * sx, -(b**2) * B * sy, zero], axis=1)
        x_dddot = np.stack([-(a**3) * A * cx, -(b**3) * B * cy, zero], axis=1)
        x_ddddot = np.stack([a**4 * A * sx, b**4 * B * sy, zero], axis=1)
        on = self.yaw_bool_s
        yaw = np.pi / 4 * np.sin(np.pi * t) * on
        yaw_dot = np.pi * np.pi / 4 * np.cos(np.pi * t) * on
        yaw_ddot = -(np.pi**3) / 4 * np.sin(np.pi * t) * on
        values = (x, x_dot, x_ddot, x_dddot, x_ddddot, yaw, yaw_dot, yaw_ddot)
        return self.kind.wrap_dict(dict(zip(FLAT_KEYS, values)))


def _derivative(poly):
    """The coefficients (highest power first, last axis) of the derivative of ``poly``."""
    degree = poly.shape[-1] - 1
    return poly[..., :-1] * np.arange(degree, 0, -1)


class BatchedMinSnap:
    """RotorPy's ``BatchedMinSnap(list_of_trajectories, device)``: many MinSnap trajectories evaluated at once.

    The trajectories must have the same number of segments (as in RotorPy). ``update``
    returns RotorPy's keys ``x, x_dot, x_ddot, yaw, yaw_dot``; a time past the end
    holds the last waypoint.
    """

    def __init__(self, list_of_trajectories, device="cpu"):
        trajectories = list(list_of_trajectories)
        if not trajectories:
            raise UserError("BatchedMinSnap: no trajectories")
        segments = len(trajectories[0].t_keyframes)
        for i, traj in enumerate(trajectories):
            if np.shape(traj.x_poly)[-1] != 8:
                raise UserError(f"BatchedMinSnap trajectory {i}: a single waypoint has no segment to evaluate")
            if len(traj.t_keyframes) != segments:
                raise UserError(
                    f"BatchedMinSnap trajectory {i}: {len(traj.t_keyframes)} keyframes, trajectory 0 has {segments} "
                    "(a batch has one segment count)"
                )
        self.kind = Kind(device=device)
        self.device = device
        self.num_trajs = len(trajectories)
        self.delta_ts = np.array([traj.delta_t for traj in trajectories], dtype=float)
        self.t_keyframes = np.array([traj.t_keyframes for traj in trajectories], dtype=float)
        self.t_keyframes_summed = self.t_keyframes.copy()
        self.t_keyframes_summed[..., :-1] += self.delta_ts
        self.xs = np.array([traj.x_poly for traj in trajectories], dtype=float)
        self.yaws = np.array([traj.yaw_poly for traj in trajectories], dtype=float)
        self.x_dots, self.yaw_dots = _derivative(self.xs), _derivative(self.yaws)
        self.x_ddots = _derivative(self.x_dots)

    def update(self, t):
        """Trajectory i at time t[i] (or all at ``t``): RotorPy's flat outputs."""
        t = np.clip(_times(t, self.num_trajs), self.t_keyframes[:, 0], self.t_keyframes[:, -1])
        segment = np.argmax(self.t_keyframes_summed >= t[:, None], axis=1)
        rows = np.arange(self.num_trajs)
        ts = t - self.t_keyframes[rows, segment]
        powers = ts[:, None] ** np.arange(7, -1, -1)

        def value(poly, order):
            return np.sum(poly[rows, segment] * powers[:, None, order:], axis=-1)

        flat = {
            "x": value(self.xs, 0),
            "x_dot": value(self.x_dots, 1),
            "x_ddot": value(self.x_ddots, 2),
            "yaw": value(self.yaws, 0)[:, 0],
            "yaw_dot": value(self.yaw_dots, 1)[:, 0],
        }
        return self.kind.wrap_dict(flat)


__all__ = [
    "BatchedTrajectory",
    "BatchedHoverTraj",
    "BatchedThreeDCircularTraj",
    "BatchedTwoDLissajous",
    "BatchedMinSnap",
]
