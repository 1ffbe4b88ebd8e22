"""``rotorpy.wind.dryden_winds``: RotorPy's Dryden gusts, with RotorPy's meaning of ``sig_wind``.

RotorPy 3.0.0's model, per axis: the gust is the output of

    H(s) = alpha (1 + b s) / (1 + c s)^2,   alpha = sigma sqrt(2 L / (pi V)),
    b = 2 sqrt(3) L / V,   c = 2 L / V,   V = 1 m/s,

discretised with the bilinear (Tustin) transform s = (2/dt)(1 - 1/z)/(1 + 1/z) and
driven by one U(-1, 1) sample per step (numpy's global generator, drawn x, y, z in
turn), from rest; a step longer than 0.05 s is split. The length scales are
L_z = altitude and L_x = L_y = L_z / (0.177 + 0.000823 L_z')^1.2 with L_z' the
altitude in feet. Every ``update`` advances the filters by ``dt``, whatever ``t``.

So ``sig_wind`` is a gain, not the gust's RMS speed: at dt = 0.01 s and 2 m altitude a
``sig_wind`` of 30 m/s gives gusts of well under 1 m/s RMS (see
``tests/test_dryden_rotorpy.py`` for the measured statistics). rotorfmu's
:class:`rotorfmu.wind.DrydenGust` is MIL-F-8785C turbulence whose ``sig_wind`` *is* the
RMS speed; it warns when given RotorPy-sized intensities.

These objects have RotorPy's ``update(t, position)`` and run in an
:class:`~rotorfmu.Environment` in-process, in place of the Wind FMU, called as RotorPy
calls them (:mod:`rotorfmu.frontend.user_components`).
"""

import numpy as np

from ..batch.arrays import to_numpy
from ..frontend.arguments import number, vector
from .dryden_utils import MAX_SUBSTEP, BatchedDrydenWind, TustinGust, length_scales


class DrydenGust:
    """RotorPy's ``DrydenGust``: mean wind plus Tustin-discretised Dryden filters (see the module text).

    Parameters
    ----------
    dt : float
        s: how far each :meth:`update` advances the filters (set it to 1/sim_rate).
    avg_wind : array_like, shape (3,)
        Mean wind, world frame, m/s.
    sig_wind : array_like, shape (3,)
        RotorPy's turbulence gains per axis, m/s (not the RMS gust speed).
    altitude : float
        m; sets the scale lengths.
    """

    def __init__(self, dt=1 / 500, avg_wind=np.array([0, 0, 0]), sig_wind=np.array([1, 1, 1]), altitude=2.0):
        self.dt = number(dt, "DrydenGust dt", positive=True)
        self.avg_wind = np.array(vector(avg_wind, 3, "DrydenGust avg_wind"))
        self.sig_wind = np.array(vector(sig_wind, 3, "DrydenGust sig_wind", nonnegative=True))
        self.altitude = number(altitude, "DrydenGust altitude", positive=True)
        self.gusts = [TustinGust(s, L) for s, L in zip(self.sig_wind, length_scales(self.altitude))]

    def _next(self):
        return self.avg_wind + np.array([g.advance(self.dt) for g in self.gusts])

    def update(self, t, position):
        """Advance by ``dt`` and return the world-frame wind, m/s (``t`` and ``position`` unused, as RotorPy's)."""
        return self._next()


class DrydenGustLP(DrydenGust):
    """RotorPy's ``DrydenGustLP``: :class:`DrydenGust` through a first-order low pass of time constant ``tau``.

    w_k = (1 - dt/tau) w_k-1 + (dt/tau) dryden_k, from w_0 = one Dryden sample. (RotorPy
    3.0.0 redefines this name later in its file as a batched torch class; given (B, 3)
    winds this builds that one, :class:`BatchedDrydenGustLP`.)

    Parameters
    ----------
    dt, avg_wind, sig_wind, altitude
        As :class:`DrydenGust`.
    tau : float
        s (> 0).
    """

    def __new__(cls, *args, **kwargs):
        winds = kwargs.get("avg_wind", args[1] if len(args) > 1 else None)
        if cls is DrydenGustLP and winds is not None and np.ndim(to_numpy(winds)) == 2:
            return BatchedDrydenGustLP(*args, **kwargs)  # RotorPy 3.0.0's DrydenGustLP is its batched one
        return super().__new__(cls)

    def __init__(self, dt=1 / 500, avg_wind=np.array([0, 0, 0]), sig_wind=np.array([1, 1, 1]), altitude=2.0, tau=0.1):
        super().__init__(dt, avg_wind, sig_wind, altitude)
        self.tau = number(tau, "DrydenGustLP tau", positive=True)
        self.prev_wind = self._next()

    def update(self, t, position):
        """Advance by ``dt`` and return the low-passed world-frame wind, m/s."""
        a = self.dt / self.tau
        self.prev_wind = (1.0 - a) * self.prev_wind + a * self._next()
        return self.prev_wind.copy()


