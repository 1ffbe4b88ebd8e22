"""Any design as a controller: from a RotorPy-style state to rotor commands.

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

import control
import numpy as np
import scipy.linalg

from ..errors import UserError
from ..models.checks import MAX_ROTORS
from ..models.linear_control import MAX_STATES
from ..models.motors import clipped_command
from ..models.rotation import euler_zyx_from_matrix, rotation_matrix
from .feedback import controller_of
from .linearize import WRENCH_INPUTS, allocation_matrix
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


def _rotor_map(vehicle, op, names):
    """(n x len(names)): rotor-speed deviations per unit of the controller's outputs."""
    n = len(op.rotor_speeds)
    names = list(names)
    if set(names) <= set(WRENCH_INPUTS):
        pinv = np.linalg.pinv(allocation_matrix(vehicle, op))
        return pinv[:, [WRENCH_INPUTS.index(u) for u in names]]
    M = np.zeros((n, len(names)))
    for col, u in enumerate(names):
        stem = u[len("cmd_") :] if u.startswith("cmd_") else u
        if not stem.startswith("rotor_speed") or not stem[len("rotor_speed") :].isdigit():
            raise ValueError(
                f"the design commands {u!r}; a flyable design commands the wrench {WRENCH_INPUTS} or the rotor speeds"
            )
        i = int(stem[len("rotor_speed") :]) - 1
        if not 0 <= i < n:
            raise ValueError(f"the design commands {u!r}; the vehicle has {n} rotors")
        M[i, col] = 1.0
    return M


def _names_for(inputs, n):
    if inputs == "wrench":
        return list(WRENCH_INPUTS)
    if inputs == "rotor_speeds":
        return [f"rotor_speed{i + 1}" for i in range(n)]
    raise ValueError(f"inputs = {inputs!r}; use 'wrench' or 'rotor_speeds'")


def _as_controller(vehicle, op, design, inputs):
    """(Ac, Bc, Cc, Dc, dt, output names) of any design, acting on the state error."""
    if isinstance(design, control.StateSpace) or hasattr(design, "controller"):
        ctrl = controller_of(design)
    elif getattr(design, "plant", None) is not None:
        ctrl = controller_of(design, design.plant)
    else:
        K = np.asarray(getattr(design, "K", design), dtype=float)
        names = _names_for(inputs or "wrench", len(op.rotor_speeds))
        if K.ndim != 2 or K.shape[0] != len(names):
            raise ValueError(
                f"K has {K.shape[0] if K.ndim == 2 else K.ndim} rows; {inputs or 'wrench'} inputs need {len(names)}"
            )
        states = list(op.state_names(motors=K.shape[1] > 12))
        if K.shape[1] != len(states):
            raise ValueError(f"K has {K.shape[1]} columns; the state has 12 or 12 + {len(op.rotor_speeds)}")
        ctrl = control.ss(
            np.zeros((0, 0)), np.zeros((0, len(states))), np.zeros((len(names), 0)), -K, inputs=states, outputs=names
        )
    nc, ns = ctrl.nstates, ctrl.ninputs
    blocks = [
        np.asarray(m, dtype=float).reshape(shape)
        for m, shape in (
            (ctrl.A, (nc, nc)),
            (ctrl.B, (nc, ns)),
            (ctrl.C, (ctrl.noutputs, nc)),
            (ctrl.D, (ctrl.noutputs, ns)),
        )
    ]
    dt = ctrl.dt if ctrl.isdtime(strict=True) else 0.0
    return (*blocks, float(dt or 0.0), list(ctrl.output_labels), list(ctrl.input_labels))


