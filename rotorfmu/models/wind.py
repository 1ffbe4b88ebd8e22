"""Wind: RotorPy's deterministic profiles and Dryden turbulence done properly.

Every profile gives the wind velocity in the world frame (m/s) at a time t (s) and,
for the spatial one, a position x (m).

Deterministic profiles (RotorPy 3.0.0, ``rotorpy/wind``):

    none        w = 0
    constant    w = (w_x, w_y, w_z)
    sinusoid    w_k = A_k sin(2 pi f_k (t + p_k))                 per axis k
    ladder      w_k steps through linspace(min_k, max_k, N_k), one step each time
                t - t_switch >= duration_k (t_switch starts at the first call);
                after the top it starts again at min_k (or jumps to a random level)
    wind tunnel w = mag d  if |x x d| <= radius, else 0          (a cylinder through
                the origin along d; d is normalised only if |d| > 1, as RotorPy does)

Dryden turbulence (MIL-F-8785C; RotorPy's ``DrydenGust`` differs, see below). Under
Taylor's frozen-turbulence hypothesis a vehicle moving at airspeed V through a
turbulence field of scale length L sees the gust components as stationary Gaussian
processes with the power spectra (one-sided, rad/s, so that sigma^2 = int_0^inf Phi)

    Phi_u(w) = sigma_u^2 (2 L_u / (pi V)) / (1 + (L_u w / V)^2)
    Phi_v(w) = sigma_v^2 (L_v / (pi V)) (1 + 3 (L_v w / V)^2) / (1 + (L_v w / V)^2)^2
    Phi_w(w) = the same form with sigma_w, L_w

i.e. the outputs of the shaping filters (T = L / V)

    H_u(s) = sigma_u sqrt(2 L_u / (pi V)) / (1 + T_u s)
    H_v(s) = sigma_v sqrt(L_v / (pi V)) (1 + sqrt(3) T_v s) / (1 + T_v s)^2

driven by unit Gaussian white noise, with the autocorrelations

    R_u(tau) = sigma_u^2 exp(-|tau| / T_u)
    R_v(tau) = sigma_v^2 (1 - |tau| / (2 T_v)) exp(-|tau| / T_v).

Scale lengths at low altitude (h < 1000 ft, h in feet): L_w = h,
L_u = L_v = h / (0.177 + 0.000823 h)^1.2; 1750 ft each above 2000 ft; linear in h in
between (:func:`dryden_scale_lengths`). The low-altitude intensities from the wind
speed at 20 ft are :func:`dryden_low_altitude_intensities`. u is the longitudinal
(along-track) component: it points along the world-frame heading ``heading`` in the
horizontal plane, v to its left, w up.

Discretisation: exact, not Tustin. Each filter is a linear system dz/dt = A z + B xi;
over a step h the sampled state obeys z_k+1 = Phi z_k + n_k with Phi = exp(A h) and
n_k ~ N(0, Q_h), Q_h = int_0^h exp(A s) B B^T exp(A s)^T ds, both in closed form
below. The samples then have exactly the continuous process' variance and
autocorrelation R(k h), for any step h. The state starts from the stationary
distribution, so the statistics hold from t = 0.

    u (first order, state x with var 1):   x_k+1 = a x_k + sqrt(1 - a^2) n,
                                           a = exp(-h/T_u),  gust_u = sigma_u x
    v, w (second order, states z1 = xi/(1+Ts), z2 = z1/(1+Ts), eta = h/T, e = exp(-eta)):
        Phi = e [[1, 0], [eta, 1]]
        Q_h = [[I0, I1], [I1, I2]],  I_n = int_0^eta s^n exp(-2 s) ds
        P_stationary = [[1/2, 1/4], [1/4, 1/4]]
        gust = sigma (sqrt(3) z1 + (1 - sqrt(3)) z2)        (variance sigma^2)

The Gaussian draws come from a callable ``noise()`` returning N(0, 1), passed in by
the owner (the FMU's seeded ``random.Random``), five per step in the order u, v1, v2,
w1, w2.

RotorPy 3.0.0's ``DrydenGust`` instead uses the second-order form on all three axes
with V = 1 m/s whatever the flight, drives a Tustin discretisation with uniform
U(-1, 1) noise not scaled by the step, and starts from rest: its output variance is
not sigma^2 and depends on the step.
"""

