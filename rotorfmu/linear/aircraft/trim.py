"""Trim of a fixed-wing aircraft: steady flight at an airspeed, a flight-path angle and a turn radius.

The book's trim (Beard & McLain, section 5.3) asks for a state x* and inputs u* with
f(x*, u*) = x_dot*, where in still air

    dpd/dt = -Va sin(gamma),   d(u, v, w)/dt = 0,   d(p, q, r)/dt = 0,
    dphi/dt = dtheta/dt = 0,   dpsi/dt = Va cos(gamma) / R

(R = inf for straight flight, R > 0 a right turn, R < 0 a left one). With |v| = Va and
the sideslip held at zero (a coordinated flight, beta = 0, as mavsim's trim holds
v = 0) these are twelve equations in the twelve unknowns u, v, w, phi, theta, p, q, r,
delta_e, delta_a, delta_r, delta_t, which casadi's Newton solver meets exactly (with the
gravity 9.8 m/s^2 the book's chapter-5 trim was solved with, it is that trim to its printed
digits; see tests/test_aircraft_linear.py).

No trim is refused with an :class:`AircraftTrimError` naming the bound: an airspeed
below the stall speed (the blended C_L's maximum carrying the weight, times the
load factor of the turn), a radius below the minimum at the bank limit ``roll_max``,
and a trim that needs a surface or the throttle beyond its limit.
"""

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ...models import fixed_wing
from ...models.rotation import quaternion_from_euler_zyx

_TOLERANCE = 1e-9  # what the solved equations may leave, in their own units


class AircraftTrimError(ValueError):
    """No steady flight of the aircraft exists at the requested condition; the message names the bound."""


def aircraft(vehicle):
    """(FixedWingParams, parameter dict) of a name in :data:`rotorfmu.parameters.AIRCRAFT` or a dict."""
    from ... import parameters

    params = parameters.get_aircraft(vehicle) if isinstance(vehicle, str) else dict(vehicle)
    return fixed_wing.FixedWingParams.from_dict(params), params


@dataclass(frozen=True)
class AircraftOperatingPoint:
    """A trimmed flight condition.

    Attributes
    ----------
    Va, gamma, radius : float
        Airspeed (m/s), flight-path angle (rad) and turn radius (m, inf when straight).
    state : tuple
        The book's Euler state (pn, pe, pd, u, v, w, phi, theta, psi, p, q, r) at pn = pe = 0,
        pd = -altitude, psi = 0.
    inputs : tuple
        (elevator, aileron, rudder, throttle): rad, rad, rad, 1.
    alpha, beta : float
        Angle of attack and sideslip, rad.
    residual : float
        Largest |equation| left by the solver.
    """

    Va: float
    gamma: float
    radius: float
    state: tuple
    inputs: tuple
    alpha: float
    beta: float
    residual: float
    thrust: float = field(default=0.0)

    @property
    def elevator(self):
        """Trim elevator, rad."""
        return self.inputs[0]

    @property
    def aileron(self):
        """Trim aileron, rad."""
        return self.inputs[1]

    @property
    def rudder(self):
        """Trim rudder, rad."""
        return self.inputs[2]

    @property
    def throttle(self):
        """Trim throttle, 0..1."""
        return self.inputs[3]

    @property
    def phi(self):
        """Trim roll angle, rad."""
        return self.state[6]

    @property
    def theta(self):
        """Trim pitch angle, rad."""
        return self.state[7]

    @property
    def quaternion(self):
        """Attitude body -> NED as (qx, qy, qz, qw)."""
        return quaternion_from_euler_zyx(self.state[8], self.state[7], self.state[6])

    def as_dict(self):
        """The operating point by name (radius None when straight)."""
        names = ("pn", "pe", "pd", "u", "v", "w", "phi", "theta", "psi", "p", "q", "r")
        return {
            "Va": self.Va,
            "gamma": self.gamma,
            "radius": None if math.isinf(self.radius) else self.radius,
            "alpha": self.alpha,
            "beta": self.beta,
            "elevator": self.elevator,
            "aileron": self.aileron,
            "rudder": self.rudder,
            "throttle": self.throttle,
            **dict(zip(names, self.state)),
            "q_attitude": list(self.quaternion),
            "thrust": self.thrust,
            "residual": self.residual,
        }


