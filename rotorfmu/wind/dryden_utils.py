"""``rotorpy.wind.dryden_utils``: the Dryden filters behind the gusts, RotorPy's classes included.

:class:`TustinGust` is one axis of RotorPy 3.0.0's gust model (see
:mod:`rotorfmu.wind.dryden_winds` for the equations): its input is U(-1, 1) white noise, a
step longer than ``max_step`` (RotorPy: 0.05 s) is split. RotorPy's own names run on it:
``GustModelBase`` and ``DrydenWind`` (one vehicle; numpy's global generator, as RotorPy's),
``BatchedGustModel`` and ``BatchedDrydenWind`` (a batch; torch's global generator as RotorPy
draws it when given tensors and no ``seed``, else numpy's).
"""

import math

import numpy as np

from ..batch.arrays import Kind, batch_of, to_numpy
from ..errors import UserError

MAX_SUBSTEP = 0.05  # s: RotorPy's longest filter step
FEET = 3.281  # ft per m, RotorPy's


def length_scales(altitude):
    """RotorPy's (L_x, L_y, L_z) in m for ``altitude`` m (MIL-F-8785C's low-altitude scales)."""
    lz_ft = FEET * altitude  # altitude may be an array (one per vehicle)
    lx = lz_ft / (0.177 + 0.000823 * lz_ft) ** 1.2 / FEET
    return lx, lx, altitude


class TustinGust:
    """One axis: H(s) = alpha (1 + b s) / (1 + c s)^2 by the bilinear transform, white U(-1, 1) input.

    Parameters
    ----------
    sigma : float or ndarray
        The gain RotorPy calls the turbulence intensity, m/s (an array: one filter per
        element, a batch's; the draws are then arrays of the same shape).
    length : float or ndarray
        Scale length L, m.
    airspeed : float
        V, m/s (RotorPy: 1).
    """

    def __init__(self, sigma, length, airspeed=1.0):
        self.alpha = sigma * np.sqrt(2.0 * length / (math.pi * airspeed))
        self.b = 2.0 * math.sqrt(3.0) * length / airspeed
        self.c = 2.0 * length / airspeed
        self.inputs = [0.0, 0.0]  # u_k-1, u_k-2
        self.outputs = [0.0, 0.0]  # y_k-1, y_k-2

    def _step(self, dt, u):
        k = 2.0 / dt
        # numerator alpha ((1 + bk) + 2 z^-1 + (1 - bk) z^-2), denominator ((1 + ck) + (1 - ck) z^-1)^2
        n0, n1, n2 = self.alpha * (1.0 + self.b * k), 2.0 * self.alpha, self.alpha * (1.0 - self.b * k)
        p, m = 1.0 + self.c * k, 1.0 - self.c * k
        d0, d1, d2 = p * p, 2.0 * p * m, m * m
        y = (n0 * u + n1 * self.inputs[0] + n2 * self.inputs[1] - d1 * self.outputs[0] - d2 * self.outputs[1]) / d0
        self.inputs = [u, self.inputs[0]]
        self.outputs = [y, self.outputs[0]]
        return y

    def advance(self, dt, draw=lambda: np.random.uniform(-1, 1), max_step=MAX_SUBSTEP):
        """The gust after ``dt`` s (split into steps of at most ``max_step``), one input draw per step."""
        if dt <= max_step:
            return self._step(dt, draw())
        t, y = 0.0, 0.0
        while t < dt:
            h = min(max_step, dt - t)
            y = self._step(h, draw())
            t += h
        return y


def _draws(kind, n, seed):
    """U(-1, 1) draws for ``n`` filters: torch's generator as RotorPy draws (float32), or numpy's."""
    if seed is not None or not kind.torch:
        rng = np.random.default_rng(seed)
        return lambda: rng.uniform(-1.0, 1.0, n)
    torch = kind.torch_module()
    return lambda: torch.rand(n, dtype=torch.float32).double().numpy() * 2.0 - 1.0


class GustModelBase:
    """RotorPy's ``GustModelBase(V, L, sigma, dt)``: one axis; ``run(dt)`` one step, ``integrate(dt)`` split."""

    def __init__(self, V, L, sigma, dt=0.05):
        self.dt = float(dt)
        self.gust = TustinGust(float(sigma), float(L), float(V))

    def run(self, dt):
        """One filter step of ``dt`` s (one draw)."""
        return float(self.gust.advance(dt, max_step=dt))

    def integrate(self, dt):
        """The gust ``dt`` s on, in steps of at most the model's ``dt``."""
        return float(self.gust.advance(dt, max_step=self.dt))


