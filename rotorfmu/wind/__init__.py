"""RotorPy's wind profiles, as descriptions of the ``Wind`` FMU.

Same names and constructor arguments as ``rotorpy.wind``::

    from rotorfmu.wind import NoWind, ConstantWind, SinusoidWind, LadderWind, DrydenGust, WindTunnel

Each object gives the Wind FMU's parameters (:meth:`fmu_parameters`) and, like RotorPy's,
``update(t, position)`` returns the world-frame wind (m/s) from the same equations
(:mod:`rotorfmu.models.wind`).

Deliberate differences from RotorPy 3.0.0:

- In a simulation the wind acting over [t_k, t_k+1] is sampled at t_k (RotorPy samples
  it at t_k+1), and ``results['state']['wind'][k]`` is that wind.
- ``DrydenGust`` is MIL-F-8785C turbulence driven by Gaussian white noise, discretised
  exactly for the simulation step (``dt`` is ignored in a simulation), with the real
  airspeed ``airspeed`` (default: the mean wind speed, at least 1 m/s) instead of
  RotorPy's fixed 1 m/s, uniform noise and Tustin filter. Its samples have variance
  ``sig_wind**2`` whatever the step. The longitudinal gust axis points along the mean
  wind in the horizontal plane (world x if there is none).
"""

import math
import warnings

import numpy as np

from ..frontend.arguments import flag, indexed, integer, number, vector
from ..models import wind as _models

# m/s: RMS gust speeds above this are not MIL-F-8785C turbulence (severe is about 4 m/s near the ground), but
# RotorPy-sized gains (its wind example draws 30-60), for which rotorfmu.wind.dryden_winds.DrydenGust is meant
MIL_SIGMA_PLAUSIBLE = 10.0
KINDS = {"none": 0, "constant": 1, "sinusoid": 2, "ladder": 3, "dryden": 4, "tunnel": 5}


class _Wind:
    component = "wind"

    def fmu_parameters(self):
        """The Wind FMU's parameters for this profile, ``{name: value}``."""
        return {"kind": KINDS[self._kind], **self._parameters()}

    def _parameters(self):
        return {}


class NoWind(_Wind):
    """No wind."""

    _kind = "none"

    def __init__(self):
        self.wind = np.zeros(3)

    def update(self, t, position):
        """(0, 0, 0)."""
        return np.zeros(3)


class ConstantWind(_Wind):
    """A steady wind (wx, wy, wz), m/s, world frame."""

    _kind = "constant"

    def __init__(self, wx, wy, wz):
        self.wind = np.array(vector((wx, wy, wz), 3, "ConstantWind (wx, wy, wz)"))

    def update(self, t, position):
        """The constant wind."""
        return self.wind.copy()

    def _parameters(self):
        return indexed("mean", self.wind)


class SinusoidWind(_Wind):
    """w_k = A_k sin(2 pi f_k (t + p_k)) per axis.

    Parameters
    ----------
    amplitudes, frequencies, phase : array_like, shape (3,)
        A (m/s), f (Hz), p (s).
    """

    _kind = "sinusoid"

    def __init__(self, amplitudes=np.array([1, 1, 1]), frequencies=np.array([1, 1, 1]), phase=np.array([0, 0, 0])):
        self.amplitudes = np.array(vector(amplitudes, 3, "SinusoidWind amplitudes"))
        self.frequencies = np.array(vector(frequencies, 3, "SinusoidWind frequencies"))
        self.phase = np.array(vector(phase, 3, "SinusoidWind phase"))

    def update(self, t, position):
        """The wind at time t."""
        return np.array(_models.sinusoid_wind(float(t), self.amplitudes, self.frequencies, self.phase))

    def _parameters(self):
        return {
            **indexed("amplitudes", self.amplitudes),
            **indexed("frequencies", self.frequencies),
            **indexed("phase", self.phase),
        }


class LadderWind(_Wind):
    """Per axis a staircase through linspace(min, max, Nstep), ``duration`` s per level.

    Parameters
    ----------
    min, max, duration : array_like, shape (3,)
        m/s, m/s, s.
    Nstep : array_like of int, shape (3,)
        Levels per axis (>= 1).
    random_flag : bool
        Jump to a random level at each switch.
    """

    _kind = "ladder"

    def __init__(
        self,
        min=np.array([-1, -1, -1]),
        max=np.array([1, 1, 1]),
        duration=np.array([1, 1, 1]),
        Nstep=np.array([5, 5, 5]),
        random_flag=False,
    ):
        self.min = np.array(vector(min, 3, "LadderWind min"))
        self.max = np.array(vector(max, 3, "LadderWind max"))
        self.duration = np.array(vector(duration, 3, "LadderWind duration"))
        for k in range(3):
            number(self.duration[k], f"LadderWind duration[{k + 1}]", positive=True)
            if self.max[k] < self.min[k]:
                number(self.max[k] - self.min[k], f"LadderWind max[{k + 1}] - min[{k + 1}]", nonnegative=True)
        self.Nstep = np.array(
            [integer(n, f"LadderWind Nstep[{k + 1}]", low=1) for k, n in enumerate(np.broadcast_to(Nstep, (3,)))]
        )
        self.random_flag = flag(random_flag, "LadderWind random_flag")
        random_index = (lambda n: int(np.random.randint(n))) if self.random_flag else None
        self._model = _models.LadderWind(self.min, self.max, self.duration, self.Nstep, random_index)

    def update(self, t, position):
        """The wind at time t (switches levels as time passes, as RotorPy's)."""
        return np.array(self._model.update(float(t)))

    def _parameters(self):
        return {
            **indexed("min", self.min),
            **indexed("max", self.max),
            **indexed("duration", self.duration),
            **indexed("nsteps", self.Nstep),
            "random_flag": self.random_flag,
        }


