"""An LQR design written as the LinearController FMU's parameter set.

The hover design of ``rotorfmu/linear/README.md`` (Bryson's rule on the
16-state model with virtual wrench inputs: 0.1 m, 0.5 m/s, 0.2 rad, 2 rad/s;
0.3 m g thrust, 2e-4 N m roll and pitch moment, 2e-5 N m yaw moment), turned into a
rotor-speed gain K_rotor = G^+ K by :func:`.controller.rotor_speed_gain`, and written
as ``K[i,j]``, ``s0[j]`` and ``u0[i]`` of ``fmus/linear_controller_fmu.py``:

    cmd_motor_speeds = u0 - K_rotor (s - s0)

:func:`rotorfmu.systems.repository.lqr_quadrotor` builds ``ssp/quadrotor_lqr.ssd`` on it.
Numbers are rounded to :data:`DIGITS` significant digits so that regenerating the file
gives the same bytes on any machine; use :func:`read_gain` to get back exactly what
the FMU runs.
"""

from dataclasses import dataclass

import numpy as np

from ..models.checks import MAX_ROTORS
from ..models.linear_control import MAX_STATES
from ..models.multirotor import GRAVITY
from . import analysis
from .controller import rotor_speed_gain
from .linearize import linearize
from .trim import trim

DIGITS = 12
STATE_LIMITS = {
    "x": 0.1,
    "y": 0.1,
    "z": 0.1,
    "vx": 0.5,
    "vy": 0.5,
    "vz": 0.5,
    "roll": 0.2,
    "pitch": 0.2,
    "yaw": 0.2,
    "wx": 2.0,
    "wy": 2.0,
    "wz": 2.0,
}


def input_limits(mass, gravity=GRAVITY):
    """Bryson limits of the wrench inputs: 0.3 m g thrust, 2e-4 N m (Mx, My), 2e-5 N m (Mz)."""
    return {"thrust": 0.3 * mass * gravity, "Mx": 2e-4, "My": 2e-4, "Mz": 2e-5}


def _round(a):
    a = np.asarray(a, dtype=float)
    out = np.array([float(f"{v:.{DIGITS}g}") for v in a.ravel()]).reshape(a.shape)
    out[np.abs(out) < 1e-12] = 0.0
    return out


@dataclass(frozen=True)
class LinearControllerDesign:
    """What the LinearController FMU runs, and the linear model it was designed on.

    Attributes
    ----------
    K : ndarray (n, m)
        Rotor-speed gain, rounded (m = 12 + n states with rotor speeds, else 12).
    s0 : ndarray (m,)
        Operating point in rotorfmu.linear's state coordinates, rounded.
    u0 : ndarray (n,)
        Rotor speed commands at the operating point, rounded.
    plant : control.StateSpace
        The linear model with rotor-speed command inputs (deviations).
    op : OperatingPoint
    """

    K: np.ndarray
    s0: np.ndarray
    u0: np.ndarray
    plant: object
    op: object


def hover_lqr(vehicle="crazyflie", state_limits=None, wrench_limits=None):
    """The LQR hover design of ``vehicle`` as a :class:`LinearControllerDesign`.

    Parameters
    ----------
    vehicle : str or dict
        A name in :mod:`rotorfmu.vehicles` or a ``quad_params`` dict.
    state_limits, wrench_limits : dict, optional
        Bryson limits (default :data:`STATE_LIMITS`, :func:`input_limits`).

    Returns
    -------
    LinearControllerDesign
        With the rotor speeds in the state if 12 + n <= 16 (up to 4 rotors), else 12 states.
    """
    op = trim(vehicle)
    n = len(op.rotor_speeds)
    motors = 12 + n <= MAX_STATES
    wrench_plant = linearize(vehicle, op, motors=motors, inputs="wrench")
    mass = vehicle["mass"] if isinstance(vehicle, dict) else _mass(vehicle)
    design = analysis.lqr(wrench_plant, state_limits or STATE_LIMITS, wrench_limits or input_limits(mass))
    K = _round(rotor_speed_gain(vehicle, op, design.K, inputs="wrench"))
    return LinearControllerDesign(
        K=K,
        s0=_round(op.state(motors=motors)),
        u0=_round(op.rotor_speeds),
        plant=linearize(vehicle, op, motors=motors),
        op=op,
    )


def _mass(name):
    from .. import parameters as vehicles

    return vehicles.get(name)["mass"]


def parameter_set(design, name="linear_controller"):
    """The LinearController FMU's parameters of ``design`` as a ParameterSet (every slot written)."""
    from ..cosim.ssv import ParameterSet

    n, m = design.K.shape
    p = ParameterSet(name)
    p.add("num_rotors", int(n), "Integer")
    p.add("num_states", int(m), "Integer")
    for i in range(MAX_ROTORS):
        for j in range(MAX_STATES):
            p.add(f"K[{i + 1},{j + 1}]", float(design.K[i, j]) if i < n and j < m else 0.0, "Real")
    for j in range(MAX_STATES):
        p.add(f"s0[{j + 1}]", float(design.s0[j]) if j < m else 0.0, "Real")
    for i in range(MAX_ROTORS):
        p.add(f"u0[{i + 1}]", float(design.u0[i]) if i < n else 0.0, "Real")
    return p


def read_gain(parameter_set):
    """(K, s0, u0) as numpy arrays from a LinearController parameter set (or its ``as_dict()``)."""
    values = parameter_set if isinstance(parameter_set, dict) else parameter_set.as_dict()
    n, m = int(values["num_rotors"]), int(values["num_states"])
    K = np.array([[values[f"K[{i + 1},{j + 1}]"] for j in range(m)] for i in range(n)], dtype=float)
    s0 = np.array([values[f"s0[{j + 1}]"] for j in range(m)], dtype=float)
    u0 = np.array([values[f"u0[{i + 1}]"] for i in range(n)], dtype=float)
    return K, s0, u0
