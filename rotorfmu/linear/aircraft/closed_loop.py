"""The aircraft under its autopilot, linearised: the 12-state model with the autopilot's five states.

The autopilot's law is :mod:`rotorfmu.models.autopilot` itself (its commands and the
derivatives of its integrators and washout filter), fed with the measurements the
Aerosonde FMU outputs (airspeed, altitude, course, roll, pitch, sideslip, body rates)
computed from the state by :mod:`rotorfmu.models.fixed_wing`; casadi differentiates the
whole loop at the trim, where no limit is active. Its eigenvalues say whether the design
of the reduced transfer functions holds on the full coupled aircraft.
"""

import casadi as ca
import control
import numpy as np

from ...models import autopilot, fixed_wing, vec3
from .linearize import STATES
from .trim import aircraft


def closed_loop(vehicle, op, gains, altitude=0.0):
    """The linear model of the aircraft under the autopilot about the trim ``op``.

    Parameters
    ----------
    vehicle : str or dict
        Aircraft name or parameter dict.
    op : AircraftOperatingPoint
        The trim (its airspeed is the command, its course 0).
    gains : AutopilotGains
        From :func:`~rotorfmu.linear.aircraft.design_autopilot`.
    altitude : float
        The commanded altitude, m (the trim's pd is 0).

    Returns
    -------
    control.StateSpace
        States :data:`~rotorfmu.linear.aircraft.STATES` and the autopilot's
        :data:`~rotorfmu.models.autopilot.INTEGRATORS`; no inputs (an empty B), the states as outputs.
    """
    p, _ = aircraft(vehicle)
    g = gains.fmu_parameters()
    n, m = len(STATES), len(autopilot.INTEGRATORS)
    X = ca.SX.sym("x", n + m)
    s, z = [X[i] for i in range(n)], [X[n + i] for i in range(m)]
    R = fixed_wing.euler_rotation(s[6], s[7], s[8])
    Va, _, beta = fixed_wing.air_data(s[3:6], R)
    ground = vec3.matvec(R, s[3:6])
    measured = (Va, -s[2], ca.atan2(ground[1], ground[0]), s[6], s[7], beta, s[9], s[10], s[11])
    reference = (op.Va, altitude, 0.0)
    controls = autopilot.commands(g, measured, reference, z)[:4]
    _, errors = autopilot._loops(g, measured, reference, z)
    washout = g["yaw_damper_p_wo"] * (s[11] - z[4])
    F = ca.vertcat(*fixed_wing.derivatives_euler(p, s, controls), *errors, washout)
    A = np.array(ca.Function("aircraft_closed_loop", [X], [ca.jacobian(F, X)])(list(op.state) + [0.0] * m))
    names = list(STATES) + list(autopilot.INTEGRATORS)
    return control.ss(A, np.zeros((n + m, 0)), np.eye(n + m), np.zeros((n + m, 0)), states=names, outputs=names)
