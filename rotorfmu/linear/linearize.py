"""Linear models of the multirotor about an operating point, as python-control systems.

The state is minimal (see :mod:`.symbolic`): 12 rigid-body states

    x, y, z  vx, vy, vz  roll, pitch, yaw  wx, wy, wz

(world position and velocity, ZYX Euler angles, body rates = p, q, r), followed with
``motors=True`` by the n rotor speeds ``rotor_speed1..n``, which lag the commands with
time constant tau_m. The inputs are the commanded rotor speeds ``cmd_rotor_speed1..n``
(16-state model) or the actual rotor speeds ``rotor_speed1..n`` (12-state model); with
``inputs="wrench"`` they are (thrust, Mx, My, Mz) deviations, mapped to rotor speeds by
the pseudo-inverse of the linearised allocation. All signals are deviations from the
operating point: d(s - s0)/dt = A (s - s0) + B (u - u0) + B_w (wind - wind0).

A, B and B_w are casadi's exact derivatives of :mod:`rotorfmu.models`' equations.
"""

from collections import namedtuple

import control
import numpy as np

from .symbolic import RIGID_STATES, Vehicle, matrix, model, rotor_command_names, rotor_state_names, vector

WIND_INPUTS = ("wind_x", "wind_y", "wind_z")
WRENCH_INPUTS = ("thrust", "Mx", "My", "Mz")

Jacobians = namedtuple("Jacobians", "A B B_w state_derivative states inputs")
Jacobians.__doc__ = """Jacobians at an operating point, with the names of the states and inputs.

``state_derivative`` is ds/dt at the point (zero at a trim, up to the solver's tolerance).
"""


def jacobians(vehicle, op, motors=True, aero=True):
    """A, B (rotor-speed inputs) and B_w (wind) at an operating point, as numpy arrays.

    Parameters
    ----------
    vehicle : str or dict
        Name in :mod:`rotorfmu.vehicles` or a ``quad_params`` dict.
    op : OperatingPoint
        From :func:`rotorfmu.linear.trim`, or any state (it need not be a trim).
    motors : bool
        16 states (12 + n rotor speeds, commanded speeds in) or 12 (actual speeds in).
    aero : bool
        Include the aerodynamic terms.

    Returns
    -------
    Jacobians
        ``A`` (ns x ns), ``B`` (ns x n), ``B_w`` (ns x 3), ``state_derivative`` (ns,),
        ``states`` and ``inputs`` (name tuples).

    Examples
    --------
    >>> from rotorfmu.linear import trim, jacobians
    >>> op = trim("crazyflie")
    >>> J = jacobians("crazyflie", op)
    >>> J.A.shape, J.B.shape, J.B_w.shape
    ((16, 16), (16, 4), (16, 3))
    >>> round(float(J.A[3, 7]), 2)            # d(dvx/dt)/d(pitch) = g
    9.81
    """
    veh = Vehicle(vehicle, aero=aero)
    sym = model(veh)
    n = veh.params.num_rotors
    if len(op.rotor_speeds) != n:
        raise ValueError(f"the operating point has {len(op.rotor_speeds)} rotor speeds, {veh.label} has {n} rotors")
    if motors:
        f, A, B, Bw = sym.full_jacobians(op.state(motors=True), op.rotor_speeds, op.wind)
        states = RIGID_STATES + rotor_state_names(n)
        inputs = rotor_command_names(n)
    else:
        f, A, B, Bw = sym.rigid_jacobians(op.state(motors=False), op.rotor_speeds, op.wind)
        states = RIGID_STATES
        inputs = rotor_state_names(n)
    return Jacobians(matrix(A), matrix(B), matrix(Bw), vector(f), states, inputs)


def allocation_matrix(vehicle, op, aero=True):
    """d(F_z, M_x, M_y, M_z)/d(rotor speeds) of the body wrench at an operating point.

    The linearised allocation: how a small change of each rotor speed (rad/s) changes
    the body-z force (N) and the body moments (N m). At hover it is
    ``2 k_eta Omega_0 f_to_TM`` (see :mod:`rotorfmu.models.allocation`).

    Returns
    -------
    ndarray (4, n)

    Examples
    --------
    >>> from rotorfmu.linear import trim, allocation_matrix
    >>> G = allocation_matrix("crazyflie", trim("crazyflie"))
    >>> G.shape
    (4, 4)
    """
    veh = Vehicle(vehicle, aero=aero)
    return matrix(model(veh).wrench_jacobian(op.state(motors=False), op.rotor_speeds, op.wind))


