"""RotorPy's batched winds: ``update(t, position)`` gives every vehicle's world-frame wind, (B, 3).

``t`` is a number or one time per vehicle; ``position`` (B, 3). ``BatchedWind`` wraps a list
of single-vehicle winds (RotorPy's or rotorfmu's: any object with ``update(t, x)``); a
user-written class with its own ``update`` works the same.
"""

import numpy as np

from ..errors import UserError
from .arrays import Kind, batch_of, to_numpy


def _times(t, n):
    t = to_numpy(t)
    return np.full(n, float(t)) if t.ndim == 0 else t.reshape(-1)


class BatchedNoWind:
    """Still air for ``num_drones`` vehicles."""

    def __init__(self, num_drones):
        self.wind = np.zeros((int(num_drones), 3))

    def update(self, t, position):
        """Zeros, (B, 3)."""
        return self.wind


class BatchedConstantWind:
    """The same constant wind ``(wx, wy, wz)`` for ``num_drones`` vehicles."""

    def __init__(self, num_drones, wx, wy, wz):
        self.wind = np.tile(np.array([float(to_numpy(w)) for w in (wx, wy, wz)]), (int(num_drones), 1))

    def update(self, t, position):
        """The wind, (B, 3)."""
        return self.wind


class BatchedSinusoidWind:
    """Per vehicle and axis ``A sin(2 pi f (t + phase))``; ``amplitudes``, ``frequencies``, ``phases`` are (B, 3)."""

    def __init__(self, amplitudes, frequencies, phases):
        self.kind = Kind(amplitudes, frequencies, phases)
        self.A = to_numpy(amplitudes)
        n = self.A.shape[0] if self.A.ndim == 2 else 0
        self.A = batch_of(amplitudes, n, 3, "BatchedSinusoidWind amplitudes")
        self.f = batch_of(frequencies, n, 3, "BatchedSinusoidWind frequencies")
        self.p = batch_of(phases, n, 3, "BatchedSinusoidWind phases")

    def update(self, t, position):
        """The wind at ``t``, (B, 3)."""
        t = _times(t, self.A.shape[0])[:, None]
        return self.kind.wrap(self.A * np.sin(2 * np.pi * self.f * (t + self.p)))


class BatchedLadderWind:
    """Per vehicle and axis, a ladder from ``min_vals`` to ``max_vals`` in ``nsteps`` steps of ``durations`` s.

    All four are (B, 3); with ``random_flag`` each step jumps to a random rung
    (``numpy.random``, seeded by ``seed``).
    """

    def __init__(self, min_vals, max_vals, durations, nsteps, random_flag=False, seed=None):
        low = to_numpy(min_vals)
        n = low.shape[0]
        self.kind = Kind(min_vals, max_vals, durations, nsteps)
        self.low = batch_of(min_vals, n, 3, "BatchedLadderWind min_vals")
        self.high = batch_of(max_vals, n, 3, "BatchedLadderWind max_vals")
        self.durations = batch_of(durations, n, 3, "BatchedLadderWind durations")
        self.nsteps = batch_of(nsteps, n, 3, "BatchedLadderWind nsteps").astype(int)
        bad = np.argwhere(self.nsteps <= 0)
        if bad.size:
            raise UserError(
                f"BatchedLadderWind vehicle {bad[0][0]}: nsteps = {self.nsteps[tuple(bad[0])]} violates nsteps >= 1"
            )
        bad = np.argwhere(self.high < self.low)
        if bad.size:
            raise UserError(f"BatchedLadderWind vehicle {bad[0][0]}: max_vals < min_vals on axis {bad[0][1]}")
        self.num_drones = n
        self.random_flag = bool(random_flag)
        self.rng = np.random.default_rng(seed)
        self.ids = self.rng.integers(0, self.nsteps) if self.random_flag else np.zeros((n, 3), dtype=int)
        self.timers = None

    def _rung(self):
        steps = np.maximum(self.nsteps - 1, 1)
        fraction = np.where(self.nsteps > 1, self.ids / steps, 0.0)
        return self.low + (self.high - self.low) * fraction

    def update(self, t, position):
        """The wind at ``t``, (B, 3)."""
        t = _times(t, self.num_drones)[:, None]
        if self.timers is None:
            self.timers = np.broadcast_to(t, (self.num_drones, 3)).copy()
        due = (t - self.timers) >= self.durations
        if due.any():
            if self.random_flag:
                self.ids = np.where(due, self.rng.integers(0, self.nsteps), self.ids)
            else:
                self.ids = np.where(due, (self.ids + 1) % self.nsteps, self.ids)
            self.timers = np.where(due, t, self.timers)
        return self.kind.wrap(self._rung())


class BatchedWind:
    """RotorPy's ``BatchedWind(wind_profiles, device)``: one single-vehicle wind per vehicle."""

    def __init__(self, wind_profiles, device="cpu"):
        self.wind_profiles = list(wind_profiles)
        self.num_vehicles = len(self.wind_profiles)
        self.kind = Kind(device=device)
        self.wind_out = np.zeros((self.num_vehicles, 3))

    def update(self, t, position):
        """Each vehicle's wind at its time and position, (B, 3)."""
        times = _times(t, self.num_vehicles)
        position = to_numpy(position)
        for i, profile in enumerate(self.wind_profiles):
            self.wind_out[i] = to_numpy(profile.update(times[i], position[i]))
        return self.kind.wrap(self.wind_out.copy())


__all__ = ["BatchedNoWind", "BatchedConstantWind", "BatchedSinusoidWind", "BatchedLadderWind", "BatchedWind"]
