"""Trim: the rotor speeds and attitude that hold a multirotor in steady flight.

A trim is a steady, non-rotating flight state at a given world velocity v, wind and
yaw: body rates w = 0 and

    dv/dt = 0   (3 equations: forces balance)
    dw/dt = 0   (3 equations: moments balance)

from :func:`rotorfmu.models.multirotor.rigid_body_derivative`. The unknowns are the
roll and pitch angles and the n rotor speeds. The equations depend on v and the wind
only through the airspeed v - wind, so hovering in a headwind of 5 m/s trims exactly
like flying at 5 m/s in still air.

Rotor speeds for n != 4 rotors
------------------------------
Four rotors give 4 + 2 unknowns for 6 equations. With n > 4 the trim is
under-determined, so the rotor speeds are restricted to

    rotor_speeds = c 1 + P mu,   c a common speed, mu in R^3,

where the columns of P (orthonormal, orthogonal to 1) span the directions in which
differential rotor speeds make roll, pitch and yaw moments (the rows of the
allocation matrix :func:`rotorfmu.models.allocation.f_to_TM`, minus their means).
Any rotor-speed pattern that makes no moment is left out: this is the minimum-norm
deviation from equal speeds to first order, and for n = 4 it is no restriction at all.
Symmetric vehicles trim at equal speeds either way. ``method="ipopt"`` gives the exact
minimiser of sum_i (rotor_speed_i - mean)^2 instead (for a hexarotor with its centre
of mass 3 cm off-centre the two differ by about 1 %, 5 rad/s).

Solvers
-------
casadi ``rootfinder`` (Newton) solves the square system from the hover guess. If
it fails, ``nlpsol`` (IPOPT) minimises sum_i (rotor_speed_i - mean)^2 subject to the
six equations, rotor speeds >= 0. The Functions are built once per parameter set.

When there is no trim
---------------------
A solution whose rotor speeds leave [rotor_speed_min, rotor_speed_max] is refused with
a :class:`TrimError` that says by how much: the thrust needed as a multiple of the
maximum thrust, and, when the vehicle can hover, the largest airspeed in the asked
direction that can still be trimmed (found by bisection).
"""

import math

import casadi as ca
import numpy as np

from ..errors import UserError
from .operating_point import OperatingPoint
from .symbolic import Vehicle, attitude_quaternion, model, vector

_BALANCE_ROWS = (3, 4, 5, 9, 10, 11)  # dv/dt and dw/dt in the 12-state derivative
_TOLERANCE = 1e-9  # m/s^2 and rad/s^2 left in the balance


class TrimError(ValueError):
    """No steady flight exists at the requested condition.

    Attributes
    ----------
    thrust_ratio : float or None
        Largest rotor thrust the trim would need, as a multiple of the maximum thrust
        k_eta rotor_speed_max^2 (> 1 when the rotors are too weak).
    max_airspeed : float or None
        The largest airspeed in the requested direction that can be trimmed, m/s.
    """

    def __init__(self, message, thrust_ratio=None, max_airspeed=None):
        super().__init__(message)
        self.thrust_ratio = thrust_ratio
        self.max_airspeed = max_airspeed