class BatchedGustModel:
    """RotorPy's ``BatchedGustModel(V, L, sigma, dt, batch_size, device)``: one axis for a batch ((B,) out)."""

    def __init__(self, V, L, sigma, dt=0.05, batch_size=1, device="cpu", seed=None):
        self.kind = Kind(L, sigma, device=device)
        self.dt, self.batch_size = float(dt), int(batch_size)
        n = self.batch_size
        length = batch_of(L, n, 1, "BatchedGustModel L")[:, 0]
        self.gust = TustinGust(batch_of(sigma, n, 1, "BatchedGustModel sigma")[:, 0], length, float(to_numpy(V)))
        self._draw = _draws(self.kind, n, seed)

    def run(self, dt):
        """One filter step of ``dt`` s, (B,)."""
        return self.kind.wrap(self.gust.advance(dt, self._draw, max_step=dt))

    def integrate(self, dt):
        """The gusts ``dt`` s on, (B,)."""
        return self.kind.wrap(self.gust.advance(dt, self._draw, max_step=self.dt))


class DrydenWind:
    """RotorPy's ``DrydenWind``: mean wind plus three :class:`GustModelBase` (V = 1 m/s); ``getWind(dt)``."""

    def __init__(self, wx_nominal, wy_nominal, wz_nominal, wx_sigma, wy_sigma, wz_sigma, altitude=2.0):
        self.nominal = np.array([wx_nominal, wy_nominal, wz_nominal], dtype=float)
        self.altitude = float(altitude)
        scales = length_scales(self.altitude)
        self.gusts = [GustModelBase(1.0, L, s) for L, s in zip(scales, (wx_sigma, wy_sigma, wz_sigma))]

    def getWind(self, dt):  # noqa: N802 (RotorPy's name)
        """The wind ``dt`` s on, (3,)."""
        return self.nominal + np.array([g.integrate(dt) for g in self.gusts])


class BatchedDrydenWind:
    """RotorPy's ``BatchedDrydenWind(avg_wind, sig_wind, altitude, device)``: a batch's winds; ``get_wind(dt)``.

    Parameters
    ----------
    avg_wind, sig_wind : array_like, shape (B, 3)
        Means and RotorPy's gains (>= 0), m/s.
    altitude : float or array_like, shape (B,)
        m (> 0).
    device : str or torch.device
    seed : int, optional
        rotorfmu's own: numpy's generator of that seed.
    what : str
        The name bad input is reported under.

    Raises
    ------
    UserError
        Mismatched shapes, a negative gain or a non-positive altitude: one line naming the
        vehicle and the bound.
    """

    def __init__(self, avg_wind, sig_wind=None, altitude=2.0, device="cpu", seed=None, what="BatchedDrydenWind"):
        if avg_wind is None:
            raise UserError(f"{what} avg_wind: give each vehicle's mean wind, (num_drones, 3)")
        self.kind = Kind(avg_wind, sig_wind, altitude, device=device)
        first = to_numpy(avg_wind)
        n = first.shape[0] if first.ndim == 2 else 0
        self.avg_wind = batch_of(avg_wind, n, 3, f"{what} avg_wind")
        self.sig_wind = batch_of(np.ones(3) if sig_wind is None else sig_wind, n, 3, f"{what} sig_wind")
        self.altitude = batch_of(altitude, n, 1, f"{what} altitude")[:, 0]
        _per_vehicle(what, "avg_wind", self.avg_wind, np.isfinite(self.avg_wind).all(axis=1), "finite")
        _per_vehicle(what, "sig_wind", self.sig_wind, (self.sig_wind >= 0).all(axis=1), ">= 0")
        _per_vehicle(what, "altitude", self.altitude, self.altitude > 0, "> 0")
        self.batch_size = n
        self.gusts = [TustinGust(self.sig_wind[:, k], L) for k, L in enumerate(length_scales(self.altitude))]
        self._draw = _draws(self.kind, n, seed)

    def next(self, dt):
        """Every vehicle's wind ``dt`` s on, (B, 3) numpy."""
        return self.avg_wind + np.stack([g.advance(dt, self._draw) for g in self.gusts], axis=1)

    def get_wind(self, dt):
        """Every vehicle's wind ``dt`` s on, (B, 3), of the caller's kind."""
        return self.kind.wrap(self.next(dt))


def _per_vehicle(what, name, values, ok, bound):
    bad = np.flatnonzero(~ok)
    if bad.size:
        i = bad[0]
        shown = values[i].tolist()
        raise UserError(f"{what} vehicle {i}: {name} = {shown} violates {bound}")


__all__ = [
    "MAX_SUBSTEP",
    "TustinGust",
    "length_scales",
    "GustModelBase",
    "BatchedGustModel",
    "DrydenWind",
    "BatchedDrydenWind",
]
