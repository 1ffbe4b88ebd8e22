"""Minimum-snap trajectories through waypoints, 7th-order pieces, our own solver.

Problem (Mellinger and Kumar, ICRA 2011, as RotorPy's ``MinSnap`` poses it). Given
waypoints p_0 .. p_m reached at times t_0 = 0 < t_1 < ... < t_m, find for each axis
a piecewise polynomial p(t) of degree 7 that minimises

    J = integral_0^{t_m} (d^4 p / dt^4)^2 dt

subject to p(t_k) = p_k, continuity at the interior knots, and at both ends the
velocity given (v_start, v_end; 0 by default) and acceleration = jerk = 0.

Solution (the unconstrained form of Richter, Bry and Roy, ISRR 2013). A 7th-order
piece on [t_k, t_k+1] is fixed by its value, velocity, acceleration and jerk at its
two ends (a Hermite polynomial). Make those 4 derivatives the unknowns at every
knot: then p, v, a, j are continuous by construction, the positions and the end
conditions are simply fixed numbers, and the only free unknowns are v, a, j at the
m - 1 interior knots. J is a quadratic form in the knot derivatives d,

    J = sum_i d_i^T Q_i d_i,   d_i = (p, v, a, j at t_i; p, v, a, j at t_i+1)
    Q_i[r, s] = Q[r, s] T_i^(r' + s' - 7)       (r', s' the derivative orders)

with one constant 8 x 8 matrix Q (the snap cost of the Hermite basis on [0, 1]) and
T_i the segment duration. Splitting d into fixed d_F and free d_P, setting the
gradient to zero gives one symmetric positive definite linear system,

    H_PP d_P = -H_PF d_F,

the same matrix for x, y, z and yaw, solved here by Gaussian elimination with
partial pivoting (:func:`.linalg.solve`).

At the optimum the snap, its derivative and the 6th derivative are continuous too:
integrating the first variation of J by parts (d^8p = 0 on each piece) leaves, at an
interior knot, [d^4p] dj - [d^5p] da + [d^6p] dv, the jumps [.] times the free
variations of jerk, acceleration and velocity there; each jump must vanish. So the
pieces are continuous to snap (in fact to the 6th derivative) without imposing it,
and the minimiser is the one RotorPy's QP seeks (its feasible set - C^4
with the same end conditions - contains ours' optimum, and ours contains its).

Time allocation and waypoints as RotorPy: T_i = |p_i+1 - p_i| / v_avg; a waypoint
closer than 0.1 m to the previous kept one is dropped. Unlike RotorPy 3.0.0, the
segment times are those of the kept waypoints and the yaw angles are dropped with
their waypoints (RotorPy keeps the times of the original list and the full yaw list,
which misaligns both when a waypoint is dropped).

RotorPy also bounds the rate at each segment's midpoint from above, per axis:
p'(t_i + T_i / 2) <= v_max (3 m/s) for x, y, z and <= yaw_rate_max (2 pi rad/s) for
yaw (one-sided, as RotorPy writes it). These linear inequalities are imposed here by
a primal-dual active-set loop: solve the KKT system of the active constraints

    [ 2 H_PP   G_A^T ] [ d_P    ]   [ 2 b   ]
    [ G_A      0     ] [ lambda ] = [ h_A   ],    b = -H_PF d_F,

add the most violated inequality, drop one whose multiplier is negative, repeat. A
bound that is active would let the snap jump at a knot (the optimality argument
above no longer holds there), so snap continuity, d^4p(t_k-) = d^4p(t_k+), is kept in
G_A as m - 1 equality rows throughout: the feasible set is then exactly RotorPy's.
With no bound active those rows hold at the unconstrained minimiser anyway and the
trajectory is the one above; ``v_max=None`` / ``yaw_rate_max=None`` drop the bounds.
A single segment has no free unknowns: its polynomial is the only one and the bounds
are not checked (RotorPy's QP is then infeasible and fails). Bounds that cannot all
hold raise ``RuntimeError``.

Yaw gets its own minimum-snap spline on the same knots, with rate, acceleration and
jerk 0 at both ends. Before t = 0 and after t_m the trajectory is evaluated at the
nearest end (time clipped, as RotorPy).
"""

import bisect
import math

from .linalg import solve
from .trajectories import FlatOutput

DEGREE = 7
MIN_SEGMENT_LENGTH = 0.1  # m


def _falling(j, r):
    """j (j-1) ... (j-r+1): the factor of tau^(j-r) in d^r/dtau^r tau^j."""
    out = 1
    for i in range(r):
        out *= j - i
    return out


