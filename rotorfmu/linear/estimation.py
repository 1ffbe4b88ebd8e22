"""State estimation (Kalman filter) and output feedback (LQG) on a linear model.

The steady-state Kalman filter of a plant x' = A x + B u + G w, y = C x + v, with
white process noise w (intensity W) and measurement noise v (intensity V):

    continuous:  xh' = A xh + B u + L (y - C xh),   L = P C^T V^-1,
                 A P + P A^T - P C^T V^-1 C P + G W G^T = 0
    discrete:    xh[k+1] = A xh[k] + B u[k] + L (y[k] - C xh[k]),   (predictor form)
                 L = A P C^T (C P C^T + V)^-1,  P the a-priori error covariance (DARE)

The Riccati equation has a stabilising solution only if every mode that does not
decay is seen by the sensors (detectable) and stirred by the noise (stabilisable);
:func:`kalman` checks both first and names the modes that fail, rather than returning
a filter with an eigenvalue on the stability boundary.
"""

import math
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg

from .checks import (
    DesignError,
    require_detectable,
    require_positive_definite,
    require_stabilisable,
    require_stable,
    weights_square_root,
)
from .feedback import DISTURBANCE_INPUTS, closed_loop_with, controller_of


@dataclass(frozen=True)
class Estimator:
    """A steady-state Kalman filter.

    Attributes
    ----------
    L : ndarray (n, m)
        Gain, states x measured outputs.
    P : ndarray (n, n)
        Steady error covariance (a priori for a discrete plant).
    poles : ndarray
        Eigenvalues of A - L C, the error dynamics.
    system : control.StateSpace
        The estimator: inputs the plant's control inputs then the measured outputs,
        outputs the state estimates ``<state>_hat``.
    outputs : tuple of str
        The measured outputs.
    G, W, V : ndarray
        Noise input matrix and intensities (process, measurement).
    C : ndarray (m, n)
        The measurement matrix.
    """

    L: np.ndarray
    P: np.ndarray
    poles: np.ndarray
    system: object
    outputs: tuple
    G: np.ndarray
    W: np.ndarray
    V: np.ndarray
    C: np.ndarray


def _measurement(sys, outputs):
    names = list(sys.output_labels)
    outputs = list(names if outputs is None else outputs)
    unknown = [y for y in outputs if y not in names]
    if unknown:
        raise DesignError(f"kalman: no output {unknown}; the plant's outputs are {names}")
    rows = [names.index(y) for y in outputs]
    D = np.asarray(sys.D, dtype=float)[rows]
    if np.any(D):
        raise DesignError("kalman: the measured outputs have a direct feedthrough D; use outputs y = C x")
    return outputs, np.asarray(sys.C, dtype=float)[rows]


def _variances(spec, names, what):
    unknown = [k for k in spec if k not in names]
    if unknown:
        raise DesignError(f"kalman: {what} names {unknown}, which are not among {list(names)}")
    for k, v in spec.items():
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
            raise DesignError(f"kalman: the variance of {k} is {v!r}; it must be finite and >= 0")


def _process(sys, process_noise):
    """(G, W): the noise input matrix and intensity from a covariance or a dict of names."""
    n = sys.nstates
    if isinstance(process_noise, dict):
        states, inputs = list(sys.state_labels), list(sys.input_labels)
        _variances(process_noise, states + inputs, "process_noise")
        B = np.asarray(sys.B, dtype=float)
        columns, variances = [], []
        for name, variance in process_noise.items():
            if name in inputs:
                columns.append(B[:, inputs.index(name)])
            else:
                column = np.zeros(n)
                column[states.index(name)] = 1.0
                columns.append(column)
            variances.append(float(variance))
        return np.column_stack(columns), np.diag(variances)
    W = np.atleast_2d(np.asarray(process_noise, dtype=float))
    if W.shape != (n, n):
        raise DesignError(
            f"kalman: process_noise is {W.shape[0]} x {W.shape[1]}; it must be {n} x {n} "
            "(a covariance on the states) or a dict of inputs/states to variances"
        )
    return np.eye(n), W