_CL_MAX = {}


def lift_coefficient_max(p):
    """(C_L,max, alpha at it) of the blended lift curve over 0 <= alpha <= pi/2 (kept per parameter set).

    The largest of 1571 samples (1 mrad apart), refined by golden-section search in the
    samples on either side of it (the curve is smooth and has one peak there).
    """
    key = tuple(sorted(p.as_dict().items()))
    if key not in _CL_MAX:
        grid = np.linspace(0.0, math.pi / 2, 1571).tolist()
        k = max(range(len(grid)), key=lambda i: fixed_wing.lift_coefficient(p, grid[i]))
        low, high = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
        ratio = (math.sqrt(5.0) - 1.0) / 2.0
        while high - low > 1e-12:
            a, b = high - ratio * (high - low), low + ratio * (high - low)
            if fixed_wing.lift_coefficient(p, a) > fixed_wing.lift_coefficient(p, b):
                high = b
            else:
                low = a
        alpha = 0.5 * (low + high)
        _CL_MAX[key] = (fixed_wing.lift_coefficient(p, alpha), alpha)
    return _CL_MAX[key]


def stall_speed(vehicle, load_factor=1.0):
    """The speed at which C_L,max carries ``load_factor`` times the weight, m/s: sqrt(2 n m g / (rho S C_L,max))."""
    p, _ = aircraft(vehicle)
    cl_max, _ = lift_coefficient_max(p)
    return math.sqrt(2.0 * load_factor * p.mass * p.gravity / (p.rho * p.S_wing * cl_max))


def minimum_radius(vehicle, Va, gamma=0.0):
    """The tightest turn at the bank limit ``roll_max``: Va^2 cos(gamma) / (g tan(roll_max)), m."""
    p, params = aircraft(vehicle)
    return Va * Va * math.cos(gamma) / (p.gravity * math.tan(params["roll_max"]))


_SOLVERS = {}


def _solver(p):
    key = tuple(sorted(p.as_dict().items()))
    if key not in _SOLVERS:
        z = ca.SX.sym("z", 12)
        condition = ca.SX.sym("condition", 3)  # Va, gamma, 1/R
        Va, gamma, curvature = condition[0], condition[1], condition[2]
        u, v, w, phi, theta, pr, qr, rr, de, da, dr, dt = (z[i] for i in range(12))
        state = (0.0, 0.0, 0.0, u, v, w, phi, theta, 0.0, pr, qr, rr)
        f = fixed_wing.derivatives_euler(p, state, (de, da, dr, dt))
        equations = ca.vertcat(
            ca.sqrt(u * u + v * v + w * w) - Va,
            f[2] + Va * ca.sin(gamma),
            f[3],
            f[4],
            f[5],
            f[6],
            f[7],
            f[8] - Va * ca.cos(gamma) * curvature,
            f[9],
            f[10],
            f[11],
            v,
        )
        g = ca.Function("trim_equations", [z, condition], [equations])
        _SOLVERS[key] = (g, ca.rootfinder("trim", "newton", g, {"abstol": 1e-12, "max_iter": 100}))
    return _SOLVERS[key]


def _guess(Va, gamma, bank):
    return [Va * math.cos(0.05), 0.0, Va * math.sin(0.05), bank, gamma + 0.05, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5]


def _solve(g, solver, guess, condition):
    """Newton from ``guess``; None if it fails or leaves more than the tolerance."""
    try:
        z = np.array(solver(guess, condition)).ravel()
    except RuntimeError:
        return None
    residual = float(np.max(np.abs(np.array(g(z, condition)))))
    return z if residual < _TOLERANCE * max(1.0, condition[0]) else None


