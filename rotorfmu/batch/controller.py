"""RotorPy's ``BatchedSE3Control``: the SE3Controller FMU of each vehicle, with per-vehicle gains."""

import numpy as np

from ..errors import UserError
from ..parameters import fmu_parameters
from .arrays import batch_of
from .direct import controller_update
from .equations import controller_column


class BatchedSE3Control:
    """RotorPy's ``BatchedSE3Control(batch_params, num_drones, device, kp_pos, kd_pos, kp_att, kd_att)``.

    Each vehicle's controller believes in that vehicle's parameters (``batch_params``), as
    RotorPy's does. Gains default as in RotorPy 3.0.0: ``kp_pos`` (6.5, 6.5, 15), ``kd_pos``
    (4, 4, 9), ``kp_att``/``kd_att`` from the parameters (``quad_params['kp_att']``, else
    3000; ``kd_att`` else 360).

    Parameters
    ----------
    batch_params : BatchedMultirotorParams
    num_drones : int
    device : str or torch.device
    kp_pos, kd_pos : array-like, optional
        (num_drones, 3) (or one row for all).
    kp_att, kd_att : array-like, optional
        (num_drones, 1) or (num_drones,).
    """

    def __init__(self, batch_params, num_drones, device="cpu", kp_pos=None, kd_pos=None, kp_att=None, kd_att=None):
        if int(num_drones) != batch_params.num_drones:
            raise UserError(
                f"BatchedSE3Control: num_drones = {num_drones}, the parameters have {batch_params.num_drones} vehicles"
            )
        n = int(num_drones)
        self.params = batch_params
        self.device = device
        self.num_drones = n
        self.kp_pos = batch_of([6.5, 6.5, 15.0] if kp_pos is None else kp_pos, n, 3, "BatchedSE3Control kp_pos")
        self.kd_pos = batch_of([4.0, 4.0, 9.0] if kd_pos is None else kd_pos, n, 3, "BatchedSE3Control kd_pos")
        self.kp_att = batch_of(batch_params.kp_att if kp_att is None else kp_att, n, 1, "BatchedSE3Control kp_att")
        self.kd_att = batch_of(batch_params.kd_att if kd_att is None else kd_att, n, 1, "BatchedSE3Control kd_att")
        self.kp_vel = 0.1 * self.kp_pos
        for name in ("kp_pos", "kd_pos", "kp_att", "kd_att"):
            values = getattr(self, name)
            bad = np.flatnonzero(~np.isfinite(values).all(axis=1))
            if bad.size:
                raise UserError(f"BatchedSE3Control vehicle {bad[0]}: {name} = {values[bad[0]].tolist()} is not finite")

    def update(self, t, states, flat_outputs, idxs=None):
        """RotorPy's ``update``: the SE(3) law's commands for the vehicles ``idxs``.

        The SE3Controller FMU's equations (:func:`rotorfmu.models.se3_control.se3_command`),
        compiled, each vehicle with its gains and its parameters.

        Parameters
        ----------
        t : float or array-like
            Unused by the law (RotorPy's signature).
        states : dict
            ``x``, ``v``, ``q``, ``w``: (B, 3/4) tensors or arrays.
        flat_outputs : dict
            ``x``, ``x_dot``, ``x_ddot`` (B, 3), ``yaw``, ``yaw_dot`` (B,) or (B, 1): a batched
            trajectory's ``update``.
        idxs : sequence of int, optional
            The vehicles to update (default all).

        Returns
        -------
        dict
            ``cmd_motor_speeds`` (B, n), ``cmd_motor_thrusts`` (B, n), ``cmd_thrust`` (B, 1),
            ``cmd_moment`` (B, 3), ``cmd_q`` (B, 4), ``cmd_w`` (B, 3), ``cmd_v`` (B, 3),
            ``cmd_acc`` (B, 3), float64 of the caller's kind; zeros outside ``idxs``.

        Raises
        ------
        UserError
            Mismatched batch sizes, an index outside the batch, a non-finite state or
            reference of a vehicle in ``idxs``: one line naming the vehicle.
        """
        return controller_update(self, t, states, flat_outputs, idxs)

    def columns(self):
        """Every vehicle's gains and constants as one row of the compiled law (:func:`.equations.controller_column`)."""
        gains = (self.kp_pos, self.kd_pos, self.kp_att, self.kd_att)
        key = (self.params.revision, *(np.asarray(g).tobytes() for g in gains))  # a script may set the gains
        if self.__dict__.get("_columns_key") != key:
            self._columns = np.array(
                [
                    controller_column(
                        self.params.quad_params(i), self.kp_pos[i], self.kd_pos[i], self.kp_att[i, 0], self.kd_att[i, 0]
                    )
                    for i in range(self.num_drones)
                ]
            )
            self._columns_key = key
        return self._columns

    def fmu_parameters(self, index):
        """``{component.variable: value}`` of vehicle ``index``'s SE3Controller FMU."""
        p = self.params.quad_params(index)
        cache = self.__dict__.setdefault("_bodies", {})  # per quad_params dict, kept with it
        owner, body = cache.get(id(p), (None, None))
        if owner is not p:
            body = fmu_parameters.body(p)
            cache[id(p)] = (p, body)
        values = {
            **body,
            **fmu_parameters.indexed("kp_pos", self.kp_pos[index]),
            **fmu_parameters.indexed("kd_pos", self.kd_pos[index]),
            "kp_att": float(self.kp_att[index, 0]),
            "kd_att": float(self.kd_att[index, 0]),
        }
        return {f"controller.{k}": (float(v) if isinstance(v, np.floating) else v) for k, v in values.items()}