import math

from .scalar import sin

FOOT = 0.3048  # m
SQRT3 = math.sqrt(3.0)


# ---------------------------------------------------------------------------------
# Deterministic profiles
# ---------------------------------------------------------------------------------


def no_wind():
    """(0, 0, 0)."""
    return (0.0, 0.0, 0.0)


def constant_wind(wx, wy, wz):
    """(wx, wy, wz)."""
    return (float(wx), float(wy), float(wz))


def sinusoid_wind(t, amplitudes, frequencies, phase):
    """w_k = A_k sin(2 pi f_k (t + p_k)) per axis (floats or casadi t).

    Parameters
    ----------
    t : float
        Time, s.
    amplitudes, frequencies, phase : 3-sequences
        A (m/s), f (Hz), p (s).
    """
    return tuple(a * sin(2 * math.pi * f * (t + p)) for a, f, p in zip(amplitudes, frequencies, phase))


def wind_tunnel(position, mag, direction, radius):
    """RotorPy's ``WindTunnel``: mag d inside the cylinder |x x d| <= radius, else 0.

    Parameters
    ----------
    position : 3-sequence
        Vehicle position x, m.
    mag : float
        Wind speed in the column, m/s.
    direction : 3-sequence
        Axis d of the column (through the origin); normalised if |d| > 1.
    radius : float
        Column radius, m.
    """
    d = tuple(float(c) for c in direction)
    n = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    if n > 1:
        d = (d[0] / n, d[1] / n, d[2] / n)
    x = position
    c = (x[1] * d[2] - x[2] * d[1], x[2] * d[0] - x[0] * d[2], x[0] * d[1] - x[1] * d[0])
    if math.sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) <= radius:
        return (mag * d[0], mag * d[1], mag * d[2])
    return (0.0, 0.0, 0.0)


def linspace(start, stop, num):
    """numpy's ``linspace(start, stop, num)``: start + i (stop - start)/(num - 1), last = stop."""
    if num == 1:
        return [float(start)]
    step = (stop - start) / (num - 1)
    values = [i * step + start for i in range(num)]
    values[-1] = float(stop)
    return values


class LadderWind:
    """RotorPy's ``LadderWind``: per axis, a staircase between min and max.

    Parameters
    ----------
    min, max : 3-sequences
        Lowest and highest level per axis, m/s (max >= min).
    duration : 3-sequence
        Time on each level, s (> 0).
    Nstep : 3-sequence of int
        Number of levels per axis (>= 1).
    random_index : callable, optional
        ``random_index(n)`` returns a level in 0 .. n-1; when given, each switch (and
        the start) jumps to a random level instead of the next one.

    Notes
    -----
    The state is ``index`` (level per axis) and ``timer`` (time of the last switch
    per axis, None before the first call). At most one switch per axis per call, as
    RotorPy's.
    """

    def __init__(
        self, min=(-1.0, -1.0, -1.0), max=(1.0, 1.0, 1.0), duration=(1.0, 1.0, 1.0), Nstep=(5, 5, 5), random_index=None
    ):
        for k in range(3):
            if int(Nstep[k]) < 1:
                raise ValueError(f"Nstep[{k + 1}] = {Nstep[k]!r} violates Nstep >= 1")
            if max[k] < min[k]:
                raise ValueError(f"max[{k + 1}] = {max[k]!r} violates max >= min = {min[k]!r}")
        self.levels = [linspace(float(min[k]), float(max[k]), int(Nstep[k])) for k in range(3)]
        self.duration = tuple(float(d) for d in duration)
        self.random_index = random_index
        if random_index is None:
            self.index = [0, 0, 0]
        else:
            self.index = [random_index(len(levels)) for levels in self.levels]
        self.timer = [None, None, None]

    def update(self, t):
        """The wind at time t; switches levels whose duration has elapsed."""
        out = []
        for k in range(3):
            if self.timer[k] is None:
                self.timer[k] = t
            if t - self.timer[k] >= self.duration[k]:
                n = len(self.levels[k])
                self.index[k] = self.random_index(n) if self.random_index else (self.index[k] + 1) % n
                self.timer[k] = t
            out.append(self.levels[k][self.index[k]])
        return tuple(out)