class LinearStateFeedback:
    """Any linear design flying a nonlinear vehicle about its operating point.

    With the state error e = s - s_ref(t), s_ref = s0 + t s0_dot (at a forward-flight
    trim the position reference moves with the trim velocity, x_ref = x_op + v_op t),
    the rotor commands are

        xc' = Ac xc + Bc e   (advanced with the error held over each step)
        u   = Omega_0 + M (Cc xc + Dc e),  clipped to the motors' range

    with M the pseudo-inverse of the linearised allocation for a wrench design (the
    identity for a rotor-speed design). A gain has no xc (Dc = -K); LQI's xc is the
    integrals, LQG's the state estimate.

    It runs three ways: :meth:`command` / :meth:`update` in Python (RotorPy's
    controller interface, e.g. with ``rotorpy``'s own Multirotor), as
    ``Environment(controller=law)``, and as the LinearController FMU of an SSP
    system with :meth:`fmu_parameters`.

    Parameters
    ----------
    vehicle : str or dict
    op : OperatingPoint
        The trim the design was made at.
    design : array_like, StateFeedback, LQIDesign, LQGDesign or control.StateSpace
        A gain K (12 or 12 + n states), or any design of :mod:`rotorfmu.linear.analysis`.
    inputs : {"wrench", "rotor_speeds"}, optional
        For a bare gain: the plant inputs it was designed for (default "wrench").
        A design knows its own.

    Examples
    --------
    >>> from rotorfmu.linear import trim, linearize
    >>> from rotorfmu.linear.analysis import place
    >>> op = trim("crazyflie")
    >>> plant = linearize("crazyflie", op, motors=False, inputs="wrench")
    >>> design = place(plant, [-2, -2.5, -3, -3.5, -4, -4.5, -5, -6, -7, -8, -9, -10])
    >>> law = LinearStateFeedback("crazyflie", op, design)
    >>> law.command(op.rotorpy_state()).round(2).tolist()     # at the trim: the trim speeds
    [1788.55, 1788.55, 1788.55, 1788.55]
    """

    component = "controller"
    fmu = "linear_controller"

    def __init__(self, vehicle, op, design, inputs=None):
        veh = Vehicle(vehicle)
        self.vehicle = vehicle
        self.op = op
        Ac, Bc, Cc, Dc, dt, outputs, states = _as_controller(vehicle, op, design, inputs)
        if len(states) not in (12, 12 + len(op.rotor_speeds)):
            raise ValueError(
                f"the design acts on {len(states)} states; a vehicle with {len(op.rotor_speeds)} "
                f"rotors has 12 or {12 + len(op.rotor_speeds)}"
            )
        M = _rotor_map(vehicle, op, outputs)
        self.Ac, self.Bc, self.Cc, self.Dc = Ac, Bc, M @ Cc, M @ Dc
        self.dt = dt
        self.K_rotor = -self.Dc
        self.with_motors = len(states) > 12
        self.num_rotors = len(op.rotor_speeds)
        self.s0 = op.state(motors=self.with_motors)
        self.s0_dot = np.zeros_like(self.s0)
        self.s0_dot[0:3] = op.v
        self.rotor_speed_min = veh.rotor_speed_min
        self.rotor_speed_max = veh.rotor_speed_max
        self.quad_params = veh.quad_params
        self._transitions = {}
        self.reset()

    @property
    def num_controller_states(self):
        """Size of xc (0 for a static gain)."""
        return self.Ac.shape[0]

    def reset(self):
        """Zero the controller state (integrals, estimate) and forget the last call."""
        self.xc = np.zeros(self.num_controller_states)
        self._last = None

    def deviation(self, state, t=0.0):
        """s - s_ref(t) for a state dict with ``x``, ``v``, ``q``, ``w`` (and ``rotor_speeds``)."""
        s = minimal_state(
            state["x"], state["v"], state["q"], state["w"], state["rotor_speeds"] if self.with_motors else None
        )
        d = s - self.s0 - t * self.s0_dot
        d[8] = math.remainder(d[8], 2 * math.pi)
        return d

    def command(self, state, t=0.0):
        """Commanded rotor speeds (rad/s) with the current xc, clipped to [rotor_speed_min, rotor_speed_max]."""
        u = self.op.rotor_speeds + self.Cc @ self.xc + self.Dc @ self.deviation(state, t)
        return np.array([clipped_command(float(c), self.rotor_speed_min, self.rotor_speed_max) for c in u])

    def transition(self, h):
        """(Ad, Bd): xc advanced over a step h with the error held (zero-order hold)."""
        nc = self.num_controller_states
        if self.dt:
            if abs(h - self.dt) > 1e-9 * self.dt:
                raise ValueError(f"the design is discrete with dt = {self.dt!r} s; it cannot step by {h!r} s")
            return self.Ac, self.Bc
        cached = self._transitions.get(h)
        if cached is None:
            ns = self.Bc.shape[1]
            big = np.zeros((nc + ns, nc + ns))
            big[:nc, :nc], big[:nc, nc:] = self.Ac, self.Bc
            E = scipy.linalg.expm(big * h)
            cached = self._transitions[h] = (E[:nc, :nc], E[:nc, nc:])
        return cached

    def update(self, t, state, flat_output=None):
        """RotorPy's controller interface: ``{"cmd_motor_speeds": ...}`` at time t.

        The controller state is first advanced from the previous call with the error
        seen then (so calls at the steps of a simulation are exact for the sampled loop).
        """
        if self._last is not None and self.num_controller_states:
            t_last, e_last = self._last
            if t > t_last:
                Ad, Bd = self.transition(t - t_last)
                self.xc = Ad @ self.xc + Bd @ e_last
        e = self.deviation(state, t)
        self._last = (t, e)
        return {"cmd_motor_speeds": self.command(state, t)}

    def fmu_parameters(self, sample_period=None):
        """The LinearController FMU's parameters, ``{name: value}``, every slot written.

        Parameters
        ----------
        sample_period : float, optional
            The communication step the FMU will take (needed for a continuous design
            with a controller state: xc is advanced by its zero-order-hold discretisation).
        """
        n, ns, nc = self.num_rotors, len(self.s0), self.num_controller_states
        if n > MAX_ROTORS or ns > MAX_STATES or nc > MAX_STATES:
            raise UserError(
                f"the LinearController FMU holds up to {MAX_ROTORS} rotors and {MAX_STATES} states "
                f"and controller states; this design has {n}, {ns} and {nc}"
            )
        if nc and not self.dt and not sample_period:
            raise UserError(
                "a continuous design with a controller state needs the FMU's step: fmu_parameters(sample_period=...)"
            )
        period = self.dt or (float(sample_period) if nc else 0.0)
        Ad, Bd = self.transition(period) if nc else (np.zeros((0, 0)), np.zeros((0, ns)))
        values = {
            "num_rotors": int(n),
            "num_states": int(ns),
            "num_controller_states": int(nc),
            "sample_period": float(period if nc else 0.0),
        }
        for name, matrix_, rows in (
            ("K", -self.Dc, MAX_ROTORS),
            ("Ad", Ad, MAX_STATES),
            ("Bd", Bd, MAX_STATES),
            ("Kc", -self.Cc, MAX_ROTORS),
        ):
            for i in range(rows):
                for j in range(MAX_STATES):
                    inside = i < matrix_.shape[0] and j < matrix_.shape[1]
                    values[f"{name}[{i + 1},{j + 1}]"] = float(matrix_[i, j]) if inside else 0.0
        for j in range(MAX_STATES):
            values[f"s0[{j + 1}]"] = float(self.s0[j]) if j < ns else 0.0
            values[f"s0_dot[{j + 1}]"] = float(self.s0_dot[j]) if j < ns else 0.0
        for i in range(MAX_ROTORS):
            values[f"u0[{i + 1}]"] = float(self.op.rotor_speeds[i]) if i < n else 0.0
        return values

    def parameter_set(self, name="linear_controller", sample_period=None):
        """:meth:`fmu_parameters` as a :class:`~rotorfmu.cosim.ssv.ParameterSet` (an ``.ssv``)."""
        from ..cosim.ssv import ParameterSet

        p = ParameterSet(name)
        for key, value in self.fmu_parameters(sample_period).items():
            p.add(key, value, "Integer" if isinstance(value, int) else "Real")
        return p

    def loop_rate(self):
        """The fastest closed-loop rate the law can excite, 1/s (for the integrator's sub-steps)."""
        rates = [np.max(np.abs(np.linalg.eigvals(self.Ac)))] if self.num_controller_states else []
        return float(max(rates + [0.0]))
