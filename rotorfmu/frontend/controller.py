"""``SE3Control``: RotorPy 3.0.0's geometric controller, described for the SE3Controller FMU."""

import numpy as np

from ..models.se3_control import ControllerParams, SE3Gains, se3_command
from ..parameters.fmu_parameters import SE3_ATTITUDE_GAINS
from .arguments import indexed, number, vector
from .vehicle import body_parameters, checked_params


class SE3Control:
    """RotorPy's ``SE3Control(quad_params)``: gains ``kp_pos``, ``kd_pos`` (arrays of 3),
    ``kp_att``, ``kd_att`` (the latter two from ``quad_params``, 310 / 57 by default, as
    RotorPy 3.0.0). The gains may be changed on the object before a run.

    Parameters
    ----------
    quad_params : dict
        The vehicle parameters the controller believes in (they may differ from the
        simulated vehicle's).
    """

    component = "controller"

    def __init__(self, quad_params):
        self.quad_params = checked_params(quad_params, "SE3Control")
        self.mass = self.quad_params["mass"]
        self.num_rotors = int(self.quad_params["num_rotors"])
        self.kp_pos = np.array([6.5, 6.5, 15])
        self.kd_pos = np.array([4.0, 4.0, 9])
        self.kp_att = quad_params.get("kp_att", SE3_ATTITUDE_GAINS["kp_att"])
        self.kd_att = quad_params.get("kd_att", SE3_ATTITUDE_GAINS["kd_att"])
        self.kp_vel = 0.1 * self.kp_pos

    def _gains(self):
        return (
            vector(self.kp_pos, 3, "SE3Control kp_pos"),
            vector(self.kd_pos, 3, "SE3Control kd_pos"),
            number(self.kp_att, "SE3Control kp_att"),
            number(self.kd_att, "SE3Control kd_att"),
        )

    def fmu_parameters(self):
        """The SE3Controller FMU's parameters, ``{name: value}``."""
        kp_pos, kd_pos, kp_att, kd_att = self._gains()
        return {
            **body_parameters(self.quad_params),
            **indexed("kp_pos", kp_pos),
            **indexed("kd_pos", kd_pos),
            "kp_att": kp_att,
            "kd_att": kd_att,
        }

    def update(self, t, state, flat_output):
        """RotorPy's ``update``: the control dict for one state and flat output (outside a simulation).

        Parameters
        ----------
        t : float
            Unused (as in RotorPy).
        state : dict
            ``x``, ``v``, ``q``, ``w``.
        flat_output : dict
            RotorPy's flat output keys.

        Returns
        -------
        dict
            ``cmd_motor_speeds``, ``cmd_motor_thrusts``, ``cmd_thrust``, ``cmd_moment``,
            ``cmd_q``, ``cmd_w``, ``cmd_v``, ``cmd_acc``.
        """
        kp_pos, kd_pos, kp_att, kd_att = self._gains()
        gains = SE3Gains(kp_pos, kd_pos, kp_att, kd_att)
        params = ControllerParams.from_quad_params(self.quad_params)
        flat = {k: (tuple(float(c) for c in np.ravel(v)) if np.ndim(v) else float(v)) for k, v in flat_output.items()}
        command = se3_command(params, gains, *(tuple(float(c) for c in state[k]) for k in ("x", "v", "q", "w")), flat)
        return {k: np.array(v) if isinstance(v, tuple) else float(v) for k, v in command._asdict().items()}