# ---------------------------------------------------------------------------------
# Dryden turbulence
# ---------------------------------------------------------------------------------


def dryden_scale_lengths(altitude):
    """MIL-F-8785C scale lengths (L_u, L_v, L_w) in m at an altitude in m (> 0).

    Below 1000 ft: L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2 (h in ft); above
    2000 ft: 1750 ft; linear interpolation in altitude in between.
    """
    if not altitude > 0:
        raise ValueError(f"altitude = {altitude!r} violates altitude > 0")
    h = altitude / FOOT

    def low(h_ft):
        L_uv = h_ft / (0.177 + 0.000823 * h_ft) ** 1.2
        return (L_uv, L_uv, h_ft)

    if h <= 1000.0:
        lengths = low(h)
    elif h >= 2000.0:
        lengths = (1750.0, 1750.0, 1750.0)
    else:
        s = (h - 1000.0) / 1000.0
        lengths = tuple((1 - s) * a + s * 1750.0 for a in low(1000.0))
    return tuple(L * FOOT for L in lengths)


def dryden_low_altitude_intensities(w20, altitude):
    """MIL-F-8785C low-altitude intensities (sigma_u, sigma_v, sigma_w) in m/s.

    sigma_w = 0.1 W20, sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4 (h in ft),
    W20 the mean wind speed at 20 ft (6.1 m), m/s.
    """
    h = altitude / FOOT
    sigma_w = 0.1 * w20
    sigma_uv = sigma_w / (0.177 + 0.000823 * h) ** 0.4
    return (sigma_uv, sigma_uv, sigma_w)


def dryden_autocorrelation(component, tau, sigma, time_constant):
    """R(tau) of the longitudinal (``"u"``) or a transverse (``"v"``, ``"w"``) gust."""
    s = abs(tau) / time_constant
    if component == "u":
        return sigma * sigma * math.exp(-s)
    return sigma * sigma * (1.0 - 0.5 * s) * math.exp(-s)


def dryden_psd(component, omega, sigma, time_constant):
    """One-sided power spectral density Phi(omega), (m/s)^2 / (rad/s), of a gust component."""
    x = time_constant * omega
    if component == "u":
        return sigma * sigma * 2 * time_constant / math.pi / (1 + x * x)
    return sigma * sigma * time_constant / math.pi * (1 + 3 * x * x) / (1 + x * x) ** 2


def _exp_moments(eta):
    """I_n = int_0^eta s^n exp(-2 s) ds for n = 0, 1, 2 (accurate for small eta too)."""
    if eta < 0.5:
        # Series: sum_k (-2)^k eta^(n+k+1) / (k! (n+k+1)).
        out = []
        for n in range(3):
            total, term, k = 0.0, eta ** (n + 1), 0
            while True:
                add = term / (n + k + 1)
                total += add
                if abs(add) < 1e-18 * abs(total):
                    break
                k += 1
                term *= -2.0 * eta / k
            out.append(total)
        return tuple(out)
    e2 = math.exp(-2.0 * eta)
    return (
        -0.5 * math.expm1(-2.0 * eta),
        0.25 * (1.0 - e2 * (1.0 + 2.0 * eta)),
        0.25 * (1.0 - e2 * (1.0 + 2.0 * eta + 2.0 * eta * eta)),
    )


def first_order_step(time_constant, h):
    """(a, b) with x_k+1 = a x_k + b n for the unit-variance first-order filter."""
    a = math.exp(-h / time_constant)
    return a, math.sqrt(-math.expm1(-2.0 * h / time_constant))


def second_order_step(time_constant, h):
    """(Phi, L) for the transverse filter: z_k+1 = Phi z_k + L n, L L^T = Q_h (Cholesky)."""
    eta = h / time_constant
    e = math.exp(-eta)
    i0, i1, i2 = _exp_moments(eta)
    l11 = math.sqrt(i0)
    l21 = i1 / l11
    l22 = math.sqrt(max(i2 - l21 * l21, 0.0))
    return ((e, 0.0), (eta * e, e)), ((l11, 0.0), (l21, l22))