class DrydenGust(_Wind):
    """Mean wind plus MIL-F-8785C Dryden turbulence (see the module docstring).

    ``sig_wind`` is the RMS gust speed; RotorPy's ``DrydenGust``, whose ``sig_wind`` is a
    filter gain, is :class:`rotorfmu.wind.dryden_winds.DrydenGust` (a ``sig_wind`` above
    10 m/s here warns of the mix-up).

    Parameters
    ----------
    dt : float
        Step of :meth:`update`, s; a simulation uses its own step instead.
    avg_wind : array_like, shape (3,)
        Mean wind, world frame, m/s.
    sig_wind : array_like, shape (3,)
        RMS gust intensities (u, v, w), m/s.
    altitude : float
        m (> 0); sets the scale lengths.
    airspeed : float, optional
        Speed of the vehicle relative to the air mass, m/s (Taylor's hypothesis);
        default max(|avg_wind|, 1).
    """

    _kind = "dryden"

    def __init__(
        self, dt=1 / 500, avg_wind=np.array([0, 0, 0]), sig_wind=np.array([1, 1, 1]), altitude=2.0, airspeed=None
    ):
        self.dt = number(dt, "DrydenGust dt", positive=True)
        self.avg_wind = np.array(vector(avg_wind, 3, "DrydenGust avg_wind"))
        self.sig_wind = np.array(vector(sig_wind, 3, "DrydenGust sig_wind", nonnegative=True))
        self.altitude = number(altitude, "DrydenGust altitude", positive=True)
        if np.any(self.sig_wind > MIL_SIGMA_PLAUSIBLE):
            warnings.warn(
                f"rotorfmu.wind.DrydenGust: sig_wind = {self.sig_wind.tolist()} m/s is the RMS gust speed "
                f"(MIL-F-8785C; above {MIL_SIGMA_PLAUSIBLE:g} m/s is beyond severe turbulence). RotorPy's "
                "sig_wind is a filter gain (30 gives gusts under 1 m/s RMS): for RotorPy's meaning use "
                "rotorfmu.wind.dryden_winds.DrydenGust",
                UserWarning,
                stacklevel=2,
            )
        if airspeed is None:
            airspeed = max(float(np.linalg.norm(self.avg_wind)), 1.0)
        self.airspeed = number(airspeed, "DrydenGust airspeed", positive=True)
        self._model = None

    def update(self, t, position):
        """Advance the turbulence by ``dt`` (numpy's global RNG) and return the wind."""
        if self._model is None:
            self._model = _models.DrydenTurbulence(
                self.sig_wind, self.airspeed, self.altitude, self.dt, np.random.standard_normal, mean=self.avg_wind
            )
            return np.array(self._model.wind())
        return np.array(self._model.advance())

    def _parameters(self):
        heading = math.atan2(self.avg_wind[1], self.avg_wind[0]) if np.any(self.avg_wind[:2]) else 0.0
        return {
            **indexed("mean", self.avg_wind),
            **indexed("sigma", self.sig_wind),
            "airspeed": self.airspeed,
            "altitude": self.altitude,
            "heading": heading,
        }


class WindTunnel(_Wind):
    """``mag * dir`` inside the cylinder of ``radius`` about the axis ``dir`` through the origin, else 0.

    Parameters
    ----------
    mag : float
        m/s.
    dir : array_like, shape (3,)
        Axis (normalised if its norm exceeds 1, as RotorPy).
    radius : float
        m.
    """

    _kind = "tunnel"

    def __init__(self, mag=1, dir=np.array([1, 0, 0]), radius=1):
        self.mag = number(mag, "WindTunnel mag")
        self.dir = np.array(vector(dir, 3, "WindTunnel dir"))
        self.radius = number(radius, "WindTunnel radius", nonnegative=True)

    def update(self, t, position):
        """The wind at ``position``."""
        return np.array(_models.wind_tunnel(tuple(float(c) for c in position), self.mag, self.dir, self.radius))

    def _parameters(self):
        return {"mag": self.mag, **indexed("direction", self.dir), "radius": self.radius}


__all__ = ["NoWind", "ConstantWind", "SinusoidWind", "LadderWind", "DrydenGust", "WindTunnel"]
