"""Control analyses of a linear model: modes, rank tests, LQR, pole placement, margins.

Thin layers over python-control 0.10 and scipy, each chosen to be numerically sound
at the scales of a multirotor (rotor speeds ~1e3 rad/s next to angles ~1e-1 rad):

- :func:`modes` groups eigenvalues and labels each group with the states that
  take part in it (diagonal of the spectral projector, i.e. participation factors,
  which stay meaningful for the repeated integrators at hover).
- :func:`controllability`, :func:`observability` use a staircase (orthogonalised
  Krylov) rank and the PBH test on a balanced model; the Kalman matrix rank is
  reported only to show how wrong it is.
- :func:`kalman`, :func:`lqg` (estimation), :func:`lqi` (integral action) and
  :func:`sweep` (modes across forward speed) live in their own modules and are
  re-exported here.
- :func:`margins` computes gain and phase margins from a frequency response,
  ``control.margin(control.frd(L, w))``: on discrete loops python-control 0.10's
  ``margin(L)`` is wrong. :func:`gain_range_by_eigenvalues` and
  :func:`phase_margin_by_eigenvalues` check them by closed-loop eigenvalues.
"""

import math
import warnings
from dataclasses import dataclass

import control
import numpy as np

from . import feedback
from .checks import (
    DesignError,
    balance,
    reachable_basis,
    require_detectable,
    require_stabilisable,
    require_stable,
    spectral_projector,
    unreachable_modes,
    weights_square_root,
)
from .feedback import DISTURBANCE_INPUTS

# --------------------------------------------------------------------------- modes

_GROUPS = (
    (("x", "y", "z"), "position"),
    (("vx", "vy", "vz"), "velocity"),
    (("roll", "pitch", "yaw"), "attitude"),
    (("wx", "wy", "wz"), "body rate"),
)


_INTEGRATOR = 1e-7
"""|s| below which an eigenvalue is an integrator (shown as exactly 0, no damping)."""


@dataclass(frozen=True)
class Mode:
    """One eigenvalue (or a group of equal ones, or a complex pair) of a linear model.

    Attributes
    ----------
    eigenvalue : complex
        Continuous-time eigenvalue s (for a discrete model, log(z)/dt), Im >= 0.
    multiplicity : int
        How many times it occurs (a complex pair counts once).
    time_constant : float
        -1/Re(s), s (inf for an integrator, negative if unstable).
    natural_frequency : float
        |s|, rad/s.
    damping : float
        -Re(s)/|s| (nan for an integrator, s = 0: it has no damping).
    participation : dict
        State name -> participation (diagonal of the spectral projector, summing to
        the number of eigenvalues in the group), the largest first.
    label : str
        The participating states and what they are, e.g. ``"vx, vy (velocity)"``.
    """

    eigenvalue: complex
    multiplicity: int
    time_constant: float
    natural_frequency: float
    damping: float
    participation: dict
    label: str

    @property
    def kind(self):
        """``"integrator"``, ``"real"``, ``"oscillatory"``, or ``"unstable ..."``."""
        s = self.eigenvalue
        tol = 1e-9 * max(1.0, abs(s))
        if abs(s) < _INTEGRATOR:
            return "integrator"
        base = "oscillatory" if abs(s.imag) > tol else "real"
        return f"unstable {base}" if s.real > tol else base

    def describe(self):
        """A one-line summary."""
        s = self.eigenvalue
        value = f"{s.real:.6g}" + (f" +- {s.imag:.6g}j" if s.imag else "")
        extra = ""
        if self.kind == "oscillatory":
            extra = f", wn {self.natural_frequency:.4g} rad/s, zeta {self.damping:.3f}"
        elif self.kind == "real":
            extra = f", tau {self.time_constant:.4g} s"
        return f"{value:>24} x{self.multiplicity}  {self.kind}{extra}: {self.label}"


def _rotor_list(rotor):
    """``rotor_speed1..4`` for a run of consecutive rotors, ``rotor_speed1, 3`` otherwise."""
    numbers = [int(s[len("rotor_speed") :]) for s in rotor]
    if len(numbers) == 1:
        return rotor[0]
    if numbers == list(range(numbers[0], numbers[0] + len(numbers))):
        return f"rotor_speed{numbers[0]}..{numbers[-1]}"
    return "rotor_speed" + ", ".join(str(k) for k in numbers)