class DrydenTurbulence:
    """Dryden gusts on top of a mean wind, exact in discrete time (see the module text).

    Parameters
    ----------
    sigma : 3-sequence
        RMS intensities (sigma_u, sigma_v, sigma_w), m/s (>= 0).
    airspeed : float
        V, the speed of the vehicle relative to the air mass, m/s (> 0).
    altitude : float
        h, m (> 0): sets the scale lengths (:func:`dryden_scale_lengths`).
    dt : float
        Default step, s (> 0).
    noise : callable
        Returns one N(0, 1) draw per call.
    mean : 3-sequence, optional
        Mean wind in the world frame, m/s.
    heading : float, optional
        Direction of the longitudinal axis u in the world xy-plane, rad from world x.
    stationary_start : bool, optional
        Draw the initial filter state from the stationary distribution (default), or
        start from rest (zero gust, RotorPy's choice).
    scale_lengths : 3-sequence, optional
        (L_u, L_v, L_w) in m, overriding the altitude's.

    Attributes
    ----------
    state : list of 5 floats
        (x_u, z1_v, z2_v, z1_w, z2_w): everything that evolves (with ``noise``'s own).
    time_constants : tuple
        T = L / V per axis, s.
    """

    def __init__(
        self,
        sigma,
        airspeed,
        altitude,
        dt,
        noise,
        mean=(0.0, 0.0, 0.0),
        heading=0.0,
        stationary_start=True,
        scale_lengths=None,
    ):
        if not airspeed > 0:
            raise ValueError(f"airspeed = {airspeed!r} violates airspeed > 0")
        if not dt > 0:
            raise ValueError(f"dt = {dt!r} violates dt > 0")
        for k, s in enumerate(sigma):
            if not s >= 0:
                raise ValueError(f"sigma[{k + 1}] = {s!r} violates sigma >= 0")
        self.sigma = tuple(float(s) for s in sigma)
        self.airspeed = float(airspeed)
        self.altitude = float(altitude)
        self.dt = float(dt)
        self.noise = noise
        self.mean = tuple(float(m) for m in mean)
        self.heading = float(heading)
        lengths = dryden_scale_lengths(altitude) if scale_lengths is None else tuple(float(L) for L in scale_lengths)
        self.scale_lengths = lengths
        self.time_constants = tuple(L / self.airspeed for L in lengths)
        self._cached_h = None
        if stationary_start:
            n = [noise() for _ in range(5)]
            r = 0.5 * math.sqrt(2.0)  # Cholesky of [[1/2, 1/4], [1/4, 1/4]]: [[r, 0], [r/2, r/2]]
            self.state = [n[0], r * n[1], 0.5 * r * (n[1] + n[2]), r * n[3], 0.5 * r * (n[3] + n[4])]
        else:
            self.state = [0.0] * 5

    def _coefficients(self, h):
        if h != self._cached_h:
            self._u = first_order_step(self.time_constants[0], h)
            self._v = second_order_step(self.time_constants[1], h)
            self._w = second_order_step(self.time_constants[2], h)
            self._cached_h = h
        return self._u, self._v, self._w

    def gust(self):
        """The gust (u, v, w) along track, left and up, m/s, for the present state."""
        x, v1, v2, w1, w2 = self.state
        su, sv, sw = self.sigma
        return (su * x, sv * (SQRT3 * v1 + (1.0 - SQRT3) * v2), sw * (SQRT3 * w1 + (1.0 - SQRT3) * w2))

    def wind(self):
        """Mean wind plus gust in the world frame, m/s, for the present state."""
        u, v, w = self.gust()
        c, s = math.cos(self.heading), math.sin(self.heading)
        return (self.mean[0] + c * u - s * v, self.mean[1] + s * u + c * v, self.mean[2] + w)

    def advance(self, h=None):
        """Move the filters on by h (default dt), draw 5 noise samples, return :meth:`wind`."""
        (a, b), (Pv, Lv), (Pw, Lw) = self._coefficients(self.dt if h is None else float(h))
        x, v1, v2, w1, w2 = self.state
        n = [self.noise() for _ in range(5)]
        self.state = [
            a * x + b * n[0],
            Pv[0][0] * v1 + Lv[0][0] * n[1],
            Pv[1][0] * v1 + Pv[1][1] * v2 + Lv[1][0] * n[1] + Lv[1][1] * n[2],
            Pw[0][0] * w1 + Lw[0][0] * n[3],
            Pw[1][0] * w1 + Pw[1][1] * w2 + Lw[1][0] * n[3] + Lw[1][1] * n[4],
        ]
        return self.wind()