def linearize(vehicle, op, motors=True, *, inputs="rotor_speeds", outputs=None, wind_input=False, aero=True, name=None):
    """The linear model about an operating point as a named ``control.StateSpace``.

    Parameters
    ----------
    vehicle : str or dict
        Name in :mod:`rotorfmu.vehicles` or a ``quad_params`` dict.
    op : OperatingPoint
        Usually from :func:`rotorfmu.linear.trim`.
    motors : bool, optional
        True (default): 12 + n states, the rotor speeds lag the commands (tau_m).
        False: 12 states, the rotor speeds are the inputs.
    inputs : {"rotor_speeds", "wrench"}, optional
        Rotor-speed inputs (rad/s), or virtual (thrust N, Mx, My, Mz N m) inputs mapped
        to rotor speeds through the pseudo-inverse of :func:`allocation_matrix`.
    outputs : sequence of str, optional
        State names to output (y = C x, no feedthrough). Default: all states.
    wind_input : bool, optional
        Append the wind (``wind_x``, ``wind_y``, ``wind_z``, m/s, world) as inputs, i.e.
        B_w as the last three columns of B.
    aero : bool, optional
        Include the aerodynamic terms.
    name : str, optional
        System name (default ``"<vehicle> linear"``).

    Returns
    -------
    control.StateSpace
        Continuous-time, with named states, inputs and outputs. Signals are
        deviations from ``op``.

    Examples
    --------
    >>> import numpy as np
    >>> from rotorfmu.linear import trim, linearize
    >>> op = trim("crazyflie")
    >>> sys = linearize("crazyflie", op)
    >>> sys.nstates, sys.ninputs
    (16, 4)
    >>> sys.state_labels[:3]
    ['x', 'y', 'z']
    >>> round(float(np.linalg.eigvals(sys.A).real.min()), 2)   # the motor lag, -1/tau_m
    -13.89
    >>> plant = linearize("crazyflie", op, inputs="wrench", wind_input=True,
    ...                   outputs=["x", "y", "z", "yaw"])
    >>> plant.input_labels
    ['thrust', 'Mx', 'My', 'Mz', 'wind_x', 'wind_y', 'wind_z']
    """
    J = jacobians(vehicle, op, motors=motors, aero=aero)
    B, input_names = J.B, J.inputs
    if inputs == "wrench":
        B = B @ np.linalg.pinv(allocation_matrix(vehicle, op, aero=aero))
        input_names = WRENCH_INPUTS
    elif inputs != "rotor_speeds":
        raise ValueError(f"inputs = {inputs!r}; use 'rotor_speeds' or 'wrench'")
    if wind_input:
        B = np.hstack([B, J.B_w])
        input_names = input_names + WIND_INPUTS
    output_names = list(J.states) if outputs is None else list(outputs)
    index = {s: i for i, s in enumerate(J.states)}
    unknown = [s for s in output_names if s not in index]
    if unknown:
        raise ValueError(f"unknown output state(s) {unknown}; states are {list(J.states)}")
    C = np.zeros((len(output_names), len(J.states)))
    for row, s in enumerate(output_names):
        C[row, index[s]] = 1.0
    D = np.zeros((len(output_names), B.shape[1]))
    label = name or f"{op.vehicle or 'vehicle'} linear"
    return control.ss(J.A, B, C, D, states=list(J.states), inputs=list(input_names), outputs=output_names, name=label)


def wind_input_matrix(vehicle, op, motors=True, aero=True):
    """B_w = d(ds/dt)/d(wind): how a steady wind (m/s, world) pushes the state.

    Examples
    --------
    >>> from rotorfmu.linear import trim, wind_input_matrix
    >>> Bw = wind_input_matrix("crazyflie", trim("crazyflie"))
    >>> round(float(Bw[3, 0]), 4)             # rotor drag: 4 k_d Omega_0 / m per m/s
    0.2444
    """
    return jacobians(vehicle, op, motors=motors, aero=aero).B_w