def _measurement_noise(outputs, measurement_noise):
    m = len(outputs)
    if isinstance(measurement_noise, dict):
        _variances(measurement_noise, outputs, "measurement_noise")
        missing = [y for y in outputs if y not in measurement_noise]
        if missing:
            raise DesignError(f"kalman: measurement_noise has no variance for {missing}")
        V = np.diag([float(measurement_noise[y]) for y in outputs])
    else:
        V = np.atleast_2d(np.asarray(measurement_noise, dtype=float))
        if V.shape != (m, m):
            raise DesignError(
                f"kalman: measurement_noise is {V.shape[0]} x {V.shape[1]}; {m} measured outputs need {m} x {m}"
            )
    require_positive_definite(V, "kalman: the measurement noise covariance")
    return V


def kalman(sys, outputs=None, process_noise=None, measurement_noise=None):
    """The steady-state Kalman filter of a linear plant (continuous or discrete, by the plant).

    Parameters
    ----------
    sys : control.StateSpace
        The plant, e.g. ``linearize(..., inputs="wrench", wind_input=True)``.
    outputs : sequence of str, optional
        The measured outputs (names of ``sys``'s outputs; default all).
    process_noise : ndarray (n, n) or dict
        An n x n covariance (intensity) on the states, or a dict of names to variances:
        a disturbance *input* (``"wind_x"``: the noise enters through its column of B,
        so wind is a noise source as it is), or a *state* (noise added to its
        derivative).
    measurement_noise : ndarray (m, m) or dict
        The covariance of the measured outputs, or a dict of every output to its variance.

    Returns
    -------
    Estimator

    Raises
    ------
    DesignError
        If a mode that does not decay is invisible to the outputs (undetectable: its
        estimate would never converge) or not stirred by the noise (the filter would
        stop correcting it), naming the mode and its states; or for malformed noise.

    Examples
    --------
    >>> from rotorfmu.linear import trim, linearize
    >>> from rotorfmu.linear.analysis import kalman
    >>> plant = linearize("crazyflie", trim("crazyflie"), inputs="wrench", wind_input=True)
    >>> noise = {"wind_x": 1, "wind_y": 1, "wind_z": 1, "wx": 1, "wy": 1, "wz": 1}
    >>> kalman(plant, ["x", "y", "z"], noise, {"x": 1e-4, "y": 1e-4, "z": 1e-4})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    rotorfmu.linear.checks.DesignError: kalman: not detectable: the outputs x, y, z do not see ... in yaw; ...
    >>> pose = ["x", "y", "z", "roll", "pitch", "yaw"]
    >>> filt = kalman(plant, pose, noise, {y: 1e-4 for y in pose})
    >>> bool(filt.poles.real.max() < 0), filt.L.shape
    (True, (16, 6))
    """
    if process_noise is None or measurement_noise is None:
        raise DesignError("kalman: give both process_noise and measurement_noise")
    outputs, C = _measurement(sys, outputs)
    G, W = _process(sys, process_noise)
    V = _measurement_noise(outputs, measurement_noise)
    names = list(sys.state_labels)
    discrete = sys.isdtime(strict=True)
    A = np.asarray(sys.A, dtype=float)
    try:
        require_detectable(
            A,
            C,
            names,
            discrete,
            f"the outputs {', '.join(outputs)}",
            "measure a state that sees it (its estimate would never converge)",
        )
        GW = G @ W @ G.T
        require_stabilisable(
            A,
            weights_square_root(GW).T,
            names,
            discrete,
            "the process noise",
            "add process noise that drives it (e.g. on the states named), or the filter stops correcting it",
        )
    except DesignError as error:
        raise DesignError(f"kalman: {error}") from None
    if discrete:
        P = scipy.linalg.solve_discrete_are(A.T, C.T, GW, V)
        L = A @ P @ C.T @ np.linalg.inv(C @ P @ C.T + V)
    else:
        P = scipy.linalg.solve_continuous_are(A.T, C.T, GW, V)
        L = P @ C.T @ np.linalg.inv(V)
    poles = np.linalg.eigvals(A - L @ C)
    require_stable(poles, discrete, "kalman: the estimator")
    inputs = [u for u in sys.input_labels if u not in DISTURBANCE_INPUTS]
    B = np.asarray(sys.B, dtype=float)[:, [list(sys.input_labels).index(u) for u in inputs]]
    system = control.ss(
        A - L @ C,
        np.hstack([B, L]),
        np.eye(len(names)),
        np.zeros((len(names), len(inputs) + len(outputs))),
        sys.dt,
        states=[f"{s}_hat" for s in names],
        inputs=inputs + [f"{y}_meas" for y in outputs],
        outputs=[f"{s}_hat" for s in names],
        name=f"{sys.name} Kalman filter",
    )
    return Estimator(L=L, P=0.5 * (P + P.T), poles=poles, system=system, outputs=tuple(outputs), G=G, W=W, V=V, C=C)


