"""RotorPy's ``BatchedMultirotorParams`` and ``BatchedMultirotor``: a batch of vehicles, each its own FMUs.

``BatchedMultirotorParams(list_of_quad_params, num_drones, device)`` keeps one RotorPy
``quad_params`` dict per vehicle (checked as :class:`~rotorfmu.vehicles.multirotor.Multirotor`
checks one, the vehicle's index in every message) and RotorPy's per-vehicle arrays
(``mass`` (B, 1), ``inertia`` (B, 3, 3), ...; numpy); its ``update_*`` methods change one
vehicle (domain randomisation). ``BatchedMultirotor`` describes the batch's vehicles for
:func:`rotorfmu.simulate.simulate_batch`: each vehicle runs the Multirotor and Motors
FMUs (and the ControlAbstraction for anything but motor speeds) with its own parameters;
its ``step`` and ``statedot`` serve scripts that step the batch themselves, on the same
equations compiled (:mod:`rotorfmu.batch.direct`). ``integrator`` is accepted and ignored:
the body is integrated by fixed-step RK4 with the exact first-order motor response, as for
one vehicle.
"""

import numpy as np

from ..errors import UserError
from ..frontend.vehicle import STATE_KEYS, checked_params
from ..models.checks import MAX_ROTORS
from ..models.control_abstractions import MODES
from ..models.integrators import rk4_substeps
from ..parameters import fmu_parameters
from .arrays import Kind, batch_of, to_numpy
from .direct import Stepper
from .equations import vehicle_column

INTEGRATORS = ("dopri5", "rk4")


def _prefixed(what, index, error):
    return UserError(f"{what} vehicle {index}: {error}")


