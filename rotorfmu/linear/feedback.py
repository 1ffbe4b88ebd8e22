"""Any design as one linear controller, and the loops it makes with the plant.

Every design of this package — a gain K (LQR, pole placement), LQI, LQG — is, about
the operating point, a linear controller acting on the state error e = s - r:

    xc' = Ac xc + Bc e          (xc[k+1] = ... for a discrete design)
    u   = Cc xc + Dc e

with u the plant's control inputs (deviations) and r the reference in state
coordinates (the operating point, or a step of it). A static gain has no state
(Dc = -K); LQI's state is the integrals of the chosen outputs; LQG's is the state
estimate. :func:`controller_of` gives that controller as a ``control.StateSpace``
(inputs: the state names, outputs: the plant's input names), :func:`closed_loop_with`
closes it around the plant, and :func:`loop_at_input` breaks the loop at one input.

Working on the error is exact for references on the position and the heading: at a
trim the dynamics do not depend on x, y, z or yaw (their columns of A are zero), so
x - r obeys the same equations as x.
"""

import control
import numpy as np

DISTURBANCE_INPUTS = ("wind_x", "wind_y", "wind_z")
"""Inputs that are disturbances by name: they get no limit and no gain."""


def _blocks(ctrl):
    return tuple(
        np.asarray(m, dtype=float).reshape(shape)
        for m, shape in (
            (ctrl.A, (ctrl.nstates, ctrl.nstates)),
            (ctrl.B, (ctrl.nstates, ctrl.ninputs)),
            (ctrl.C, (ctrl.noutputs, ctrl.nstates)),
            (ctrl.D, (ctrl.noutputs, ctrl.ninputs)),
        )
    )


def static_controller(sys, K):
    """u = -K e as a stateless controller (inputs: states, outputs: the plant's control inputs).

    Rows of K for the disturbance inputs (:data:`DISTURBANCE_INPUTS`), which are zero in
    a design, are left out: those inputs stay inputs of the closed loop.
    """
    K = np.asarray(K, dtype=float)
    if K.shape != (sys.ninputs, sys.nstates):
        raise ValueError(f"K is {K.shape[0]} x {K.shape[1]}; the plant needs {sys.ninputs} x {sys.nstates}")
    rows = [i for i, u in enumerate(sys.input_labels) if u not in DISTURBANCE_INPUTS or np.any(K[i])]
    return control.ss(
        np.zeros((0, 0)),
        np.zeros((0, sys.nstates)),
        np.zeros((len(rows), 0)),
        -K[rows],
        sys.dt if sys.isdtime(strict=True) else 0,
        inputs=list(sys.state_labels),
        outputs=[sys.input_labels[i] for i in rows],
        name="state feedback",
    )


def controller_of(design, sys=None):
    """The controller of a design: a gain array, a StateFeedback, an LQI or LQG result, or a StateSpace.

    Parameters
    ----------
    design : array_like, StateFeedback, LQIDesign, LQGDesign or control.StateSpace
    sys : control.StateSpace, optional
        The plant (needed for a bare gain array).
    """
    if isinstance(design, control.StateSpace):
        return design
    controller = getattr(design, "controller", None)
    if controller is not None:
        return controller
    K = getattr(design, "K", design)
    if sys is None:
        raise ValueError("a bare gain needs the plant: controller_of(K, sys)")
    return static_controller(sys, K)


def _plant_matrices(sys, ctrl):
    """A, B (columns in the controller's output order), the disturbance columns, and the discreteness."""
    inputs = list(sys.input_labels)
    missing = [u for u in ctrl.output_labels if u not in inputs]
    if missing:
        raise ValueError(f"the controller drives {missing}, which the plant does not have (inputs {inputs})")
    states = list(sys.state_labels)
    if list(ctrl.input_labels) != states:
        raise ValueError(f"the controller reads {list(ctrl.input_labels)}, the plant's states are {states}")
    A = np.asarray(sys.A, dtype=float)
    B = np.asarray(sys.B, dtype=float)
    used = [inputs.index(u) for u in ctrl.output_labels]
    others = [i for i in range(len(inputs)) if i not in used]
    return A, B[:, used], B[:, others], [inputs[i] for i in others]


def closed_loop_with(sys, design):
    """The plant with the controller of ``design`` closed around it.

    States: the plant's, then the controller's (``<name>``). Inputs: the state
    references ``<state>_ref``, then the plant's inputs the controller does not drive
    (disturbances such as ``wind_x``). Outputs: the plant's outputs, then the control
    inputs (``<input>``) the controller commands.
    """
    ctrl = controller_of(design, sys)
    A, Bu, Bd, disturbances = _plant_matrices(sys, ctrl)
    Ac, Bc, Cc, Dc = _blocks(ctrl)
    nc = Ac.shape[0]
    C = np.asarray(sys.C, dtype=float)
    D = np.asarray(sys.D, dtype=float)
    inputs = list(sys.input_labels)
    Du = D[:, [inputs.index(u) for u in ctrl.output_labels]]
    Dd = D[:, [inputs.index(d) for d in disturbances]]
    Acl = np.block([[A + Bu @ Dc, Bu @ Cc], [Bc, Ac]])
    Bcl = np.block([[-Bu @ Dc, Bd], [-Bc, np.zeros((nc, Bd.shape[1]))]])
    Ccl = np.block([[C + Du @ Dc, Du @ Cc], [Dc, Cc]])
    Dcl = np.block([[-Du @ Dc, Dd], [-Dc, np.zeros((Dc.shape[0], Bd.shape[1]))]])
    return control.ss(
        Acl,
        Bcl,
        Ccl,
        Dcl,
        sys.dt,
        states=list(sys.state_labels) + [f"{s}_c" if s in sys.state_labels else s for s in ctrl.state_labels],
        inputs=[f"{s}_ref" for s in sys.state_labels] + disturbances,
        outputs=list(sys.output_labels) + [f"{u}_cmd" for u in ctrl.output_labels],
        name=f"{sys.name} closed loop",
    )


def loop_at_input(sys, design, channel):
    """The loop transfer L broken at one plant input, every other channel closed.

    Works for any controller (static or dynamic). Injecting v at input j and reading
    what the controller commands there, u_j = -L v, in python-control's
    negative-feedback convention: the closed loop is stable iff 1 + L has no unstable
    zeros (with L stable, as here).

    Returns
    -------
    control.StateSpace
        SISO, input ``<name>_in``, output ``<name>_out``; discrete for a discrete plant.
    """
    ctrl = controller_of(design, sys)
    A, Bu, _, _ = _plant_matrices(sys, ctrl)
    Ac, Bc, Cc, Dc = _blocks(ctrl)
    names = list(ctrl.output_labels)
    if isinstance(channel, str):
        if channel not in names:
            raise ValueError(f"no input {channel!r}; the controller drives {names}")
        j = names.index(channel)
    else:
        j = int(channel)
        channel = names[j]
    others = [i for i in range(len(names)) if i != j]
    Bo = Bu[:, others]
    Acl = np.block([[A + Bo @ Dc[others], Bo @ Cc[others]], [Bc, Ac]])
    Bcl = np.vstack([Bu[:, [j]], np.zeros((Ac.shape[0], 1))])
    Ccl = -np.hstack([Dc[[j]], Cc[[j]]])
    return control.ss(
        Acl,
        Bcl,
        Ccl,
        np.zeros((1, 1)),
        sys.dt,
        inputs=[f"{channel}_in"],
        outputs=[f"{channel}_out"],
        name=f"loop at {channel}",
    )
