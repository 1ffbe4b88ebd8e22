"""The operating point a trim finds: a steady flight state and the rotor speeds that hold it."""

from dataclasses import dataclass

import numpy as np

from .symbolic import RIGID_STATES, rotor_state_names


@dataclass(frozen=True, eq=False)
class OperatingPoint:
    """A trimmed (steady, non-rotating) flight condition.

    All vectors are numpy arrays in RotorPy's conventions: world frame with z up,
    quaternion scalar last, body rates in the body frame.

    Attributes
    ----------
    x : ndarray (3,)
        Position, m (trim does not depend on it).
    v : ndarray (3,)
        World velocity, m/s.
    q : ndarray (4,)
        Attitude quaternion [qx, qy, qz, qw], body to world.
    w : ndarray (3,)
        Body rates, rad/s (zero at a trim).
    rotor_speeds : ndarray (n,)
        Rotor speeds, rad/s; at a trim the commanded speeds are the same.
    wind : ndarray (3,)
        World wind velocity, m/s.
    euler : ndarray (3,)
        (roll, pitch, yaw) of R = Rz(yaw) Ry(pitch) Rx(roll), rad.
    vehicle : str or None
        The vehicle's name, None for a custom ``quad_params`` dict.
    method : str
        ``"newton"`` (casadi rootfinder) or ``"ipopt"`` (casadi nlpsol fallback).
    residual : float
        Largest |dv/dt| (m/s^2) or |dw/dt| (rad/s^2) left at the solution.
    """

    x: np.ndarray
    v: np.ndarray
    q: np.ndarray
    w: np.ndarray
    rotor_speeds: np.ndarray
    wind: np.ndarray
    euler: np.ndarray
    vehicle: object = None
    method: str = "newton"
    residual: float = 0.0

    @property
    def roll(self):
        """Roll angle, rad."""
        return float(self.euler[0])

    @property
    def pitch(self):
        """Pitch angle, rad."""
        return float(self.euler[1])

    @property
    def yaw(self):
        """Yaw angle, rad."""
        return float(self.euler[2])

    @property
    def airspeed(self):
        """World airspeed v - wind, m/s."""
        return self.v - self.wind

    @property
    def tilt(self):
        """Angle between body z and world z, rad."""
        return float(np.arccos(np.clip(np.cos(self.euler[0]) * np.cos(self.euler[1]), -1.0, 1.0)))

    def state(self, motors=True):
        """The state in the minimal coordinates of :mod:`rotorfmu.linear.linearize`.

        ``[x, v, (roll, pitch, yaw), w]`` (12), followed by the rotor speeds if ``motors``.
        """
        parts = [self.x, self.v, self.euler, self.w] + ([self.rotor_speeds] if motors else [])
        return np.concatenate(parts)

    def state_names(self, motors=True):
        """Names of :meth:`state`'s entries."""
        return RIGID_STATES + (rotor_state_names(len(self.rotor_speeds)) if motors else ())

    def rotorpy_state(self):
        """The state as a RotorPy ``Multirotor`` state dict (copies)."""
        return {
            "x": self.x.copy(),
            "v": self.v.copy(),
            "q": self.q.copy(),
            "w": self.w.copy(),
            "wind": self.wind.copy(),
            "rotor_speeds": self.rotor_speeds.copy(),
        }

    def as_dict(self):
        """Plain floats and lists, for JSON."""
        return {
            "vehicle": self.vehicle,
            "x": self.x.tolist(),
            "v": self.v.tolist(),
            "q": self.q.tolist(),
            "w": self.w.tolist(),
            "rotor_speeds": self.rotor_speeds.tolist(),
            "wind": self.wind.tolist(),
            "roll_deg": float(np.degrees(self.euler[0])),
            "pitch_deg": float(np.degrees(self.euler[1])),
            "yaw_deg": float(np.degrees(self.euler[2])),
            "tilt_deg": float(np.degrees(self.tilt)),
            "method": self.method,
            "residual": self.residual,
        }
