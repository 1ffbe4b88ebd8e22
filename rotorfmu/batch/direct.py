"""The batch in the caller's own loop: ``BatchedMultirotor.step``/``statedot``, ``BatchedSE3Control.update``.

RotorPy's batched methods take the state (and the command, the reference) of every vehicle
as (B, n) tensors and work on the subset ``idxs``; vehicles outside it come back as RotorPy
returns them (NaN states, zero commands and derivatives). Here the arrays go to the compiled
equations (:mod:`.equations`, :mod:`.compiled`: the FMUs' models as native C, one call per
batch), each vehicle with its own parameters. Torch tensors in, float64 tensors out (on the
input's device); numpy in, numpy out, and torch is never imported.
"""

import numpy as np

from ..errors import UserError
from ..models.integrators import rk4_substeps
from . import equations
from .arrays import Kind, batch_of, to_numpy

STATE = (("x", 3), ("v", 3), ("q", 4), ("w", 3))


def vehicle_rows(idxs, num_drones, what):
    """``idxs`` (None: every vehicle; indices or a boolean mask, list, array or tensor) as a checked index array."""
    if idxs is None:
        return np.arange(num_drones)
    raw = to_numpy(idxs, dtype=None).reshape(-1)
    if raw.dtype == bool:  # a mask, as torch indexes with one
        if raw.shape[0] != num_drones:
            raise UserError(f"{what} idxs: a mask of {raw.shape[0]} values for {num_drones} vehicles")
        return np.flatnonzero(raw)
    rows = raw.astype(np.float64)
    whole = rows.astype(np.intp)
    bad = np.flatnonzero((whole != rows) | (whole < 0) | (whole >= num_drones))
    if bad.size:
        raise UserError(f"{what} idxs[{bad[0]}] = {rows[bad[0]]:g}: a vehicle index in 0 .. {num_drones - 1}")
    return whole


def _finite(array, rows, what, key):
    sub = array[rows]
    if np.isfinite(sub).all():
        return sub
    bad = np.flatnonzero(~np.isfinite(sub).all(axis=1))
    if bad.size:
        i = rows[bad[0]]
        values = sub[bad[0]].tolist()
        raise UserError(f"{what} vehicle {i}: {key} = {values[0] if len(values) == 1 else values} is not finite")
    return sub


def checked(values, key, num_drones, width, rows, what, label):
    """``values[key]`` as an (B, width) array, its rows ``rows`` finite (the culprit named)."""
    if key not in values:
        raise UserError(f"{what}: {label} lacks {key!r}")
    array = batch_of(values[key], num_drones, width, f"{what} {label}[{key!r}]")
    return _finite(array, rows, what, f"{label}[{key!r}]")


def state_rows(state, num_drones, num_rotors, rows, what, rotors=True):
    """x, v, q, w (and the rotor speeds) of vehicles ``rows``, one (len(rows), 13 [+ n]) array."""
    if not isinstance(state, dict):
        raise UserError(f"{what}: the state must be a dict of (num_drones, n) arrays or tensors")
    parts = [checked(state, key, num_drones, n, rows, what, "state") for key, n in STATE]
    zero = np.flatnonzero(~parts[2].any(axis=1))
    if zero.size:
        raise UserError(f"{what} vehicle {rows[zero[0]]}: state['q'] = [0, 0, 0, 0] is not a rotation")
    if rotors:
        parts.append(checked(state, "rotor_speeds", num_drones, num_rotors, rows, what, "state"))
    return np.hstack(parts)


def wind_rows(state, num_drones, rows, what):
    """The state's wind of vehicles ``rows`` (still air if the state has none)."""
    if state.get("wind") is None:
        return np.zeros((len(rows), 3))
    return checked(state, "wind", num_drones, 3, rows, what, "state")


def command_rows(vehicle, control, rows, what):
    """The command of vehicles ``rows`` at the vehicle's abstraction: one array per key it reads."""
    n, B = vehicle.num_rotors, vehicle.num_drones
    if not isinstance(control, dict):
        raise UserError(f"{what}: the control must be a dict of (num_drones, n) arrays or tensors")
    names = equations.MODE_INPUTS[vehicle.control_abstraction]
    return [checked(control, k, B, equations.command_size(k, n), rows, what, "control") for k in names]


def _full(rows, values, num_drones, fill):
    out = np.full((num_drones, values.shape[1]), fill)
    out[rows] = values
    return out