def _hermite_basis():
    """M with c = M D: coefficients of sum_j c_j tau^j from the endpoint derivatives.

    D = (p, p', p'', p''' at tau = 0; the same at tau = 1), derivatives in tau.
    """
    rows = []
    for at_one in (False, True):
        for r in range(4):
            if at_one:
                rows.append([float(_falling(j, r)) for j in range(DEGREE + 1)])
            else:
                rows.append([float(math.factorial(r)) if j == r else 0.0 for j in range(DEGREE + 1)])
    identity = [[1.0 if i == j else 0.0 for j in range(8)] for i in range(8)]
    return solve(rows, identity)


def _snap_gram():
    """H[j][k] = integral_0^1 (d^4 tau^j)(d^4 tau^k) dtau."""
    H = [[0.0] * (DEGREE + 1) for _ in range(DEGREE + 1)]
    for j in range(4, DEGREE + 1):
        for k in range(4, DEGREE + 1):
            H[j][k] = _falling(j, 4) * _falling(k, 4) / (j + k - 7)
    return H


_M = _hermite_basis()
_H = _snap_gram()
# Q = M^T H M: the snap cost of the Hermite basis on [0, 1].
_Q = [[sum(_M[j][a] * _H[j][k] * _M[k][b] for j in range(8) for k in range(8)) for b in range(8)] for a in range(8)]
_ORDER = (0, 1, 2, 3, 0, 1, 2, 3)  # derivative order of each entry of d_i
# Rate at tau = 1/2, and snap at tau = 1 and tau = 0, of sum_j c_j tau^j, c = M D: weight of each D entry.
_RATE_AT_HALF = [sum(j * 0.5 ** (j - 1) * _M[j][a] for j in range(1, 8)) for a in range(8)]
_SNAP_AT_ONE = [sum(_falling(j, 4) * _M[j][a] for j in range(4, 8)) for a in range(8)]
_SNAP_AT_ZERO = [24.0 * _M[4][a] for a in range(8)]


# One segment of duration T in its knot derivatives d_i = (p, v, a, j at t_i; the same at t_i+1),
# derivatives in t. Plain arithmetic: floats or casadi symbols (the native Trajectory generates them).


def segment_cost(T):
    """Q_i: J of one segment is d_i^T Q_i d_i (8 x 8 rows)."""
    return [[_Q[a][b] * T ** (_ORDER[a] + _ORDER[b] - 7) for b in range(8)] for a in range(8)]


def midpoint_rate_weights(T):
    """w with p'(t_i + T/2) = w . d_i."""
    return [_RATE_AT_HALF[a] * T ** (_ORDER[a] - 1) for a in range(8)]


def snap_weights(T):
    """(w1, w0) with d^4p/dt^4 = w1 . d_i at the segment's end and w0 . d_i at its start."""
    return (
        [_SNAP_AT_ONE[a] * T ** (_ORDER[a] - 4) for a in range(8)],
        [_SNAP_AT_ZERO[a] * T ** (_ORDER[a] - 4) for a in range(8)],
    )


def segment_polynomial(start, end, T):
    """c_0 .. c_7 of sum_j c_j tau^j, tau = (t - t_i) / T, from (p, v, a, j) at both ends."""
    D = [knot[r] * T**r for knot in (start, end) for r in range(4)]
    return tuple(sum(_M[j][b] * D[b] for b in range(8)) for j in range(8))


def derivative_polynomials(c, T, orders=7):
    """k[r] (r < orders): d^r p / dt^r = sum_j k[r][j] tau^j, k[r][j] = c_(j+r) (j+r)!/j! / T^r."""
    return [tuple(c[j + r] * _falling(j + r, r) / T**r for j in range(DEGREE + 1 - r)) for r in range(orders)]


def horner(k, tau):
    """sum_j k[j] tau^j."""
    s = 0.0
    for coefficient in reversed(k):
        s = s * tau + coefficient
    return s


def _keep_waypoints(points, yaws):
    kept_p, kept_y = [points[0]], [yaws[0]]
    for p, y in zip(points[1:], yaws[1:]):
        if math.dist(p, kept_p[-1]) > MIN_SEGMENT_LENGTH:
            kept_p.append(p)
            kept_y.append(y)
    return kept_p, kept_y


