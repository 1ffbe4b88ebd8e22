"""RotorPy's ``Multirotor``: the vehicle, which also steps itself (``rotorpy.vehicles.multirotor``).

RotorPy users import it from :mod:`rotorfmu.vehicles.multirotor` (a re-export of this module).

:class:`Multirotor` is :class:`rotorfmu.frontend.vehicle.Multirotor` (the description of
the Multirotor, Motors and ControlAbstraction FMUs an :class:`~rotorfmu.Environment`
runs) plus RotorPy's two methods for scripts that step vehicles themselves (several
vehicles, a learning loop)::

    state = vehicle.step(state, control, t_step)
    vehicle.statedot(state, control, t_step)      # {'vdot': (3,), 'wdot': (3,)}

Both run the FMUs' equations (:mod:`rotorfmu.models`) in Python: the command goes
through the vehicle's control abstraction and is clipped to the motors' range, the
rotor speeds follow their exact first-order response over the step, and the body is
integrated by fixed-step RK4 (:func:`rotorfmu.models.multirotor.step`) in as many
sub-steps as the FMU would take. Where RotorPy calls ``solve_ivp`` at its default
tolerance this is more accurate, not less.
"""

import numpy as np

from ..models import motors as _motors
from ..models import multirotor as _body
from ..models.control_abstractions import VehicleControlParams, cmd_motor_speeds
from ..models.multirotor import MultirotorParams
from .vehicle import Multirotor as _Vehicle

_VECTORS = {"x": 3, "v": 3, "q": 4, "w": 3, "wind": 3}


def quat_dot(quat, omega):
    """dq/dt for the quaternion ``quat`` (qx, qy, qz, qw) and body rates ``omega``, as RotorPy's ``quat_dot``."""
    from ..models.rotation import quaternion_derivative

    return np.array(quaternion_derivative(tuple(float(c) for c in quat), tuple(float(c) for c in omega)))


class Multirotor(_Vehicle):
    """RotorPy's ``Multirotor``: what an Environment runs, and ``step``/``statedot`` for your own loop.

    Parameters are those of :class:`rotorfmu.frontend.vehicle.Multirotor`.
    """

    def _models(self):
        key = (id(self.quad_params), self.aero, getattr(self, "_revision", 0))  # a set parameter rebuilds
        if getattr(self, "_model_key", None) != key:
            self._body_params = MultirotorParams.from_quad_params(self.quad_params, aero=self.aero)
            self._control_params = VehicleControlParams.from_quad_params(self.quad_params)
            self._model_key = key
        return self._body_params, self._control_params

    def _state(self, state):
        out = {}
        for key, n in {**_VECTORS, "rotor_speeds": self.num_rotors}.items():
            value = state.get(key, np.zeros(n)) if key == "wind" else state[key]
            out[key] = tuple(float(c) for c in np.ravel(value))
        return out

    def get_cmd_motor_speeds(self, state, control):
        """The commanded rotor speeds (rad/s, unclipped) for ``control`` at the vehicle's abstraction."""
        _, params = self._models()
        s = self._state(state)
        command = {k: (np.ravel(v).tolist() if np.ndim(v) else float(v)) for k, v in control.items()}
        return np.array(cmd_motor_speeds(self.control_abstraction, params, s["v"], s["q"], s["w"], command))

    def _clipped_command(self, state, control):
        p = self.quad_params
        return np.clip(self.get_cmd_motor_speeds(state, control), p["rotor_speed_min"], p["rotor_speed_max"])

    def statedot(self, state, control, t_step=None):
        """RotorPy's ``statedot``: ``{'vdot', 'wdot'}`` at ``state`` (world acceleration, body angular acceleration).

        Parameters
        ----------
        state : dict
            ``x, v, q, w, wind, rotor_speeds`` (``wind`` optional, default still air).
        control : dict
            The command at the vehicle's ``control_abstraction``.
        t_step : float
            Unused, as in RotorPy.
        """
        body, _ = self._models()
        s = self._state(state)
        self._clipped_command(state, control)  # RotorPy evaluates (and so checks) the command here too
        on_ground = self.enable_ground and s["x"][2] <= _body.GROUND_HEIGHT
        _, v_dot, _, w_dot = _body.rigid_body_derivative(
            body, s["v"], s["q"], s["w"], s["rotor_speeds"], s["wind"], on_ground
        )
        return {"vdot": np.array(v_dot), "wdot": np.array(w_dot)}

    def step(self, state, control, t_step):
        """RotorPy's ``step``: the state ``t_step`` s later, the command and the wind held.

        Parameters
        ----------
        state : dict
            ``x, v, q, w, wind, rotor_speeds``.
        control : dict
            The command at the vehicle's ``control_abstraction`` (e.g. a controller's
            ``update`` output).
        t_step : float
            s (> 0).

        Returns
        -------
        dict
            The new ``x, v, q, w, wind, rotor_speeds`` (numpy arrays; ``wind`` as given).
            Motor noise (``motor_noise_std``) is drawn from numpy's global generator.
        """
        from .arguments import number

        h = number(t_step, "Multirotor.step t_step", positive=True)
        body, _ = self._models()
        p = self.quad_params
        s = self._state(state)
        target = self._clipped_command(state, control)
        tau = float(p["tau_m"])
        speeds = s["rotor_speeds"]
        speeds_dot = tuple(_motors.motor_derivative(w, c, tau) for w, c in zip(speeds, target))
        beta = self.ground_friction_beta if self.enable_ground else None
        substeps = self.substeps(h, max(float(p["kd_att"]), self.loop_rate()))
        x, v, q, w = _body.step(
            body,
            s["x"],
            s["v"],
            s["q"],
            s["w"],
            speeds,
            speeds_dot,
            s["wind"],
            h,
            tau,
            _motors.FIRST_ORDER_LAG,
            substeps,
            beta,
        )
        rotor_speeds = np.array([_motors.motor_step(w0, c, tau, h) for w0, c in zip(speeds, target)])
        noise = abs(float(p["motor_noise_std"]))
        if noise:
            rotor_speeds = rotor_speeds + np.random.normal(scale=noise, size=self.num_rotors)
        rotor_speeds = np.clip(rotor_speeds, p["rotor_speed_min"], p["rotor_speed_max"])
        return {
            "x": np.array(x),
            "v": np.array(v),
            "q": np.array(q),
            "w": np.array(w),
            "wind": np.array(s["wind"]),
            "rotor_speeds": rotor_speeds,
        }


__all__ = ["Multirotor", "quat_dot"]