class Stepper:
    """``BatchedMultirotor``'s ``step`` and ``statedot`` on the compiled equations (see the module text)."""

    def __init__(self, vehicle):
        self.vehicle = vehicle
        self.rng = np.random.default_rng()

    def _columns(self, rows):
        return self.vehicle.params.vehicle_columns()[rows]

    def commanded_speeds(self, state_13, control, rows, what):
        """The abstraction's commanded rotor speeds (unclipped), (len(rows), n)."""
        parts = command_rows(self.vehicle, control, rows, what)
        mode = self.vehicle.control_abstraction
        if mode == "cmd_motor_speeds":
            return parts[0]
        function = equations.compiled("abstraction", mode, self.vehicle.num_rotors)
        return function(len(rows), state_13, np.hstack(parts), self._columns(rows))[0]

    def step(self, state, control, t_step, idxs):
        """RotorPy's ``BatchedMultirotor.step`` (see :meth:`rotorfmu.batch.vehicle.BatchedMultirotor.step`)."""
        v = self.vehicle
        what = "BatchedMultirotor.step"
        h = float(to_numpy(t_step))
        if not (np.isfinite(h) and h > 0):
            raise UserError(f"{what} t_step = {h:g}: must be a positive number of seconds")
        B, n = v.num_drones, v.num_rotors
        rows = vehicle_rows(idxs, B, what)
        s = state_rows(state, B, n, rows, what)
        wind = wind_rows(state, B, rows, what)
        speeds = self.commanded_speeds(s[:, :13], control, rows, what)
        params = v.params
        columns = self._columns(rows)
        out = np.empty_like(s)
        substeps = np.array([rk4_substeps(params.tau_m[i, 0], h, v.loop_rate(i)) for i in rows], dtype=int)
        for k in np.unique(substeps):
            group = np.flatnonzero(substeps == k)
            function = equations.compiled("plant_step", n, v.aero, int(k))
            out[group] = function(len(group), s[group], speeds[group], wind[group], columns[group], np.array([h]))[0]
        rotor = out[:, 13:]
        noise = params.motor_noise[rows]
        if noise.any():
            rotor += self.rng.normal(size=rotor.shape) * noise
        np.clip(rotor, params.rotor_speed_min[rows], params.rotor_speed_max[rows], out=rotor)
        result = {key: _full(rows, out[:, a : a + m], B, np.nan) for key, a, m in _slices(n)}
        outside = np.ones(B, dtype=bool)
        outside[rows] = False
        result["q"][outside, 3] = 1.0  # RotorPy's: a valid quaternion elsewhere
        result["wind"] = _full(rows, wind, B, np.nan)
        return _kind(state, control, v).wrap_dict(result)

    def statedot(self, state, control, t_step, idxs):
        """RotorPy's ``BatchedMultirotor.statedot``: ``{'vdot', 'wdot'}`` (B, 3), zeros outside ``idxs``."""
        v = self.vehicle
        what = "BatchedMultirotor.statedot"
        B, n = v.num_drones, v.num_rotors
        rows = vehicle_rows(idxs, B, what)
        s = state_rows(state, B, n, rows, what)
        wind = wind_rows(state, B, rows, what)
        self.commanded_speeds(s[:, :13], control, rows, what)  # RotorPy evaluates (so checks) the command too
        function = equations.compiled("plant_derivative", n, v.aero)
        v_dot, w_dot = function(len(rows), s, wind, self._columns(rows))
        out = {"vdot": _full(rows, v_dot, B, 0.0), "wdot": _full(rows, w_dot, B, 0.0)}
        return _kind(state, control, v).wrap_dict(out)


def _slices(n):
    return (("x", 0, 3), ("v", 3, 3), ("q", 6, 4), ("w", 10, 3), ("rotor_speeds", 13, n))


def _kind(state, other, owner):
    samples = [*state.values(), *(other.values() if isinstance(other, dict) else ())]
    return Kind(*samples, device=getattr(owner, "device", None) if _is_torch_device(owner) else None)


def _is_torch_device(owner):
    return type(getattr(owner, "device", None)).__module__.startswith("torch")


def controller_update(controller, t, states, flat_outputs, idxs):
    """RotorPy's ``BatchedSE3Control.update`` (see :meth:`rotorfmu.batch.controller.BatchedSE3Control.update`)."""
    what = "BatchedSE3Control.update"
    B = controller.num_drones
    n = controller.params.num_rotors
    rows = vehicle_rows(idxs, B, what)
    s = state_rows(states, B, n, rows, what, rotors=False)
    if not isinstance(flat_outputs, dict):
        raise UserError(f"{what}: flat_outputs must be a dict of (num_drones, n) arrays or tensors")
    flat = np.hstack([checked(flat_outputs, key, B, m, rows, what, "flat_outputs") for key, m in equations.FLAT_INPUTS])
    function = equations.compiled("se3_commands", n)
    values = function(len(rows), s, flat, controller.columns()[rows])
    out = {name: _full(rows, value, B, 0.0) for name, value in zip(equations.SE3_OUTPUTS, values)}
    return _kind(states, flat_outputs, controller).wrap_dict(out)