@dataclass(frozen=True)
class LQGDesign:
    """A state-feedback gain and a Kalman filter combined into one output-feedback controller.

    Attributes
    ----------
    K : ndarray
        The state-feedback gain (plant inputs x states).
    estimator : Estimator
    controller : control.StateSpace
        From the state error (only the measured combinations C e are used) to the
        control inputs: xh' = (A - B K - L C) xh + L C e, u = -K xh.
    closed_loop : control.StateSpace
        See :func:`rotorfmu.linear.feedback.closed_loop_with`.
    poles : ndarray
        Closed-loop eigenvalues: the design's and the estimator's (separation principle).
    plant : control.StateSpace
    """

    K: np.ndarray
    estimator: Estimator
    controller: object
    closed_loop: object
    poles: np.ndarray
    plant: object


def lqg(sys, design, estimator):
    """Output feedback from a state-feedback design and a Kalman filter (LQG).

    Parameters
    ----------
    sys : control.StateSpace
        The plant both were designed on.
    design : StateFeedback or array_like
        The gain (:func:`~rotorfmu.linear.analysis.lqr`, ``place``).
    estimator : Estimator
        From :func:`kalman`.

    Returns
    -------
    LQGDesign
        Its ``controller`` flies (:class:`~rotorfmu.linear.LinearStateFeedback`) and
        its loops can be broken (:func:`~rotorfmu.linear.analysis.loop_at_input`).
    """
    static = controller_of(design, sys)
    if static.nstates:
        raise DesignError("lqg: the design must be a static state feedback (LQR or pole placement)")
    K_used = -np.asarray(static.D, dtype=float)
    inputs = list(sys.input_labels)
    B = np.asarray(sys.B, dtype=float)[:, [inputs.index(u) for u in static.output_labels]]
    A = np.asarray(sys.A, dtype=float)
    L, C = estimator.L, estimator.C
    names = list(sys.state_labels)
    controller = control.ss(
        A - B @ K_used - L @ C,
        L @ C,
        -K_used,
        np.zeros_like(K_used),
        sys.dt,
        states=[f"{s}_hat" for s in names],
        inputs=names,
        outputs=list(static.output_labels),
        name="LQG controller",
    )
    cl = closed_loop_with(sys, controller)
    poles = np.linalg.eigvals(np.asarray(cl.A, dtype=float))
    require_stable(poles, sys.isdtime(strict=True), "lqg: the closed loop")
    K = np.zeros((sys.ninputs, sys.nstates))
    for row, u in enumerate(static.output_labels):
        K[inputs.index(u)] = K_used[row]
    return LQGDesign(K=K, estimator=estimator, controller=controller, closed_loop=cl, poles=poles, plant=sys)