class BatchedMultirotorParams:
    """RotorPy's per-vehicle parameters of a batch.

    Parameters
    ----------
    multirotor_params_list : list of dict
        One RotorPy ``quad_params`` dict per vehicle (the same dict may repeat).
    num_drones : int
        The batch size; must be the list's length.
    device : str or torch.device
        Accepted for RotorPy's signature (everything runs on the CPU, in C).

    Raises
    ------
    UserError
        A list of the wrong length, rotor counts that differ, or a parameter out of its
        bounds: one line naming the vehicle index and the bound.
    """

    def __init__(self, multirotor_params_list, num_drones, device="cpu"):
        params = list(multirotor_params_list)
        if len(params) != int(num_drones):
            raise UserError(f"BatchedMultirotorParams: {len(params)} parameter sets for num_drones = {num_drones}")
        self.num_drones = int(num_drones)
        self.device = device
        checked = {}
        self._params = []
        for i, p in enumerate(params):
            key = id(p)
            if key not in checked:
                try:
                    checked[key] = checked_params(p, "quad_params")
                except UserError as error:
                    raise _prefixed("BatchedMultirotorParams", i, error) from None
            self._params.append(checked[key])
        self._own = np.zeros(self.num_drones, dtype=bool)  # a vehicle's dict is its own (copy on write)
        self.num_rotors = int(self._params[0]["num_rotors"])
        for i, p in enumerate(self._params):
            if int(p["num_rotors"]) != self.num_rotors:
                raise UserError(
                    f"BatchedMultirotorParams vehicle {i}: num_rotors = {p['num_rotors']}, vehicle 0 has "
                    f"{self.num_rotors} (a batch has one rotor count)"
                )
        self.g = 9.81
        self._arrays()

    def _arrays(self):
        p = self._params
        column = lambda key: np.array([[float(q[key])] for q in p])  # noqa: E731
        for key in ("mass", "k_eta", "k_m", "k_flap", "k_h", "tau_m", "rotor_speed_min", "rotor_speed_max"):
            setattr(self, key, column(key))
        for key in ("k_w", "k_v", "kp_att", "kd_att"):
            setattr(self, key, column(key))
        self.motor_noise = np.array([[abs(float(q["motor_noise_std"]))] for q in p])
        self.inertia = np.array(
            [
                [[q["Ixx"], q["Ixy"], q["Ixz"]], [q["Ixy"], q["Iyy"], q["Iyz"]], [q["Ixz"], q["Iyz"], q["Izz"]]]
                for q in p
            ],
            dtype=float,
        )
        self.drag_matrix = np.array([np.diag([q["c_Dx"], q["c_Dy"], q["c_Dz"]]) for q in p], dtype=float)
        self.rotor_drag_matrix = np.array([np.diag([q["k_d"], q["k_d"], q["k_z"]]) for q in p], dtype=float)
        self.rotor_dir_np = np.array([q["rotor_directions"] for q in p])
        self.rotor_pos = [q["rotor_pos"] for q in p]
        self.weight = np.zeros((self.num_drones, 3))
        self.weight[:, 2] = -self.mass[:, 0] * self.g
        self._columns = None
        self.revision = getattr(self, "revision", -1) + 1

    def vehicle_columns(self):
        """Every vehicle's parameters as one row of the compiled equations (:func:`.equations.vehicle_column`)."""
        if self._columns is None:
            by_dict = {}
            for p in self._params:
                if id(p) not in by_dict:
                    by_dict[id(p)] = vehicle_column(p)
            self._columns = np.array([by_dict[id(p)] for p in self._params])
        return self._columns

    def quad_params(self, index):
        """Vehicle ``index``'s checked ``quad_params`` dict (do not modify: use the ``update_*`` methods)."""
        return self._params[index]

    def _update(self, idx, what, **values):
        for i in np.atleast_1d(np.arange(self.num_drones)[idx]):
            i = int(i)
            p = self._params[i] if self._own[i] else {**self._params[i]}
            p.update({k: float(v) if np.ndim(v) == 0 else v for k, v in values.items() if v is not None})
            try:
                p = checked_params(p, "quad_params")
            except UserError as error:
                raise _prefixed(f"BatchedMultirotorParams.{what}", i, error) from None
            self._params[i], self._own[i] = p, True
        self._arrays()

    def update_mass(self, idx, mass):
        """Set the mass of vehicle(s) ``idx`` (kg)."""
        self._update(idx, "update_mass", mass=_scalar(mass))

    def update_thrust_and_rotor_params(self, idx, k_eta=None, k_m=None, rotor_pos=None):
        """Set ``k_eta``, ``k_m`` and/or the rotor positions of vehicle(s) ``idx`` (None keeps a value)."""
        if rotor_pos is not None:
            rotor_pos = {k: to_numpy(v) for k, v in dict(rotor_pos).items()}
        self._update(idx, "update_thrust_and_rotor_params", k_eta=_scalar(k_eta), k_m=_scalar(k_m), rotor_pos=rotor_pos)

    def update_inertia(self, idx, Ixx=None, Iyy=None, Izz=None):
        """Set the principal inertias of vehicle(s) ``idx`` (kg m^2; None keeps a value)."""
        self._update(idx, "update_inertia", Ixx=_scalar(Ixx), Iyy=_scalar(Iyy), Izz=_scalar(Izz))

    def update_drag(self, idx, c_Dx=None, c_Dy=None, c_Dz=None, k_d=None, k_z=None):
        """Set the drag coefficients of vehicle(s) ``idx`` (None keeps a value)."""
        self._update(
            idx,
            "update_drag",
            c_Dx=_scalar(c_Dx),
            c_Dy=_scalar(c_Dy),
            c_Dz=_scalar(c_Dz),
            k_d=_scalar(k_d),
            k_z=_scalar(k_z),
        )


def _scalar(value):
    return None if value is None else float(to_numpy(value).reshape(-1)[0])