class MinSnapTrajectory:
    """A minimum-snap trajectory through waypoints (RotorPy's ``MinSnap``).

    Parameters
    ----------
    points : sequence of 3-sequences
        Waypoints, m.
    yaw_angles : sequence of floats, optional
        Yaw at each waypoint, rad (default 0).
    v_avg : float
        Average speed for the time allocation, m/s.
    v_start, v_end : 3-sequences
        Velocity at the first and last waypoint, m/s.
    v_max : float or None
        Upper bound on each velocity component at segment midpoints, m/s (RotorPy: 3).
    yaw_rate_max : float or None
        Upper bound on the yaw rate at segment midpoints, rad/s (RotorPy: 2 pi).

    Attributes
    ----------
    points, yaw : lists
        The kept waypoints and their yaw angles.
    delta_t : list of float
        Segment durations.
    t_keyframes : list of float
        Times of the kept waypoints.
    coefficients : list
        ``coefficients[i][axis]`` (axis 0..3 = x, y, z, yaw): the 8 coefficients c_j
        of sum_j c_j tau^j, tau = (t - t_i) / T_i, of segment i.
    """

    def __init__(
        self,
        points,
        yaw_angles=None,
        v_avg=1.0,
        v_start=(0.0, 0.0, 0.0),
        v_end=(0.0, 0.0, 0.0),
        v_max=3.0,
        yaw_rate_max=2 * math.pi,
    ):
        points = [tuple(float(c) for c in p) for p in points]
        if not points:
            raise ValueError("points violates len(points) >= 1")
        if not v_avg > 0:
            raise ValueError(f"v_avg = {v_avg!r} violates v_avg > 0")
        yaws = [0.0] * len(points) if yaw_angles is None else [float(y) for y in yaw_angles]
        if len(yaws) != len(points):
            raise ValueError(f"len(yaw_angles) = {len(yaws)} violates len(yaw_angles) == len(points) = {len(points)}")
        self.points, self.yaw = _keep_waypoints(points, yaws)
        self.v_avg = float(v_avg)
        m = len(self.points) - 1
        self.num_segments = m
        self.delta_t = [math.dist(self.points[i + 1], self.points[i]) / self.v_avg for i in range(m)]
        self.t_keyframes = [0.0]
        for dt in self.delta_t:
            self.t_keyframes.append(self.t_keyframes[-1] + dt)
        self._ends = [self.t_keyframes[i] + self.delta_t[i] for i in range(m)]
        if m == 0:
            self.coefficients = []
            return
        starts = [tuple(float(c) for c in v_start) + (0.0,), tuple(float(c) for c in v_end) + (0.0,)]
        self.bounds = (v_max, v_max, v_max, yaw_rate_max)
        knots = self._solve_knot_derivatives(starts)
        self.coefficients = []
        for i in range(m):
            T = self.delta_t[i]
            ends = [[[knots[k][r][axis] for r in range(4)] for k in (i, i + 1)] for axis in range(4)]
            self.coefficients.append([segment_polynomial(a, b, T) for a, b in ends])
        # per segment, axis: derivative_polynomials
        self._derivative_coefficients = [
            [derivative_polynomials(c, self.delta_t[i]) for c in self.coefficients[i]] for i in range(m)
        ]

    def _solve_knot_derivatives(self, boundary_velocity):
        """knots[k][r][axis]: derivative r (0..3) at knot k, for x, y, z, yaw."""
        m = self.num_segments
        values = [list(p) + [y] for p, y in zip(self.points, self.yaw)]
        # Index of each knot derivative in the free vector, or None when fixed.
        free = {}
        for k in range(1, m):
            for r in (1, 2, 3):
                free[(k, r)] = len(free)

        def fixed_value(k, r):
            if r == 0:
                return values[k]
            if r == 1 and k in (0, m):
                return list(boundary_velocity[0 if k == 0 else 1])
            return [0.0, 0.0, 0.0, 0.0]

        n = len(free)
        H = [[0.0] * n for _ in range(n)]
        rhs = [[0.0] * 4 for _ in range(n)]
        for i in range(m):
            Q = segment_cost(self.delta_t[i])
            slots = [(k, r) for k in (i, i + 1) for r in range(4)]
            for a, slot_a in enumerate(slots):
                if slot_a not in free:
                    continue
                row = free[slot_a]
                for b, slot_b in enumerate(slots):
                    q = Q[a][b]
                    if slot_b in free:
                        H[row][free[slot_b]] += q
                    else:
                        fv = fixed_value(*slot_b)
                        for axis in range(4):
                            rhs[row][axis] -= q * fv[axis]
        solution = [[0.0] * 4 for _ in range(n)]
        for axis in range(4):
            G, h = self._midpoint_rate_rows(free, fixed_value, axis)
            E, e = self._snap_continuity_rows(free, fixed_value, axis) if G else ([], [])
            b = [rhs[i][axis] for i in range(n)]
            for i, value in enumerate(_active_set_qp(H, b, G, h, E, e)):
                solution[i][axis] = value
        knots = []
        for k in range(m + 1):
            knots.append([solution[free[(k, r)]] if (k, r) in free else fixed_value(k, r) for r in range(4)])
        return knots

    def _midpoint_rate_rows(self, free, fixed_value, axis):
        """Rows G, h with G d_P <= h for p'(t_i + T_i/2) <= bound on one axis."""
        bound = self.bounds[axis]
        if bound is None:
            return [], []
        n = len(free)
        G, h = [], []
        for i in range(self.num_segments):
            weights = midpoint_rate_weights(self.delta_t[i])
            row, limit = [0.0] * n, float(bound)
            for a, slot in enumerate([(k, r) for k in (i, i + 1) for r in range(4)]):
                w = weights[a]
                if slot in free:
                    row[free[slot]] += w
                else:
                    limit -= w * fixed_value(*slot)[axis]
            G.append(row)
            h.append(limit)
        return G, h

    def _snap_continuity_rows(self, free, fixed_value, axis):
        """Rows E, e with E d_P = e for equal snap on both sides of each interior knot."""
        n = len(free)
        E, e = [], []
        for k in range(1, self.num_segments):
            row, value = [0.0] * n, 0.0
            for i, end, sign in ((k - 1, 0, 1.0), (k, 1, -1.0)):
                weights = snap_weights(self.delta_t[i])[end]
                for a, slot in enumerate([(kk, r) for kk in (i, i + 1) for r in range(4)]):
                    w = sign * weights[a]
                    if slot in free:
                        row[free[slot]] += w
                    else:
                        value -= w * fixed_value(*slot)[axis]
            E.append(row)
            e.append(value)
        return E, e

    @property
    def duration(self):
        """t_m, s."""
        return self.t_keyframes[-1]

    def segment(self, t):
        """(i, tau): the segment at time t (clipped to [0, t_m]) and its local time."""
        t = min(max(t, 0.0), self.t_keyframes[-1])
        i = min(bisect.bisect_left(self._ends, t), self.num_segments - 1)
        return i, (t - self.t_keyframes[i]) / self.delta_t[i]

    def derivatives(self, t, axis, orders=5):
        """d^r p / dt^r for r = 0 .. orders-1 on one axis (0..3 = x, y, z, yaw)."""
        if self.num_segments == 0:
            value = self.points[0][axis] if axis < 3 else self.yaw[0]
            return [value] + [0.0] * (orders - 1)
        i, tau = self.segment(t)
        return self.segment_derivatives(i, tau, axis, orders)

    def segment_derivatives(self, i, tau, axis, orders=5):
        """d^r p / dt^r, r = 0 .. orders-1, of segment i's polynomial at local time tau."""
        out = [horner(k, tau) for k in self._derivative_coefficients[i][axis][:orders]]
        return out + [0.0] * (orders - len(out))

    def evaluate(self, t):
        """Flat outputs at time t (float)."""
        axes = [self.derivatives(t, axis) for axis in range(3)]
        yaw = self.derivatives(t, 3, 3)
        return FlatOutput(*(tuple(axes[a][r] for a in range(3)) for r in range(5)), yaw[0], yaw[1], yaw[2])

    def snap_cost(self, axis):
        """J = integral of (d^4 p/dt^4)^2 dt over the whole trajectory, one axis."""
        total = 0.0
        for i in range(self.num_segments):
            c = self.coefficients[i][axis]
            total += sum(c[j] * _H[j][k] * c[k] for j in range(8) for k in range(8)) / self.delta_t[i] ** 7
        return total