# ---------------------------------------------------------------------------------
# One class per kind, as a co-simulation steps it (registry: models/kinds.py)
# ---------------------------------------------------------------------------------


class WindProfile:
    """The time- (and position-) dependent part of the wind, stepped from point to point.

    The wind at a communication point t_k is ``mean + at(x)`` (``at(x)`` alone if
    ``adds_mean`` is false), the profile evaluated at t_k + lead (``lead`` is the Wind
    FMU's ``lead_time``). ``start(t0, lead)`` sets the profile at the first point,
    ``advance(t, h, lead)`` moves it from t to t + h; ``state``/``restore`` carry
    whatever the profile remembers (JSON-safe). This base class is zero at all times.
    """

    adds_mean = True

    def __init__(self):
        self.current = (0.0, 0.0, 0.0)

    def start(self, t0, lead):
        """Set the profile at the first communication point t0."""

    def advance(self, t, h, lead):
        """Move the profile from t to t + h."""

    def at(self, position):
        """The profile at the vehicle's position (world, m)."""
        return self.current

    def state(self):
        """What the profile remembers, JSON-safe."""
        return {"current": list(self.current)}

    def restore(self, data):
        """Restore what :meth:`state` returned."""
        self.current = tuple(data["current"])


class NoWindProfile(WindProfile):
    """w = 0, whatever the mean."""

    adds_mean = False


class ConstantWindProfile(WindProfile):
    """w = mean."""


class SinusoidWindProfile(WindProfile):
    """w_k = A_k sin(2 pi f_k (t + p_k)) (:func:`sinusoid_wind`)."""

    def __init__(self, amplitudes, frequencies, phase):
        super().__init__()
        self.amplitudes, self.frequencies, self.phase = tuple(amplitudes), tuple(frequencies), tuple(phase)

    def start(self, t0, lead):
        self.current = sinusoid_wind(t0 + lead, self.amplitudes, self.frequencies, self.phase)

    def advance(self, t, h, lead):
        self.start(t + h, lead)


class LadderWindProfile(WindProfile):
    """RotorPy's ladder (:class:`LadderWind`), sampled at the communication points."""

    def __init__(self, ladder):
        super().__init__()
        self.ladder = ladder

    def start(self, t0, lead):
        if lead != 0.0:
            self.ladder.update(t0)  # RotorPy's first call, at t0, starts the timers
        self.current = self.ladder.update(t0 + lead)

    def advance(self, t, h, lead):
        self.current = self.ladder.update(t + h + lead)

    def state(self):
        return {"current": list(self.current), "index": list(self.ladder.index), "timer": list(self.ladder.timer)}

    def restore(self, data):
        self.current = tuple(data["current"])
        self.ladder.index, self.ladder.timer = list(data["index"]), list(data["timer"])


class DrydenWindProfile(WindProfile):
    """Dryden turbulence (:class:`DrydenTurbulence`), its exact discretisation over each step."""

    def __init__(self, turbulence):
        super().__init__()
        self.turbulence = turbulence

    def start(self, t0, lead):
        self.current = self.turbulence.wind()

    def advance(self, t, h, lead):
        self.current = self.turbulence.advance(h)

    def state(self):
        return {"current": list(self.current), "filter": list(self.turbulence.state)}

    def restore(self, data):
        self.current = tuple(data["current"])
        self.turbulence.state = list(data["filter"])


class WindTunnelProfile(WindProfile):
    """RotorPy's wind tunnel (:func:`wind_tunnel`): it depends on the position only."""

    def __init__(self, mag, direction, radius):
        super().__init__()
        self.mag, self.direction, self.radius = mag, tuple(direction), radius

    def at(self, position):
        return wind_tunnel(position, self.mag, self.direction, self.radius)