def _label(names):
    rotor = [s for s in names if s.startswith("rotor_speed")]
    parts = [s for s in names if not s.startswith("rotor_speed")]
    kinds = []
    for group, what in _GROUPS:
        if any(s in group for s in parts) and what not in kinds:
            kinds.append(what)
    if rotor:
        parts.append(_rotor_list(rotor))
        kinds.append("motor lag")
    text = ", ".join(parts)
    return f"{text} ({', '.join(kinds)})" if kinds else text


def _clusters(eigenvalues, tol):
    """Groups of indices of equal eigenvalues; a complex pair joins its conjugate."""
    left = list(range(len(eigenvalues)))
    groups = []
    while left:
        i = left.pop(0)
        lam = eigenvalues[i]
        members = [i] + [
            k for k in left if abs(eigenvalues[k] - lam) <= tol or abs(eigenvalues[k] - np.conj(lam)) <= tol
        ]
        left = [k for k in left if k not in members]
        groups.append(members)
    return groups


def modes(sys, threshold=0.2):
    """The modes of a linear model, slowest first, labelled by the states in them.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous or discrete; a discrete model's eigenvalues z are shown as
        s = log(z) / dt.
    threshold : float, optional
        A state is named in a mode's label if its participation is at least this
        fraction of the mode's largest.

    Returns
    -------
    list of Mode

    Examples
    --------
    >>> from rotorfmu.linear import trim, linearize
    >>> from rotorfmu.linear.analysis import modes
    >>> op = trim("crazyflie")
    >>> for m in modes(linearize("crazyflie", op))[:3]:
    ...     print(m.kind, m.multiplicity, m.label)
    integrator 6 x, y, z, roll, pitch, yaw (position, attitude)
    real 1 vz (velocity)
    real 2 vx, vy (velocity)
    """
    A = np.asarray(sys.A, dtype=float)
    names = list(sys.state_labels)
    lam = np.linalg.eigvals(A)
    scale = max(1.0, float(np.max(np.abs(lam))) if lam.size else 1.0)
    tol = 1e-6 * scale
    result = []
    for members in _clusters(lam, tol):
        centre = lam[members].mean()
        centre = complex(centre.real, abs(lam[members[0]].imag))

        def inside(z, centre=centre):
            return abs(z - centre) <= tol or abs(z - np.conj(centre)) <= tol

        weights = np.real(np.diag(spectral_projector(A, inside)))
        order = np.argsort(-np.abs(weights))
        top = abs(weights[order[0]])
        participation = {names[i]: float(weights[i]) for i in order if abs(weights[i]) >= threshold * top}
        labelled = [s for s in names if s in participation]
        s = centre
        if sys.isdtime():
            s = complex(np.log(complex(centre))) / sys.dt
            s = complex(s.real, abs(s.imag))
        pair = abs(s.imag) > 1e-9 * max(1.0, abs(s))
        multiplicity = len(members) // 2 if pair else len(members)
        if abs(s) < _INTEGRATOR:
            s, pair = 0j, False  # rounding leaves -7.9e-18; an integrator is exactly 0
        s = complex(s.real if abs(s.real) > 1e-12 * abs(s) else 0.0, s.imag if pair else 0.0)
        wn = abs(s)
        result.append(
            Mode(
                eigenvalue=s,
                multiplicity=multiplicity,
                time_constant=math.inf if s.real == 0.0 else -1.0 / s.real,
                natural_frequency=wn,
                damping=-s.real / wn if wn > 0 else math.nan,
                participation=participation,
                label=_label(labelled),
            )
        )
    result.sort(key=lambda m: (-m.eigenvalue.real, m.eigenvalue.imag))
    return result


# --------------------------------------------------------------- rank tests


