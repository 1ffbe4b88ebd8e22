"""Integral action: LQR on the plant augmented with the integrals of chosen outputs (LQI).

With xi the integrals of the outputs y_i = C_i (x - r) (continuous: xi' = C_i e;
discrete: xi[k+1] = xi[k] + dt C_i e[k]), the augmented plant is

    [x ]'   [A    0] [x ]   [B]
    [xi]  = [C_i  0] [xi] + [0] u

and Bryson's rule weighs the integrals too: Q_i = diag(1 / xi_max^2), xi_max in the
output's unit times seconds. The gain [K_x, K_i] gives the controller u = -K_x e - K_i xi,
which removes the steady offset a constant disturbance (a steady wind) leaves.
"""

from dataclasses import dataclass

import control
import numpy as np

from . import analysis
from .checks import DesignError
from .feedback import closed_loop_with


@dataclass(frozen=True)
class LQIDesign:
    """An LQR with integral action.

    Attributes
    ----------
    K : ndarray (inputs, states + integrals)
        The augmented gain [K_x, K_i] (zero rows for disturbance inputs).
    integrals : tuple of str
        The integrated outputs.
    controller : control.StateSpace
        States ``int_<output>``; inputs the plant's states (the error e), outputs the
        control inputs.
    closed_loop : control.StateSpace
    poles : ndarray
        Closed-loop eigenvalues (plant and integrators).
    augmented : StateFeedback
        The LQR of the augmented plant (its Q, R, closed loop).
    plant : control.StateSpace
    """

    K: np.ndarray
    integrals: tuple
    controller: object
    closed_loop: object
    poles: np.ndarray
    augmented: object
    plant: object


def augment(sys, outputs):
    """The plant with the integrals of ``outputs`` appended as states ``int_<output>``."""
    names = list(sys.output_labels)
    unknown = [y for y in outputs if y not in names]
    if unknown:
        raise DesignError(f"lqi: no output {unknown}; the plant's outputs are {names}")
    if not outputs:
        raise DesignError("lqi: integral_limits names no output")
    Ci = np.asarray(sys.C, dtype=float)[[names.index(y) for y in outputs]]
    if np.any(np.asarray(sys.D, dtype=float)[[names.index(y) for y in outputs]]):
        raise DesignError("lqi: the integrated outputs have a direct feedthrough D")
    n, k = sys.nstates, len(outputs)
    A = np.asarray(sys.A, dtype=float)
    B = np.asarray(sys.B, dtype=float)
    if sys.isdtime(strict=True):
        Aa = np.block([[A, np.zeros((n, k))], [sys.dt * Ci, np.eye(k)]])
    else:
        Aa = np.block([[A, np.zeros((n, k))], [Ci, np.zeros((k, k))]])
    Ba = np.vstack([B, np.zeros((k, B.shape[1]))])
    states = list(sys.state_labels) + [f"int_{y}" for y in outputs]
    return control.ss(
        Aa,
        Ba,
        np.eye(n + k),
        np.zeros((n + k, B.shape[1])),
        sys.dt,
        states=states,
        inputs=list(sys.input_labels),
        outputs=states,
        name=f"{sys.name} with integrals",
    ), Ci


def lqi(sys, state_limits, input_limits, integral_limits, disturbances=None):
    """LQR with integral action on the named outputs, Bryson's rule on the integrals too.

    Parameters
    ----------
    sys : control.StateSpace
        The plant (continuous or discrete), e.g. ``linearize(..., inputs="wrench", wind_input=True)``.
    state_limits, input_limits : dict
        As for :func:`~rotorfmu.linear.analysis.lqr`.
    integral_limits : dict
        Output name -> acceptable integral of its error (unit x s), e.g. ``{"x": 0.05}``.
    disturbances : sequence of str, optional
        As for :func:`~rotorfmu.linear.analysis.lqr`.

    Returns
    -------
    LQIDesign

    Raises
    ------
    DesignError
        As :func:`~rotorfmu.linear.analysis.lqr` (an integral no input can hold at
        zero is named as unstabilisable).

    Examples
    --------
    >>> from rotorfmu.linear import trim, linearize
    >>> from rotorfmu.linear.analysis import lqi
    >>> plant = linearize("crazyflie", trim("crazyflie"), inputs="wrench", wind_input=True)
    >>> limits = {"x": 0.1, "y": 0.1, "z": 0.1, "vx": 0.5, "vy": 0.5, "vz": 0.5,
    ...           "roll": 0.2, "pitch": 0.2, "yaw": 0.2, "wx": 2, "wy": 2, "wz": 2}
    >>> design = lqi(plant, limits, {"thrust": 0.09, "Mx": 2e-4, "My": 2e-4, "Mz": 2e-5},
    ...              {"x": 0.05, "y": 0.05, "z": 0.05})
    >>> design.controller.state_labels
    ['int_x', 'int_y', 'int_z']
    >>> bool(design.poles.real.max() < 0)
    True
    """
    outputs = list(integral_limits)
    augmented, Ci = augment(sys, outputs)
    limits = dict(state_limits)
    limits.update({f"int_{y}": v for y, v in integral_limits.items()})
    try:
        inner = analysis.lqr(augmented, limits, input_limits, disturbances)
    except DesignError as error:
        raise DesignError(f"lqi: {error}") from None
    n = sys.nstates
    K = inner.K
    rows = [i for i, u in enumerate(sys.input_labels) if u in input_limits]
    Kx, Ki = K[rows, :n], K[rows, n:]
    k = len(outputs)
    if sys.isdtime(strict=True):
        Ac, Bc = np.eye(k), sys.dt * Ci
    else:
        Ac, Bc = np.zeros((k, k)), Ci
    controller = control.ss(
        Ac,
        Bc,
        -Ki,
        -Kx,
        sys.dt,
        states=[f"int_{y}" for y in outputs],
        inputs=list(sys.state_labels),
        outputs=[sys.input_labels[i] for i in rows],
        name="LQI controller",
    )
    cl = closed_loop_with(sys, controller)
    return LQIDesign(
        K=K,
        integrals=tuple(outputs),
        controller=controller,
        closed_loop=cl,
        poles=np.linalg.eigvals(np.asarray(cl.A, dtype=float)),
        augmented=inner,
        plant=sys,
    )