def _active_set_qp(H, b, G, h, E=(), e=(), max_iterations=200):
    """argmin_x x^T H x - 2 b^T x s.t. G x <= h and E x = e (H symmetric positive definite).

    Each iteration solves the KKT system of the equalities and the working set W of
    inequalities held as equalities, with :func:`.linalg.solve`; then drops the
    member of W with the most negative multiplier, or else adds the most violated
    inequality, until x is feasible and every inequality multiplier is >= 0 (the KKT
    conditions). Without inequalities this is one solve of H x = b.
    """
    n = len(b)
    if n == 0:
        return []
    if not G:
        return solve(H, b)
    scale = max(1.0, max((abs(v) for v in h), default=1.0))
    working = []
    for _ in range(max_iterations):
        rows = list(E) + [G[c] for c in working]
        values = list(e) + [h[c] for c in working]
        k = len(rows)
        K = [[2.0 * H[i][j] for j in range(n)] + [row[i] for row in rows] for i in range(n)]
        K += [list(row) + [0.0] * k for row in rows]
        sol = solve(K, [2.0 * v for v in b] + values)
        x, multipliers = sol[:n], sol[n + len(E) :]
        if multipliers and min(multipliers) < 0.0:
            working.pop(min(range(len(working)), key=lambda i: multipliers[i]))
            continue
        violation = [sum(g * v for g, v in zip(G[c], x)) - h[c] for c in range(len(G))]
        worst = max(range(len(G)), key=lambda c: violation[c], default=None)
        if worst is None or violation[worst] <= 1e-12 * scale or worst in working:
            return x
        working.append(worst)
    raise RuntimeError("minimum snap: the active-set loop did not converge")
