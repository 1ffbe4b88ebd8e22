"""The classic modes of a fixed-wing aircraft from its longitudinal and lateral models.

Longitudinal (u, w, q, theta, h): the *short period* (the fast complex pair), the
*phugoid* (the slow one) and the altitude's integrator. Lateral (v, p, r, phi, psi):
the *roll* subsidence (the fast real root), the *spiral* (the slow real root, unstable
for the Aerosonde), the *dutch roll* (the complex pair) and the heading's integrator.
"""

import math
from dataclasses import dataclass

import numpy as np

from .linearize import lateral, longitudinal

_INTEGRATOR = 1e-7


@dataclass(frozen=True)
class AircraftMode:
    """One named mode.

    Attributes
    ----------
    name : str
        ``short period``, ``phugoid``, ``altitude``, ``roll``, ``spiral``, ``dutch roll``, ``heading``.
    part : str
        ``longitudinal`` or ``lateral``.
    eigenvalue : complex
        s (Im >= 0 for a pair), 1/s.
    """

    name: str
    part: str
    eigenvalue: complex

    @property
    def natural_frequency(self):
        """|s|, rad/s."""
        return abs(self.eigenvalue)

    @property
    def damping(self):
        """-Re(s)/|s| (nan for an integrator)."""
        return -self.eigenvalue.real / abs(self.eigenvalue) if abs(self.eigenvalue) > 0 else math.nan

    @property
    def time_constant(self):
        """-1/Re(s), s (inf for an integrator, negative when unstable)."""
        return math.inf if self.eigenvalue.real == 0 else -1.0 / self.eigenvalue.real

    def as_dict(self):
        """The mode as plain numbers (None for what an integrator has not)."""

        def finite(x):
            return x if math.isfinite(x) else None

        return {
            "name": self.name,
            "part": self.part,
            "eigenvalue": [self.eigenvalue.real + 0.0, self.eigenvalue.imag + 0.0],
            "natural_frequency": self.natural_frequency,
            "damping": finite(self.damping),
            "time_constant": finite(self.time_constant),
        }

    def describe(self):
        """One line: name, eigenvalue, wn and zeta or tau."""
        s = self.eigenvalue
        value = f"{s.real:.5g}" + (f" +- {s.imag:.5g}j" if s.imag else "")
        if abs(s) < _INTEGRATOR:
            extra = "integrator"
        elif s.imag:
            extra = f"wn {self.natural_frequency:.4g} rad/s, zeta {self.damping:.3f}"
        else:
            extra = f"tau {self.time_constant:.4g} s" + (" (unstable)" if s.real > 0 else "")
        return f"{self.part:>12} {self.name:<12} {value:>22}  {extra}"


def _split(eigenvalues):
    zero = [s for s in eigenvalues if abs(s) < _INTEGRATOR]
    pairs = sorted({complex(s.real, abs(s.imag)) for s in eigenvalues if s.imag > 1e-9}, key=abs)
    real = sorted((complex(s.real, 0.0) for s in eigenvalues if abs(s.imag) <= 1e-9 and abs(s) >= _INTEGRATOR), key=abs)
    return zero, pairs, real


def modes(sys_):
    """The named modes of the 12-state model ``sys_`` (from :func:`~.linearize`).

    Returns
    -------
    list of AircraftMode
        Longitudinal first (short period, phugoid, altitude), then lateral (roll, dutch
        roll, spiral, heading). A mode the eigenvalues do not show (e.g. a phugoid that
        split into two real roots) is named by its roots' ordering: ``longitudinal real``.
    """
    result = []
    zero, pairs, real = _split(np.linalg.eigvals(np.asarray(longitudinal(sys_).A)))
    names = ["phugoid", "short period"] if len(pairs) == 2 else ["longitudinal pair"] * len(pairs)
    for name, s in sorted(zip(names, pairs), key=lambda item: -abs(item[1])):
        result.append(AircraftMode(name, "longitudinal", s))
    result += [AircraftMode("longitudinal real", "longitudinal", s) for s in real]
    result += [AircraftMode("altitude", "longitudinal", 0j) for _ in zero]
    zero, pairs, real = _split(np.linalg.eigvals(np.asarray(lateral(sys_).A)))
    if len(real) == 2:
        result.append(AircraftMode("roll", "lateral", real[1]))
    result += [AircraftMode("dutch roll" if len(pairs) == 1 else "lateral pair", "lateral", s) for s in pairs]
    if len(real) == 2:
        result.append(AircraftMode("spiral", "lateral", real[0]))
    else:
        result += [AircraftMode("lateral real", "lateral", s) for s in real]
    result += [AircraftMode("heading", "lateral", 0j) for _ in zero]
    return result
