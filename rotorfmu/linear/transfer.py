"""One channel of a linear model as a clean transfer function, without slycot.

``control.tf(sys[i, j])`` of a 16-state model keeps every state: the modes the
channel cannot excite or see cancel only approximately, and the leftover numerator
coefficients (~1e-12 against ~1e4) turn into spurious zeros far out in the plane.
python-control's ``minreal`` for state-space models needs slycot. Here the channel
is first reduced to its minimal realisation — the part of the balanced model that
the input reaches (:func:`~rotorfmu.linear.checks.reachable_basis`), then the part
of that the output sees (the dual) — and only then converted, so every pole and
zero that remains is real.
"""

import control
import numpy as np
import scipy.linalg

from .checks import balance, reachable_basis


def minimal_channel(sys, input, output, rtol=1e-9):
    """The minimal state-space realisation of one channel (input, output) of ``sys``.

    Parameters
    ----------
    sys : control.StateSpace
    input, output : str or int
        Names (or indices) of the channel.

    Returns
    -------
    control.StateSpace
        SISO, as few states as the channel needs, names kept.
    """
    inputs, outputs = list(sys.input_labels), list(sys.output_labels)
    j = inputs.index(input) if isinstance(input, str) else int(input)
    i = outputs.index(output) if isinstance(output, str) else int(output)
    A = np.asarray(sys.A, dtype=float)
    b = np.asarray(sys.B, dtype=float)[:, [j]]
    c = np.asarray(sys.C, dtype=float)[[i], :]
    d = np.asarray(sys.D, dtype=float)[[i]][:, [j]]
    if A.shape[0]:
        A, b, c = balance(A, b, c)
        R = reachable_basis(A, b, rtol)
        A, b, c = R.T @ A @ R, R.T @ b, c @ R
        seen = reachable_basis(A.T, c.T, rtol)
        A, b, c = seen.T @ A @ seen, seen.T @ b, c @ seen
    return control.ss(
        A, b, c, d, sys.dt, inputs=[inputs[j]], outputs=[outputs[i]], name=f"{outputs[i]} from {inputs[j]}"
    )


def _clean(values, scale):
    values = np.asarray(values, dtype=complex)
    values = np.where(np.abs(values.real) < 1e-9 * scale, 1j * values.imag, values)
    return np.where(np.abs(values.imag) < 1e-9 * scale, values.real + 0j, values)


def _zeros_and_gain(A, b, c, d):
    """Zeros and high-frequency gain of a minimal SISO realisation.

    The relative degree r comes from the first Markov parameter c A^(r-1) b that is
    not negligible; the n - r zeros are the finite generalised eigenvalues of the
    system pencil [[A, b], [c, d]] - s [[I, 0], [0, 0]] of smallest magnitude (the others
    are infinite, up to rounding).
    """
    n = A.shape[0]
    if abs(float(d[0, 0])) > 0:
        r, gain = 0, float(d[0, 0])
    else:
        r, gain, power = None, 0.0, b
        bound = np.linalg.norm(c) * np.linalg.norm(b)
        for k in range(1, n + 1):
            markov = float((c @ power)[0, 0])
            if abs(markov) > 1e-9 * bound:
                r, gain = k, markov
                break
            bound *= max(np.linalg.norm(A, 2), 1e-300)
            power = A @ power
        if r is None:
            return np.zeros(0), 0.0
    if n - r <= 0:
        return np.zeros(0), gain
    M = np.block([[A, b], [c, d]])
    N = np.zeros_like(M)
    N[:n, :n] = np.eye(n)
    with np.errstate(all="ignore"):
        values = scipy.linalg.eigvals(M, N)
    values = values[np.isfinite(values)]
    return values[np.argsort(np.abs(values))][: n - r], gain


def transfer_function(sys, input, output, rtol=1e-9):
    """The transfer function of one channel, from its minimal realisation (zeros, poles, gain).

    Poles are the eigenvalues of the minimal realisation, zeros the finite zeros of
    its system pencil, the gain its first non-zero Markov parameter; values within
    1e-9 (relative) of the axes are put on them, so integrators are exactly 1/s.

    Examples
    --------
    >>> from rotorfmu.linear import trim, linearize
    >>> from rotorfmu.linear.analysis import transfer_function
    >>> plant = linearize("crazyflie", trim("crazyflie"), inputs="wrench")
    >>> G = transfer_function(plant, "My", "pitch")   # motor lag, rate damping, integrator
    >>> sorted(round(float(p.real), 4) for p in G.poles()), len(G.zeros())
    ([-13.8889, -0.3493, 0.0], 0)
    """
    channel = minimal_channel(sys, input, output, rtol)
    A, b, c, d = (
        np.asarray(m, dtype=float).reshape(shape)
        for m, shape in (
            (channel.A, (channel.nstates, channel.nstates)),
            (channel.B, (channel.nstates, 1)),
            (channel.C, (1, channel.nstates)),
            (channel.D, (1, 1)),
        )
    )
    poles = np.linalg.eigvals(A) if A.size else np.zeros(0)
    scale = max(1.0, float(np.max(np.abs(poles))) if poles.size else 1.0)
    zeros, gain = _zeros_and_gain(A, b, c, d)
    poles, zeros = _clean(poles, scale), _clean(zeros, scale)
    num = gain * np.real_if_close(np.poly(zeros)) if zeros.size else np.array([gain])
    den = np.real_if_close(np.poly(poles)) if poles.size else np.array([1.0])
    if sys.isdtime(strict=True):
        return control.tf(
            np.real(num),
            np.real(den),
            sys.dt,
            inputs=channel.input_labels,
            outputs=channel.output_labels,
            name=channel.name,
        )
    return control.tf(
        np.real(num), np.real(den), inputs=channel.input_labels, outputs=channel.output_labels, name=channel.name
    )


def subsystem(sys, inputs=None, outputs=None):
    """The plant restricted to some inputs and outputs (by name), state names kept.

    python-control 0.10's ``sys[outputs, inputs]`` renames the states; this keeps them,
    so the result still works with the designs and analyses of this package.
    """
    all_in, all_out = list(sys.input_labels), list(sys.output_labels)
    inputs = all_in if inputs is None else list(inputs)
    outputs = all_out if outputs is None else list(outputs)
    unknown = [u for u in inputs if u not in all_in] + [y for y in outputs if y not in all_out]
    if unknown:
        raise ValueError(f"no signal {unknown}; inputs are {all_in}, outputs {all_out}")
    j = [all_in.index(u) for u in inputs]
    i = [all_out.index(y) for y in outputs]
    return control.ss(
        sys.A,
        np.asarray(sys.B)[:, j],
        np.asarray(sys.C)[i],
        np.asarray(sys.D)[np.ix_(i, j)],
        sys.dt,
        states=list(sys.state_labels),
        inputs=inputs,
        outputs=outputs,
        name=sys.name,
    )