@dataclass(frozen=True)
class RankTest:
    """Controllability (or observability) of a linear model.

    Attributes
    ----------
    rank : int
        Dimension of the controllable (observable) subspace by the staircase test.
    n : int
        Number of states.
    pbh_margin : float
        min over eigenvalues s of sigma_min([s I - A, B]) / ||[A, B]|| on the balanced
        model (dual for observability): the distance to losing the property.
    uncontrollable : tuple of complex
        Distinct eigenvalues the PBH test finds uncontrollable (unobservable).
    kalman_rank : int
        numpy's rank of [B, AB, ..., A^(n-1) B] (not to be trusted: shown for contrast).
    """

    rank: int
    n: int
    pbh_margin: float
    uncontrollable: tuple
    kalman_rank: int

    @property
    def full(self):
        """True if the rank is n."""
        return self.rank == self.n


def staircase_rank(A, B, rtol=1e-9):
    """Dimension of the controllable subspace (:func:`~rotorfmu.linear.checks.reachable_basis`)."""
    return reachable_basis(A, B, rtol).shape[1]


def pbh(A, B, rtol=1e-8):
    """PBH test: (margin, uncontrollable eigenvalues) with margin = min_s sigma_min([sI-A, B])/||[A,B]||."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    n = A.shape[0]
    norm = max(np.linalg.norm(np.hstack([A, B]), 2), 1e-300)
    margin = math.inf
    bad = []
    eigenvalues = np.linalg.eigvals(A)
    scale = max(1.0, float(np.max(np.abs(eigenvalues))) if eigenvalues.size else 1.0)
    for members in _clusters(eigenvalues, 1e-6 * scale):
        lam = eigenvalues[members[0]]
        sigma = np.linalg.svd(np.hstack([lam * np.eye(n) - A, B]), compute_uv=False)[-1] / norm
        margin = min(margin, sigma)
        if sigma < rtol:
            bad.append(complex(lam))
    return float(margin), tuple(bad)


def _rank_test(A, B):
    n = A.shape[0]
    Ab, Bb, _ = balance(A, B, np.zeros((0, n)))
    Bb = Bb / np.maximum(np.linalg.norm(Bb, axis=0), 1e-300)
    margin, bad = pbh(Ab, Bb)
    kalman = int(np.linalg.matrix_rank(control.ctrb(A, B)))
    return RankTest(rank=staircase_rank(Ab, Bb), n=n, pbh_margin=margin, uncontrollable=bad, kalman_rank=kalman)


def controllability(sys):
    """Controllability by the staircase and PBH tests (balanced model).

    Examples
    --------
    >>> from rotorfmu.linear import trim, linearize
    >>> from rotorfmu.linear.analysis import controllability
    >>> test = controllability(linearize("crazyflie", trim("crazyflie")))
    >>> test.rank, test.n, test.kalman_rank < 16
    (16, 16, True)
    """
    return _rank_test(np.asarray(sys.A, dtype=float), np.asarray(sys.B, dtype=float))


def observability(sys):
    """Observability from the system's outputs (the dual of :func:`controllability`).

    Examples
    --------
    >>> from rotorfmu.linear import trim, linearize
    >>> from rotorfmu.linear.analysis import observability
    >>> op = trim("crazyflie")
    >>> observability(linearize("crazyflie", op, outputs=["x", "y", "z"])).rank
    13
    >>> observability(linearize("crazyflie", op, outputs=["x", "y", "z", "yaw"])).rank
    16
    """
    return _rank_test(np.asarray(sys.A, dtype=float).T, np.asarray(sys.C, dtype=float).T)


# ----------------------------------------------------------- state feedback


def bryson_weights(names, limits):
    """diag(1 / limit^2) for the named signals; a signal without a limit weighs 0.

    Parameters
    ----------
    names : sequence of str
        Signal names in order (e.g. ``sys.state_labels``).
    limits : dict
        Name -> largest acceptable deviation (Bryson's rule). A key may also be a
        prefix ending in ``*`` (``"rotor_speed*"``).
    """
    weights = np.zeros(len(names))
    for key, limit in limits.items():
        matched = [i for i, s in enumerate(names) if s == key or (key.endswith("*") and s.startswith(key[:-1]))]
        if not matched:
            raise ValueError(f"no signal called {key!r}; signals are {list(names)}")
        for i in matched:
            weights[i] = 0.0 if limit is None or math.isinf(limit) else 1.0 / float(limit) ** 2
    return np.diag(weights)


@dataclass(frozen=True)
class StateFeedback:
    """A state-feedback design u = -K (x - x0) (deviations from the operating point).

    Attributes
    ----------
    K : ndarray (m, n)
        Gain matrix, inputs x states, in the plant's units.
    closed_loop : control.StateSpace
        x' = (A - B K) x + B K r: inputs are state references ``<state>_ref``.
    poles : ndarray
        Closed-loop eigenvalues.
    Q, R : ndarray or None
        LQR weights (None for pole placement).
    plant : control.StateSpace or None
        The plant it was designed on (its input names say what K commands).
    """

    K: np.ndarray
    closed_loop: object
    poles: np.ndarray
    Q: object = None
    R: object = None
    plant: object = None


def closed_loop(sys, K):
    """x' = (A - B K) x + B K r [+ B_d d], with the state references r as inputs ``<state>_ref``.

    Continuous or discrete (u[k] = -K (x[k] - r[k])). The outputs are the plant's. The
    disturbance inputs (:data:`DISTURBANCE_INPUTS`, rows of K that are zero) stay
    inputs, after the references.
    """
    A, B, C = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C))
    D = np.asarray(sys.D, dtype=float)
    K = np.asarray(K, dtype=float)
    d = [i for i, u in enumerate(sys.input_labels) if u in DISTURBANCE_INPUTS and not np.any(K[i])]
    Acl = A - B @ K
    return control.ss(
        Acl,
        np.hstack([B @ K, B[:, d]]),
        C - D @ K,
        np.hstack([D @ K, D[:, d]]),
        sys.dt,
        states=list(sys.state_labels),
        inputs=[f"{s}_ref" for s in sys.state_labels] + [sys.input_labels[i] for i in d],
        outputs=list(sys.output_labels),
        name=f"{sys.name} closed loop",
    )


def split_inputs(sys, input_limits, disturbances=None):
    """(control input indices, disturbance input indices) of a plant for a design.

    An input is a disturbance if it is named in ``disturbances`` or in
    :data:`DISTURBANCE_INPUTS` and has no limit; every other input needs a limit.
    """
    names = list(sys.input_labels)
    extra = set(disturbances or ())
    unknown = sorted(extra - set(names))
    if unknown:
        raise DesignError(f"disturbances {unknown} are not inputs of the plant; inputs are {names}")
    control_inputs, disturbance_inputs, missing = [], [], []
    for i, name in enumerate(names):
        if name in input_limits:
            control_inputs.append(i)
        elif name in extra or name in DISTURBANCE_INPUTS:
            disturbance_inputs.append(i)
        else:
            missing.append(name)
    if missing:
        raise DesignError(
            f"inputs {missing} have no limit: give each a limit in input_limits "
            f"(Bryson's rule) or name it in disturbances=[...]"
        )
    if not control_inputs:
        raise DesignError("no control input has a limit")
    return control_inputs, disturbance_inputs


def lqr(sys, state_limits, input_limits, disturbances=None):
    """LQR with Bryson-rule weights, continuous or discrete (python-control lqr/dlqr).

    Parameters
    ----------
    sys : control.StateSpace
        Plant with named states and inputs (e.g. from :func:`~rotorfmu.linear.linearize`).
    state_limits, input_limits : dict
        Name -> acceptable deviation; Q = diag(1/x_max^2), R = diag(1/u_max^2).
        Every control input needs a limit.
    disturbances : sequence of str, optional
        Inputs that are disturbances, not controls (the wind inputs ``wind_x``,
        ``wind_y``, ``wind_z`` are by default): they get no limit, and their rows of K
        are zero.

    Returns
    -------
    StateFeedback

    Raises
    ------
    DesignError
        If a mode that does not decay is out of reach of the inputs (not
        stabilisable) or seen by no weighted state (not detectable through Q), naming
        it and its states; or if the result is not strictly stable.

    Examples
    --------
    >>> from rotorfmu.linear import trim, linearize
    >>> from rotorfmu.linear.analysis import lqr
    >>> op = trim("crazyflie")
    >>> plant = linearize("crazyflie", op, inputs="wrench")
    >>> mg = 0.03 * 9.81
    >>> design = lqr(plant,
    ...     {"x": 0.1, "y": 0.1, "z": 0.1, "vx": 0.5, "vy": 0.5, "vz": 0.5,
    ...      "roll": 0.2, "pitch": 0.2, "yaw": 0.2, "wx": 2, "wy": 2, "wz": 2},
    ...     {"thrust": 0.3 * mg, "Mx": 2e-4, "My": 2e-4, "Mz": 2e-5})
    >>> bool(max(design.poles.real) < 0)
    True
    """
    controls, _ = split_inputs(sys, input_limits, disturbances)
    names = list(sys.state_labels)
    Q = bryson_weights(names, state_limits)
    R = bryson_weights([sys.input_labels[i] for i in controls], input_limits)
    if np.any(np.diag(R) == 0):
        raise DesignError(
            "every control input needs a finite limit; "
            f"infinite: {[sys.input_labels[i] for i, r in zip(controls, np.diag(R)) if r == 0]}"
        )
    A = np.asarray(sys.A, dtype=float)
    B = np.asarray(sys.B, dtype=float)[:, controls]
    discrete = sys.isdtime(strict=True)
    require_stabilisable(A, B, names, discrete, "the inputs", "no feedback can make it decay (is an actuator missing?)")
    require_detectable(
        A,
        weights_square_root(Q),
        names,
        discrete,
        "the state weights",
        "give one of these states a limit in state_limits, or the design leaves it drifting",
    )
    solve = control.dlqr if discrete else control.lqr
    Kc, _, poles = solve(A, B, Q, R)
    K = np.zeros((sys.ninputs, sys.nstates))
    K[controls, :] = np.asarray(Kc)
    require_stable(poles, discrete, "the LQR closed loop")
    return StateFeedback(K=K, closed_loop=closed_loop(sys, K), poles=np.asarray(poles), Q=Q, R=R, plant=sys)


def place(sys, poles, allow_unstable=False):
    """Pole placement (python-control ``place``, scipy's robust method).

    Each pole may be repeated at most as many times as there are inputs. Inputs
    named in :data:`DISTURBANCE_INPUTS` are not used (their rows of K are zero).

    Raises
    ------
    DesignError
        If a mode is out of reach of the inputs (naming it: its pole cannot be
        moved), if a requested pole is not strictly stable (unless
        ``allow_unstable``), or if the placement misses.

    Examples
    --------
    >>> import numpy as np
    >>> from rotorfmu.linear import trim, linearize
    >>> from rotorfmu.linear.analysis import place
    >>> plant = linearize("crazyflie", trim("crazyflie"), motors=False, inputs="wrench")
    >>> poles = [-2, -2.5, -3, -3.5, -4, -4.5, -5, -6, -7, -8, -9, -10]
    >>> design = place(plant, poles)
    >>> np.allclose(np.sort(design.poles.real), np.sort(poles))
    True
    """
    names = list(sys.state_labels)
    discrete = sys.isdtime(strict=True)
    controls = [i for i, s in enumerate(sys.input_labels) if s not in DISTURBANCE_INPUTS]
    wanted = np.sort_complex(np.asarray(poles, dtype=complex).ravel())
    if len(wanted) != sys.nstates:
        raise DesignError(f"place: {len(wanted)} poles for {sys.nstates} states")
    if not allow_unstable:
        require_stable(wanted, discrete, "the requested pole set")
    A = np.asarray(sys.A, dtype=float)
    B = np.asarray(sys.B, dtype=float)[:, controls]
    hidden = unreachable_modes(A, B, names, discrete, only_unstable=False)
    if hidden:
        raise DesignError(
            "place: the inputs cannot move "
            + "; ".join(m.describe(discrete) for m in hidden)
            + ": pole placement needs every mode reachable (use lqr, which only needs "
            "the non-decaying ones)"
        )
    with warnings.catch_warnings():
        # scipy's YT iteration warns when it stops improving robustness; the poles
        # themselves are checked below.
        warnings.filterwarnings("ignore", message="Convergence was not reached")
        Kc = np.asarray(control.place(A, B, poles))
    K = np.zeros((sys.ninputs, sys.nstates))
    K[controls, :] = Kc
    cl = closed_loop(sys, K)
    achieved = np.linalg.eigvals(cl.A)
    if not np.allclose(np.sort_complex(achieved), wanted, rtol=1e-6, atol=1e-8):
        raise DesignError(f"pole placement missed: wanted {wanted}, got {np.sort_complex(achieved)}")
    return StateFeedback(K=K, closed_loop=cl, poles=achieved, plant=sys)


# ------------------------------------------------------------------ margins


def input_index(sys, channel):
    """The index of an input given by name or index."""
    if isinstance(channel, str):
        try:
            return list(sys.input_labels).index(channel)
        except ValueError:
            raise ValueError(f"no input {channel!r}; inputs are {list(sys.input_labels)}") from None
    return int(channel)


def loop_at_input(sys, K, channel):
    """The loop transfer L broken at one plant input, the other channels closed.

    With u = -K x, breaking input j gives L = K_j (sI - A + B_o K_o)^-1 B_j (o: the
    other inputs), in python-control's negative-feedback convention: the closed
    loop is stable iff 1 + L has no unstable zeros. Discrete plants give a discrete L.

    ``K`` may also be any design with a dynamic controller (LQI, LQG) or the
    controller itself: see :func:`rotorfmu.linear.feedback.loop_at_input`.

    Returns
    -------
    control.StateSpace
        SISO, input ``<name>_in``, output ``<name>_out``.
    """
    return feedback.loop_at_input(sys, K, channel)


def frequency_grid(loop, points=4000, low=1e-3, high=1e4):
    """Log-spaced frequencies, rad/s; for a discrete loop they stop short of pi/dt."""
    if loop.isdtime(strict=True):
        high = min(high, 0.999999 * math.pi / loop.dt)
    return np.logspace(math.log10(low), math.log10(high), points)


@dataclass(frozen=True)
class Margins:
    """Stability margins of a SISO loop, from its frequency response.

    Attributes
    ----------
    gain_margin : float
        The gain margin python-control reports (closest to 1 in dB).
    phase_margin : float
        deg.
    phase_crossover, gain_crossover : float
        rad/s, where the phase is -180 deg and where |L| = 1.
    lower_gain, upper_gain : float
        The loop stays stable for gain scalings in (lower_gain, upper_gain), from all
        crossings of the negative real axis, including those at w = 0 and, for a
        discrete loop, at the Nyquist frequency pi/dt.
    stability_margin : float
        min |1 + L| over the frequency grid, the distance of the Nyquist curve from
        -1 (= 1/||S||_inf).
    """

    gain_margin: float
    phase_margin: float
    phase_crossover: float
    gain_crossover: float
    lower_gain: float
    upper_gain: float
    stability_margin: float


def _end_point_crossings(loop):
    """Gains 1/|L| where the frequency response is real and negative at its ends.

    A grid misses these: at w = 0 (z = 1) and, for a discrete loop, at the Nyquist
    frequency (z = -1), where L is real. A negative real L there puts a closed-loop
    pole on the stability boundary at gain 1/|L|.
    """
    points = [1.0, -1.0] if loop.isdtime(strict=True) else [0.0]
    gains = []
    for z in points:
        with np.errstate(all="ignore"):
            value = complex(np.squeeze(loop(z, warn_infinite=False)))
        if np.isfinite(value) and value.real < 0 and abs(value.imag) <= 1e-9 * abs(value):
            gains.append(1.0 / abs(value))
    return gains


def margins(loop, omega=None):
    """Gain and phase margins from the frequency response: margin(frd(L, w)).

    Parameters
    ----------
    loop : control.LTI
        SISO loop transfer (e.g. from :func:`loop_at_input`), continuous or discrete.
    omega : array_like, optional
        Frequencies, rad/s (default :func:`frequency_grid`).

    Returns
    -------
    Margins

    Examples
    --------
    >>> import control
    >>> L = control.tf([4], [1, 2, 1]) * control.tf([1], [0.1, 1])   # 4 / ((s+1)^2 (0.1 s+1))
    >>> m = margins(L)          # phase -180 deg at w = sqrt(21), where |L| = 4 / 24.2
    >>> round(m.upper_gain, 3), round(m.phase_crossover ** 2, 3), round(m.phase_margin, 1)
    (6.05, 21.0, 50.7)
    """
    w = frequency_grid(loop) if omega is None else np.asarray(omega, dtype=float)
    response = control.frd(loop, w)
    gm, pm, wpc, wgc = control.margin(response)
    all_gm = list(np.atleast_1d(control.stability_margins(response, returnall=True)[0]))
    all_gm += _end_point_crossings(loop)
    below = [g for g in all_gm if g < 1.0]
    above = [g for g in all_gm if g > 1.0]
    return Margins(
        gain_margin=float(gm),
        phase_margin=float(pm),
        phase_crossover=float(wpc),
        gain_crossover=float(wgc),
        lower_gain=float(max(below)) if below else 0.0,
        upper_gain=float(min(above)) if above else math.inf,
        stability_margin=float(np.min(np.abs(1.0 + np.squeeze(response.frdata)))),
    )


def root_locus(loop, gains, ax=None):
    """python-control's root locus of ``loop`` (gain scaled by ``gains``), its axes labelled in units.

    Parameters
    ----------
    loop : control.StateSpace
        A loop transfer, e.g. :func:`loop_at_input`.
    gains : array_like
        The loop gain scalings k to draw.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default the current axes).

    Returns
    -------
    matplotlib.axes.Axes
        s-plane axes ``Re(s) (1/s)`` and ``Im(s) (rad/s)``; a discrete loop's z-plane is
        dimensionless (``Re(z)``, ``Im(z)``). The aspect ratio is left free, so limits
        set afterwards hold.
    """
    import matplotlib.pyplot as plt

    ax = ax if ax is not None else plt.gca()
    control.root_locus_plot(loop, gains=gains, ax=ax)
    ax.set_aspect("auto")  # python-control fixes it, which would override the limits
    if control.isdtime(loop, strict=True):
        ax.set_xlabel("Re(z)")
        ax.set_ylabel("Im(z)")
    else:
        ax.set_xlabel("Re(s) (1/s)")
        ax.set_ylabel("Im(s) (rad/s)")
    return ax


def _stable(matrix, discrete):
    lam = np.linalg.eigvals(matrix)
    return bool(np.max(np.abs(lam)) < 1.0) if discrete else bool(np.max(lam.real) < 0.0)


def _boundary(stable_at, start, stop, points=400, iterations=60):
    """First k from start toward stop (geometric scan) where stable_at(k) fails, refined by bisection."""
    grid = np.geomspace(start, stop, points)
    previous = start
    for k in grid[1:]:
        if not stable_at(k):
            good, bad = previous, k
            for _ in range(iterations):
                middle = math.sqrt(good * bad)
                if stable_at(middle):
                    good = middle
                else:
                    bad = middle
            return math.sqrt(good * bad)
        previous = k
    return 0.0 if stop < start else math.inf


def _split_at(sys, K, channel):
    """(A - B_o K_o, B_j K_j, discrete?): the loop with all channels but ``channel`` closed, and that channel's term."""
    j = input_index(sys, channel)
    A, B = np.asarray(sys.A, dtype=float), np.asarray(sys.B, dtype=float)
    K = np.asarray(K, dtype=float)
    others = [i for i in range(B.shape[1]) if i != j]
    return A - B[:, others] @ K[others, :], np.outer(B[:, j], K[j, :]), sys.isdtime(strict=True)


def gain_range_by_eigenvalues(sys, K, channel, low=1e-4, high=1e4):
    """(lower, upper): the loop at ``channel`` scaled by k is stable for lower < k < upper.

    Closed-loop eigenvalues of A - B_o K_o - k B_j K_j, scanned geometrically from k = 1
    and bisected: an independent check of :func:`margins`' gain limits.
    """
    Ac, BK, discrete = _split_at(sys, K, channel)

    def stable_at(k):
        return _stable(Ac - k * BK, discrete)

    if not stable_at(1.0):
        raise ValueError("the nominal closed loop is unstable")
    return _boundary(stable_at, 1.0, low), _boundary(stable_at, 1.0, high)


def phase_margin_by_eigenvalues(sys, K, channel, points=3600):
    """The smallest phase shift (deg) of the loop at ``channel`` that destabilises it.

    The loop gain is replaced by exp(-+ i phi) (a pure phase lag or lead) and the
    eigenvalues of the complex closed-loop matrix A - B_o K_o - exp(-+ i phi) B_j K_j
    are checked: an independent check of :func:`margins`' phase margin.
    """
    Ac, BK, discrete = _split_at(sys, K, channel)
    best = math.inf
    for sign in (-1.0, 1.0):

        def stable_at(phi, sign=sign):
            return _stable(Ac - np.exp(sign * 1j * math.radians(phi)) * BK, discrete)

        grid = np.linspace(0.0, 180.0, points)
        for a, b in zip(grid[:-1], grid[1:]):
            if not stable_at(b):
                for _ in range(60):
                    m = 0.5 * (a + b)
                    a, b = (m, b) if stable_at(m) else (a, m)
                best = min(best, 0.5 * (a + b))
                break
    return best


# ---------------------------------------------------------- time responses


def discretize(sys, dt, method="zoh"):
    """The model sampled at the control rate (zero-order hold by default), names kept."""
    return control.sample_system(sys, dt, method=method, name=f"{sys.name} {1 / dt:g} Hz")


def step_specs(design, state, T=None, settling=0.02, rise=(0.1, 0.9)):
    """Step-response specifications of a closed loop for a unit step in one state's reference.

    Parameters
    ----------
    design : StateFeedback
        From :func:`lqr` or :func:`place`.
    state : str
        The state whose reference steps by 1 (its unit).
    T : float, optional
        Simulated time, s (default: python-control's choice).

    Returns
    -------
    dict
        ``rise_time``, ``settling_time`` (s), ``overshoot`` (%), and ``peaks``: the
        largest |output| of every output per unit step.

    Examples
    --------
    >>> from rotorfmu.linear import trim, linearize
    >>> from rotorfmu.linear.analysis import place, step_specs
    >>> plant = linearize("crazyflie", trim("crazyflie"), motors=False, inputs="wrench")
    >>> design = place(plant, [-2, -2.5, -3, -3.5, -4, -4.5, -5, -6, -7, -8, -9, -10])
    >>> specs = step_specs(design, "x", T=10)
    >>> specs["overshoot"] < 1.0
    True
    """
    cl = design.closed_loop
    i = list(cl.output_labels).index(state)
    sub = cl[:, f"{state}_ref"]
    timepts = (
        None
        if T is None
        else np.linspace(0.0, T, 4001)
        if not cl.isdtime(strict=True)
        else np.arange(0.0, T + 0.5 * cl.dt, cl.dt)
    )
    info = control.step_info(sub[i, 0], timepts, SettlingTimeThreshold=settling, RiseTimeLimits=rise)
    response = control.step_response(sub, timepts)
    y = np.squeeze(response.outputs)
    peaks = {name: float(np.max(np.abs(y[k]))) for k, name in enumerate(cl.output_labels)}
    return {
        "rise_time": info["RiseTime"],
        "settling_time": info["SettlingTime"],
        "overshoot": info["Overshoot"],
        "peaks": peaks,
    }


# ------------------------------------------------- designs in their own modules

_ELSEWHERE = {
    "kalman": "estimation",
    "lqg": "estimation",
    "Estimator": "estimation",
    "LQGDesign": "estimation",
    "lqi": "integral",
    "LQIDesign": "integral",
    "closed_loop_with": "feedback",
    "controller_of": "feedback",
    "sweep": "sweep",
    "plot_sweep": "sweep",
    "transfer_function": "transfer",
    "minimal_channel": "transfer",
    "subsystem": "transfer",
    "DesignError": "checks",
}


def __getattr__(name):
    # imported on first use: those modules build on this one
    module = _ELSEWHERE.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(f"{__package__}.{module}"), name)


def __dir__():
    return sorted(list(globals()) + list(_ELSEWHERE))