class BatchedDrydenGust:
    """RotorPy's ``BatchedDrydenGust``: one :class:`DrydenGust` per vehicle, advanced together.

    The same filters as :class:`DrydenGust` (vectorised over the vehicles), each vehicle with
    its own mean, gains and altitude. The draws: with ``seed`` given, numpy's generator of that
    seed; else, if any argument is a torch tensor, torch's global generator exactly as RotorPy
    3.0.0 draws it (float32 ``rand`` for all vehicles, axis x, y, z in turn), so after
    ``torch.manual_seed(s)`` the gusts are RotorPy's to float32 rounding; else numpy's
    generator from fresh entropy.

    Parameters
    ----------
    dt : float
        s: how far each :meth:`update` advances the filters (set it to the simulation step).
    avg_wind : array_like, shape (B, 3)
        Each vehicle's mean wind, world frame, m/s.
    sig_wind : array_like, shape (B, 3)
        RotorPy's turbulence gains per vehicle and axis, m/s (>= 0; not the RMS gust speed).
    altitude : float or array_like, shape (B,)
        m (> 0); sets the scale lengths.
    device : str or torch.device
        Where tensors are returned.
    seed : int, optional
        rotorfmu's own (see above).

    Raises
    ------
    UserError
        Mismatched shapes, a negative gain or a non-positive altitude: one line naming the
        vehicle and the bound.
    """

    def __init__(self, dt=1 / 500, avg_wind=None, sig_wind=None, altitude=2.0, device="cpu", seed=None):
        what = type(self).__name__
        self.dt = number(dt, f"{what} dt", positive=True)
        self.wind = BatchedDrydenWind(avg_wind, sig_wind, altitude, device, seed, what)
        self.num_drones = self.wind.batch_size

    def _next(self):
        return self.wind.next(self.dt)

    def update(self, t, position):
        """Advance by ``dt``: every vehicle's world-frame wind, (B, 3) (``t`` and ``position`` unused)."""
        return self.wind.kind.wrap(self._next())


class BatchedDrydenGustLP(BatchedDrydenGust):
    """RotorPy 3.0.0's batched ``DrydenGustLP``: :class:`BatchedDrydenGust` through a first-order low pass.

    w_k = (1 - dt/tau) w_k-1 + (dt/tau) dryden_k, from w_0 = one Dryden sample, per vehicle.
    RotorPy 3.0.0 names this class ``DrydenGustLP`` (shadowing its single-vehicle one);
    :class:`DrydenGustLP` given (B, 3) winds builds one of these.

    Parameters
    ----------
    dt, avg_wind, sig_wind, altitude, device, seed
        As :class:`BatchedDrydenGust`.
    tau : float
        s (> 0).
    """

    def __init__(self, dt=1 / 500, avg_wind=None, sig_wind=None, altitude=2.0, tau=0.1, device="cpu", seed=None):
        super().__init__(dt, avg_wind, sig_wind, altitude, device, seed)
        self.tau = number(tau, f"{type(self).__name__} tau", positive=True)
        self.prev_wind = self._next()

    def update(self, t, position):
        """Advance by ``dt``: every vehicle's low-passed world-frame wind, (B, 3)."""
        a = self.dt / self.tau
        self.prev_wind = (1.0 - a) * self.prev_wind + a * self._next()
        return self.wind.kind.wrap(self.prev_wind.copy())


__all__ = [
    "DrydenGust",
    "DrydenGustLP",
    "BatchedDrydenGust",
    "BatchedDrydenGustLP",
    "MAX_SUBSTEP",
    "TustinGust",
    "length_scales",
]