def initial_state_arrays(initial_states, num_drones, num_rotors, what):
    """RotorPy's batched initial-state dict as numpy arrays, each checked to be (B, n)."""
    if not isinstance(initial_states, dict):
        raise UserError(f"{what}: initial_states must be a dict of (num_drones, n) arrays")
    out = {}
    for key, n in {**STATE_KEYS, "rotor_speeds": num_rotors}.items():
        if key not in initial_states:
            raise UserError(f"{what}: initial_states lacks {key!r}")
        out[key] = batch_of(initial_states[key], num_drones, n, f"{what} initial_states[{key!r}]")
    wind = initial_states.get("wind")
    out["wind"] = (
        np.zeros((num_drones, 3)) if wind is None else batch_of(wind, num_drones, 3, f"{what} initial_states['wind']")
    )
    for key, array in out.items():
        bad = np.flatnonzero(~np.isfinite(array).all(axis=1))
        if bad.size:
            raise UserError(
                f"{what} vehicle {bad[0]}: initial_states[{key!r}] = {array[bad[0]].tolist()} is not finite"
            )
    zero = np.flatnonzero(~out["q"].any(axis=1))
    if zero.size:
        raise UserError(f"{what} vehicle {zero[0]}: initial_states['q'] = [0, 0, 0, 0] is not a rotation")
    return out