class _TrimSolver:
    """casadi rootfinder and nlpsol for one parameter set."""

    def __init__(self, vehicle):
        p = vehicle.params
        n = p.num_rotors
        self.n = n
        self.hover_speed = math.sqrt(p.mass * p.gravity / (n * p.k_eta))
        rigid = model(vehicle).rigid

        condition = ca.SX.sym("condition", 7)  # velocity (3), wind (3), yaw
        velocity, wind, yaw = condition[0:3], condition[3:6], condition[6]

        def balance(speeds, roll, pitch):
            s12 = ca.vertcat(0, 0, 0, velocity, roll, pitch, yaw, 0, 0, 0)
            s_dot = rigid(s12, speeds, wind)
            return ca.vertcat(*[s_dot[i] for i in _BALANCE_ROWS])

        # Newton on (c, mu, roll, pitch), rotor_speeds = c 1 + P mu.
        moments = np.array(
            [
                [r[1] for r in p.rotor_positions],
                [-r[0] for r in p.rotor_positions],
                [d * p.k_m / p.k_eta for d in p.rotor_directions],
            ]
        )
        moments -= moments.mean(axis=1, keepdims=True)
        _, sv, vt = np.linalg.svd(moments, full_matrices=False)
        rank = int(np.sum(sv > 1e-9 * sv.max())) if sv.size and sv.max() > 0 else 0
        self.basis = vt[:rank].T * self.hover_speed  # n x rank, columns of norm hover_speed
        z = ca.SX.sym("z", 3 + rank)
        speeds = z[0] * self.hover_speed * ca.DM.ones(n) + ca.mtimes(ca.DM(self.basis), z[1 : 1 + rank])
        self.newton = None
        if 3 + rank == 6:
            residual = ca.Function("trim_residual", [z, condition], [balance(speeds, z[-2], z[-1])])
            self.newton = ca.rootfinder(
                "trim_newton", "newton", residual, {"abstol": 1e-12, "max_iter": 50, "error_on_fail": False}
            )
        self.newton_speeds = ca.Function("newton_speeds", [z], [speeds])
        self.rank = rank

        # IPOPT on (rotor_speeds / hover_speed, roll, pitch).
        y = ca.SX.sym("y", n + 2)
        speeds_y = y[0:n] * self.hover_speed
        deviation = y[0:n] - ca.sum1(y[0:n]) / n
        nlp = {"x": y, "p": condition, "f": ca.sumsqr(deviation), "g": balance(speeds_y, y[n], y[n + 1])}
        self.ipopt = ca.nlpsol(
            "trim_ipopt",
            "ipopt",
            nlp,
            {
                "ipopt.print_level": 0,
                "print_time": False,
                "ipopt.sb": "yes",
                "ipopt.tol": 1e-12,
                "ipopt.constr_viol_tol": 1e-11,
                "error_on_fail": False,
            },
        )
        self.residual = ca.Function("balance", [y, condition], [balance(speeds_y, y[n], y[n + 1])])

    def solve(self, velocity, wind, yaw, guess=None, method="auto"):
        """(rotor_speeds, roll, pitch, method, residual, z), or None if the solvers fail."""
        condition = np.concatenate([velocity, wind, [yaw]])
        if self.newton is not None and method in ("auto", "newton"):
            z0 = np.zeros(6)
            z0[0] = 1.0
            if guess is not None:
                z0 = guess
            z = vector(self.newton(z0, condition))
            if self.newton.stats()["success"]:
                speeds = vector(self.newton_speeds(z))
                found = self._check(speeds, z[-2], z[-1], condition, "newton")
                if found is not None:
                    return found + (z,)
        if method == "newton":
            return None
        y0 = np.concatenate([np.ones(self.n), [0.0, 0.0]])
        lower = np.concatenate([np.zeros(self.n), [-0.5 * math.pi, -0.5 * math.pi]])
        upper = np.concatenate([np.full(self.n, np.inf), [0.5 * math.pi, 0.5 * math.pi]])
        result = self.ipopt(x0=y0, p=condition, lbx=lower, ubx=upper, lbg=0, ubg=0)
        y = vector(result["x"])
        found = self._check(y[: self.n] * self.hover_speed, y[self.n], y[self.n + 1], condition, "ipopt")
        return None if found is None else found + (None,)

    def _check(self, speeds, roll, pitch, condition, method):
        y = np.concatenate([speeds / self.hover_speed, [roll, pitch]])
        residual = float(np.max(np.abs(vector(self.residual(y, condition)))))
        if not np.isfinite(residual) or residual > _TOLERANCE or abs(pitch) >= 0.5 * math.pi - 1e-6:
            return None
        return speeds, float(roll), float(pitch), method, residual


_SOLVERS = {}


def _solver(vehicle):
    found = _SOLVERS.get(vehicle.key)
    if found is None:
        found = _SOLVERS[vehicle.key] = _TrimSolver(vehicle)
    return found


def _vector3(name, value):
    a = np.asarray(value, dtype=float).ravel()
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise UserError(f"{name} = {value!r} is not a finite 3-vector")
    return a


def _format(a):
    return "(" + ", ".join(f"{float(c):g}" for c in a) + ")"