def trim(vehicle="aerosonde", Va=25.0, gamma=0.0, radius=math.inf):
    """Trim the aircraft at airspeed ``Va`` (m/s), flight-path angle ``gamma`` (rad) and turn ``radius`` (m).

    Parameters
    ----------
    vehicle : str or dict
        A name in :data:`rotorfmu.parameters.AIRCRAFT` or an aircraft parameter dict.
    Va : float
        Airspeed, m/s.
    gamma : float
        Flight-path angle, rad (positive climbs).
    radius : float
        Turn radius, m: inf for straight flight, > 0 a right turn, < 0 a left one.

    Returns
    -------
    AircraftOperatingPoint

    Raises
    ------
    AircraftTrimError
        Below the stall speed, inside the minimum radius, or beyond a surface or throttle limit.
    """
    p, params = aircraft(vehicle)
    for name, value in (("Va", Va), ("gamma", gamma)):
        if not math.isfinite(value):
            raise AircraftTrimError(f"{name} = {value} must be finite")
    if radius == 0 or math.isnan(radius):
        raise AircraftTrimError(f"radius = {radius} must be non-zero (inf for straight flight)")
    if abs(gamma) >= math.pi / 2:
        raise AircraftTrimError(f"gamma = {gamma:g} rad must lie in (-pi/2, pi/2)")
    curvature = 0.0 if math.isinf(radius) else 1.0 / radius
    if not math.isinf(radius):
        r_min = minimum_radius(params, Va, gamma)
        if abs(radius) < r_min:
            raise AircraftTrimError(
                f"radius {abs(radius):g} m is below the minimum turn radius {r_min:.1f} m at {Va:g} m/s "
                f"(bank limit roll_max = {math.degrees(params['roll_max']):g} deg)"
            )
    bank = math.atan(Va * Va * math.cos(gamma) * curvature / p.gravity)
    v_stall = stall_speed(params, load_factor=math.cos(gamma) / math.cos(bank))
    if Va <= v_stall:
        raise AircraftTrimError(
            f"airspeed {Va:g} m/s is below the stall speed {v_stall:.2f} m/s (C_L,max carrying the weight"
            + (f" at load factor {1 / math.cos(bank):.2f})" if curvature else ")")
        )
    g, solver = _solver(p)
    condition = [Va, gamma, curvature]
    z = _solve(g, solver, _guess(Va, gamma, bank), condition)
    if z is None:  # far from the guess (near the stall): walk there from 25 m/s level
        z = _guess(25.0, 0.0, 0.0)
        for s in np.linspace(0.0, 1.0, 21)[1:]:
            step = [25.0 + s * (Va - 25.0), s * gamma, s * curvature]
            z = _solve(g, solver, z, step)
            if z is None:
                break
    residual = math.inf if z is None else float(np.max(np.abs(np.array(g(z, condition)))))
    if z is None or not residual < _TOLERANCE * max(1.0, Va):
        raise AircraftTrimError(f"no trim found at Va = {Va:g} m/s, gamma = {gamma:g} rad, radius = {radius:g} m")
    u, v, w = z[0:3]
    alpha = math.atan2(w, u)
    _, alpha_stall = lift_coefficient_max(p)
    if alpha >= alpha_stall:
        raise AircraftTrimError(
            f"the trim needs alpha {math.degrees(alpha):.1f} deg, beyond the stall angle "
            f"{math.degrees(alpha_stall):.1f} deg"
        )
    inputs = tuple(float(x) for x in z[8:12])
    for name, value in zip(("elevator", "aileron", "rudder"), inputs[:3]):
        limit = params[f"{name}_max"]
        if abs(value) > limit:
            raise AircraftTrimError(
                f"the trim needs {name} {math.degrees(value):.1f} deg beyond {name}_max = {math.degrees(limit):g} deg"
            )
    if not params["throttle_min"] <= inputs[3] <= params["throttle_max"]:
        bound = "throttle_max" if inputs[3] > params["throttle_max"] else "throttle_min"
        raise AircraftTrimError(f"the trim needs throttle {inputs[3]:.3f} beyond {bound} = {params[bound]:g}")
    state = (0.0, 0.0, 0.0, float(u), float(v), float(w), *(float(x) for x in z[3:5]), 0.0, *(float(x) for x in z[5:8]))
    thrust, _, _ = fixed_wing.propeller(p, Va, inputs[3])
    return AircraftOperatingPoint(
        Va=float(Va),
        gamma=float(gamma),
        radius=float(radius),
        state=state,
        inputs=inputs,
        alpha=alpha,
        beta=math.atan2(v, math.hypot(u, w)),
        residual=residual,
        thrust=thrust,
    )