class BatchedMultirotor:
    """RotorPy's ``BatchedMultirotor``: the batch's vehicles, for :func:`rotorfmu.simulate.simulate_batch`.

    Parameters
    ----------
    batched_params : BatchedMultirotorParams
    num_drones : int
    initial_states : dict
        ``x`` (B, 3), ``v`` (B, 3), ``q`` (B, 4), ``w`` (B, 3), ``wind`` (B, 3), ``rotor_speeds``
        (B, n): torch tensors or numpy arrays.
    device : str or torch.device
    control_abstraction : str
        What the controller commands (RotorPy's seven abstractions).
    aero : bool
    integrator : {"dopri5", "rk4"}
        Accepted and ignored (fixed-step RK4 with the exact motor response).
    """

    def __init__(
        self,
        batched_params,
        num_drones,
        initial_states,
        device="cpu",
        control_abstraction="cmd_motor_speeds",
        aero=True,
        integrator="dopri5",
    ):
        if not isinstance(batched_params, BatchedMultirotorParams):
            raise UserError(
                "BatchedMultirotor: batched_params must be a BatchedMultirotorParams, "
                f"got {type(batched_params).__name__}"
            )
        if int(num_drones) != batched_params.num_drones:
            raise UserError(
                f"BatchedMultirotor: num_drones = {num_drones}, "
                f"the parameters have {batched_params.num_drones} vehicles"
            )
        if control_abstraction not in MODES:
            raise UserError(
                f"BatchedMultirotor control_abstraction = {control_abstraction!r}: choose one of {', '.join(MODES)}"
            )
        if integrator not in INTEGRATORS:
            raise UserError(f"BatchedMultirotor integrator = {integrator!r}: choose one of {', '.join(INTEGRATORS)}")
        self.params = batched_params
        self.num_drones = int(num_drones)
        self.device = device
        self.kind = Kind(*(initial_states or {}).values(), device=device)
        self.initial_states = initial_states
        self.control_abstraction = control_abstraction
        self.aero = bool(aero)
        self.integrator = integrator
        initial_state_arrays(initial_states, self.num_drones, batched_params.num_rotors, "BatchedMultirotor")

    def step(self, state, control, t_step, idxs=None):
        """RotorPy's ``step``: the vehicles ``idxs`` ``t_step`` s later, each command held.

        The command goes through the vehicle's control abstraction and is clipped to the
        motors' range; the rotor speeds follow their exact first-order response; the body is
        integrated by fixed-step RK4 in the sub-steps its FMU takes (the equations of the
        Multirotor, Motors and ControlAbstraction FMUs, compiled: :mod:`rotorfmu.batch.direct`).
        Each vehicle has its own parameters.

        Parameters
        ----------
        state : dict
            ``x`` (B, 3), ``v`` (B, 3), ``q`` (B, 4), ``w`` (B, 3), ``wind`` (B, 3, optional),
            ``rotor_speeds`` (B, n): torch tensors or numpy arrays. Rows outside ``idxs`` are
            not read (they may be NaN).
        control : dict
            The command at the vehicle's ``control_abstraction`` (e.g.
            :meth:`BatchedSE3Control.update`'s output), (B, k) each.
        t_step : float
            s (> 0).
        idxs : sequence of int, optional
            The vehicles to step (default all).

        Returns
        -------
        dict
            The new ``x, v, q, w, wind, rotor_speeds``, (B, ...) float64, of the caller's
            kind (tensors for tensors, numpy for numpy); NaN outside ``idxs`` (``q`` there is
            (nan, nan, nan, 1)), as RotorPy's. Motor noise (``motor_noise_std``) is drawn from
            numpy's generator.

        Raises
        ------
        UserError
            Mismatched batch sizes, an index outside the batch, a non-finite state or
            command of a vehicle in ``idxs``: one line naming the vehicle.
        """
        return self._stepper().step(state, control, t_step, idxs)

    def statedot(self, state, control, t_step=None, idxs=None):
        """RotorPy's ``statedot``: ``{'vdot': (B, 3), 'wdot': (B, 3)}`` at ``state``, zeros outside ``idxs``.

        The world acceleration and the body angular acceleration at the state's rotor speeds
        and wind (``control`` is checked as :meth:`step` checks it; ``t_step`` is unused, as in
        RotorPy). Same kinds, shapes and errors as :meth:`step`.
        """
        return self._stepper().statedot(state, control, t_step, idxs)

    def _stepper(self):
        stepper = self.__dict__.get("_direct")
        if stepper is None:
            stepper = self._direct = Stepper(self)
        return stepper

    @property
    def num_rotors(self):
        """The rotor count of every vehicle of the batch."""
        return self.params.num_rotors

    def loop_rate(self, index):
        """The fastest gain (1/s) of vehicle ``index``'s low-level loop (sets the RK4 sub-steps)."""
        p = self.params.quad_params(index)
        if self.control_abstraction == "cmd_ctbr":
            return float(p["k_w"])
        if self.control_abstraction in ("cmd_ctatt", "cmd_vel", "cmd_acc"):
            return float(p["kd_att"])
        return 0.0

    def fmu_parameters(self, index, state, t_step, seed):
        """``{component.variable: value}`` of vehicle ``index`` starting from ``state`` (rows of the state arrays)."""
        p = self.params.quad_params(index)
        # the part that depends on quad_params alone, once per dict (kept with it: its id stays its own)
        cache = self.__dict__.setdefault("_static", {})
        owner, static = cache.get((id(p), t_step), (None, None))
        if owner is not p:
            static = self._static_parameters(index, p, t_step)
            cache[(id(p), t_step)] = (p, static)
        out = dict(static)
        for key in STATE_KEYS:
            out.update({f"vehicle.{key}0[{i}]": float(v) for i, v in enumerate(state[key], start=1)})
        speeds = list(state["rotor_speeds"]) + [0.0] * (MAX_ROTORS - self.num_rotors)
        out.update({f"motors.rotor_speeds0[{i}]": float(v) for i, v in enumerate(speeds, start=1)})
        out["motors.seed"] = int(seed)
        return out

    def _static_parameters(self, index, p, t_step):
        vehicle = {
            **fmu_parameters.multirotor(p),
            "aero": self.aero,
            "substeps": rk4_substeps(float(p["tau_m"]), t_step, self.loop_rate(index)),
            "rotor_coupling": 2,
            "enable_ground": False,
        }
        out = {f"vehicle.{k}": v for k, v in vehicle.items()}
        out.update({f"motors.{k}": v for k, v in fmu_parameters.motors(p).items()})
        if self.control_abstraction != "cmd_motor_speeds":
            abstraction = {
                "control_abstraction": MODES.index(self.control_abstraction),
                **fmu_parameters.abstraction(p),
            }
            out.update({f"abstraction.{k}": v for k, v in abstraction.items()})
        return out