def trim(
    vehicle,
    velocity=(0.0, 0.0, 0.0),
    wind=(0.0, 0.0, 0.0),
    yaw=0.0,
    *,
    position=(0.0, 0.0, 0.0),
    aero=True,
    method="auto",
):
    """Rotor speeds and attitude for steady flight at a velocity, in a steady wind.

    Parameters
    ----------
    vehicle : str or dict
        A name in :mod:`rotorfmu.vehicles` (``"crazyflie"``, ``"hummingbird"``, ...) or
        a RotorPy ``quad_params`` dict.
    velocity : 3-sequence, optional
        World velocity, m/s (z up). Default hover.
    wind : 3-sequence, optional
        World wind velocity, m/s.
    yaw : float, optional
        Heading, rad. Roll and pitch are solved for.
    position : 3-sequence, optional
        Copied into the operating point; the trim does not depend on it.
    aero : bool, optional
        Include RotorPy's aerodynamic terms (default True, as in RotorPy).
    method : {"auto", "newton", "ipopt"}, optional
        ``"auto"`` tries Newton, then IPOPT; the others use one solver only.

    Returns
    -------
    OperatingPoint
        ``x``, ``v``, ``q`` ([qx, qy, qz, qw]), ``w`` (zero), ``rotor_speeds``, ``wind``,
        and ``euler`` = (roll, pitch, yaw).

    Raises
    ------
    TrimError
        If the trim would need rotor speeds outside [rotor_speed_min,
        rotor_speed_max] (the message gives the thrust needed as a multiple of the
        maximum, and the largest airspeed that can be trimmed), or if no
        solution exists at all.
    UserError
        For an unknown vehicle name, invalid parameters or a non-finite vector.

    Examples
    --------
    >>> from rotorfmu.linear import trim
    >>> op = trim("crazyflie")
    >>> round(float(op.rotor_speeds[0]), 2)
    1788.55
    >>> import numpy as np
    >>> op = trim("crazyflie", velocity=(5, 0, 0))
    >>> round(float(np.degrees(op.pitch)), 2), round(float(op.rotor_speeds.mean()), 2)
    (7.11, 1791.85)
    >>> trim("crazyflie", wind=(-5, 0, 0)).rotor_speeds.round(2).tolist() == \\
    ...     op.rotor_speeds.round(2).tolist()
    True
    """
    veh = Vehicle(vehicle, aero=aero)
    velocity = _vector3("velocity", velocity)
    wind = _vector3("wind", wind)
    position = _vector3("position", position)
    yaw = float(yaw)
    if not math.isfinite(yaw):
        raise UserError(f"yaw = {yaw!r} is not finite")
    if method not in ("auto", "newton", "ipopt"):
        raise UserError(f"method = {method!r}; use 'auto', 'newton' or 'ipopt'")
    solver = _solver(veh)
    if solver.rank < 3:
        raise TrimError(
            f"no trim for {veh.label}: differential speeds of its {veh.params.num_rotors} rotors "
            f"span only {solver.rank} of the 3 body moments (roll, pitch, yaw), so they cannot "
            f"balance all three (a yaw moment, for instance, needs rotors spinning both ways)"
        )
    found = solver.solve(velocity, wind, yaw, method=method)
    if (found is None or not _within(veh, found[0])) and method != "ipopt":
        found = _continued(veh, solver, velocity, wind, yaw) or found
    if found is None or not _within(veh, found[0]):
        _refuse(veh, solver, found, velocity, wind, yaw)
    speeds, roll, pitch, method, residual, _ = found
    q = np.array(attitude_quaternion(roll, pitch, yaw))
    return OperatingPoint(
        x=position,
        v=velocity,
        q=q,
        w=np.zeros(3),
        rotor_speeds=np.asarray(speeds, dtype=float),
        wind=wind,
        euler=np.array([roll, pitch, yaw]),
        vehicle=veh.name,
        method=method,
        residual=residual,
    )


def _continued(veh, solver, velocity, wind, yaw, steps=12):
    """Newton by continuation from hover along the airspeed: the trim on the branch that
    starts at hover, which the hover guess can miss at high speed (it may land on a
    branch with negative rotor speeds). None if the branch leaves the limits."""
    airspeed = velocity - wind
    if not np.linalg.norm(airspeed) > 0:
        return None
    guess = None
    for fraction in np.linspace(0.0, 1.0, steps + 1)[1:]:
        found = solver.solve(wind + fraction * airspeed, wind, yaw, guess, method="newton")
        if found is None or found[5] is None or not _within(veh, found[0]):
            return None
        guess = found[5]
    return found


def _within(veh, speeds):
    return bool(np.all(speeds <= veh.rotor_speed_max) and np.all(speeds >= veh.rotor_speed_min))


def _refuse(veh, solver, found, velocity, wind, yaw):
    """Raise the TrimError that says why there is no trim and by how much."""
    where = f"{veh.label} at velocity {_format(velocity)} m/s in wind {_format(wind)} m/s"
    thrust_ratio = None
    if found is None:
        need = "the force and moment balance has no solution with |pitch| < 90 deg"
    else:
        speeds = found[0]
        top, bottom = float(np.max(speeds)), float(np.min(speeds))
        thrust_ratio = (top / veh.rotor_speed_max) ** 2
        if top > veh.rotor_speed_max:
            need = (
                f"it needs rotor speeds up to {top:.1f} rad/s, above rotor_speed_max = "
                f"{veh.rotor_speed_max:g} rad/s: {thrust_ratio:.2f}x the maximum thrust"
            )
        else:
            need = (
                f"it needs rotor speeds down to {bottom:.1f} rad/s, below rotor_speed_min = "
                f"{veh.rotor_speed_min:g} rad/s"
            )
    airspeed = velocity - wind
    max_airspeed = None
    if np.linalg.norm(airspeed) > 0:
        hover = solver.solve(np.zeros(3), np.zeros(3), yaw)
        if hover is None or not _within(veh, hover[0]):
            need += "; it cannot even hover"
        else:
            max_airspeed = _largest_airspeed(veh, solver, airspeed, yaw, hover[5])
            need += (
                f"; the largest airspeed it can trim in this direction is {max_airspeed:.2f} m/s "
                f"(asked {np.linalg.norm(airspeed):.2f} m/s)"
            )
    raise TrimError(f"no trim for {where}: {need}", thrust_ratio=thrust_ratio, max_airspeed=max_airspeed)


def _largest_airspeed(veh, solver, airspeed, yaw, guess):
    """Bisection on the airspeed scale s in [0, 1] for the last trim within the limits."""
    low, high = 0.0, 1.0
    for _ in range(40):
        middle = 0.5 * (low + high)
        found = solver.solve(middle * airspeed, np.zeros(3), yaw, guess)
        if found is not None and _within(veh, found[0]):
            low = middle
            if found[5] is not None:
                guess = found[5]
        else:
            high = middle
    return low * float(np.linalg.norm(airspeed))
