"""A designed state feedback as a controller: from a RotorPy-style state to rotor commands.

A design from :mod:`.analysis` acts on deviations of the minimal state
s = (x, v, roll, pitch, yaw, w [, rotor speeds]) from the operating point, and its
inputs may be virtual wrench deviations. To fly it on a nonlinear vehicle (RotorPy's
``Multirotor``, the FMU co-simulation) the law is

    cmd_rotor_speeds = rotor_speeds_0 - K_rotor (s - s0),     K_rotor = G^+ K

with G^+ the pseudo-inverse of :func:`~rotorfmu.linear.allocation_matrix` for a wrench
design (K_rotor = K for a rotor-speed design), the yaw difference wrapped to [-pi, pi],
and the command clipped to the motors' range. The attitude comes from the quaternion
through :mod:`rotorfmu.models.rotation`.
"""

import math

import numpy as np

from ..models.motors import clipped_command
from ..models.rotation import euler_zyx_from_matrix, rotation_matrix
from .linearize import allocation_matrix
from .symbolic import Vehicle


def minimal_state(x, v, q, w, rotor_speeds=None):
    """(x, v, roll, pitch, yaw, w [, rotor_speeds]) from a quaternion state [qx, qy, qz, qw]."""
    yaw, pitch, roll = euler_zyx_from_matrix(rotation_matrix([float(c) for c in q]))
    parts = [np.asarray(x, float), np.asarray(v, float), [roll, pitch, yaw], np.asarray(w, float)]
    if rotor_speeds is not None:
        parts.append(np.asarray(rotor_speeds, float))
    return np.concatenate(parts)


def rotor_speed_gain(vehicle, op, K, inputs="wrench"):
    """K_rotor (n x states) of a gain K designed for ``inputs`` "wrench" (4 rows) or "rotor_speeds" (n rows)."""
    K = np.asarray(K, dtype=float)
    rows = {"wrench": 4, "rotor_speeds": len(op.rotor_speeds)}
    if inputs not in rows:
        raise ValueError(f"inputs = {inputs!r}; use 'wrench' or 'rotor_speeds'")
    if K.shape[0] != rows[inputs]:
        raise ValueError(f"K has {K.shape[0]} rows; {inputs} inputs need {rows[inputs]}")
    if inputs == "rotor_speeds":
        return K
    return np.linalg.pinv(allocation_matrix(vehicle, op)) @ K


class LinearStateFeedback:
    """u = rotor_speeds_0 - K_rotor (s - s0), clipped: a linear design flying a nonlinear vehicle.

    Parameters
    ----------
    vehicle : str or dict
    op : OperatingPoint
    K : array_like
        Gain from :func:`~rotorfmu.linear.analysis.lqr` or ``place`` on a plant from
        :func:`~rotorfmu.linear.linearize` (12 or 12 + n states).
    inputs : {"wrench", "rotor_speeds"}
        The plant's inputs K was designed for (``linearize(..., inputs=...)``).

    Examples
    --------
    >>> from rotorfmu.linear import trim, linearize
    >>> from rotorfmu.linear.analysis import place
    >>> op = trim("crazyflie")
    >>> plant = linearize("crazyflie", op, motors=False, inputs="wrench")
    >>> design = place(plant, [-2, -2.5, -3, -3.5, -4, -4.5, -5, -6, -7, -8, -9, -10])
    >>> law = LinearStateFeedback("crazyflie", op, design.K)
    >>> law.command(op.rotorpy_state()).round(2).tolist()     # at the trim: the trim speeds
    [1788.55, 1788.55, 1788.55, 1788.55]
    """

    def __init__(self, vehicle, op, K, inputs="wrench"):
        veh = Vehicle(vehicle)
        self.op = op
        self.K_rotor = rotor_speed_gain(vehicle, op, K, inputs)
        self.with_motors = self.K_rotor.shape[1] > 12
        self.s0 = op.state(motors=self.with_motors)
        self.rotor_speed_min = veh.rotor_speed_min
        self.rotor_speed_max = veh.rotor_speed_max

    def deviation(self, state):
        """s - s0 for a state dict with ``x``, ``v``, ``q``, ``w`` (and ``rotor_speeds``)."""
        s = minimal_state(state["x"], state["v"], state["q"], state["w"],
                          state["rotor_speeds"] if self.with_motors else None)
        d = s - self.s0
        d[8] = math.remainder(d[8], 2 * math.pi)
        return d

    def command(self, state):
        """Commanded rotor speeds (rad/s), clipped to [rotor_speed_min, rotor_speed_max]."""
        u = self.op.rotor_speeds - self.K_rotor @ self.deviation(state)
        return np.array([clipped_command(float(c), self.rotor_speed_min, self.rotor_speed_max) for c in u])
