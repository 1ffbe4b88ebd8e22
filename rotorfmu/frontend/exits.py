"""Why a run ended: RotorPy's ``ExitStatus`` and the checks made at each communication point.

At every point t_k, in RotorPy's order: the safety checks (any |v_i| > 20 m/s: OVER_SPEED;
any |w_i| > 100 rad/s: OVER_SPIN; the segment flown since t_k-1 within the safety margin
of a block or outside the bounds: COLLISION), then a non-finite state or motor command
(NAN_VALUE, INF_VALUE; RotorPy defines them but never checks), then the normal exit
(``terminate``), then TIMEOUT at t_final. The first that holds ends the run with t_k
kept.

Collisions are checked when the world has blocks (as RotorPy) and also against the
bounds of a world the user passed without blocks (RotorPy checks nothing then); the
default world (no ``world=``) is unbounded.
"""

import math
from enum import Enum

import numpy as np

OVER_SPEED_LIMIT = 20.0  # m/s per component (RotorPy's message says 100)
OVER_SPIN_LIMIT = 100.0  # rad/s per component


class ExitStatus(Enum):
    """Exit status values indicate the reason for simulation termination (RotorPy's)."""

    COMPLETE = "Success: End reached."
    TIMEOUT = "Timeout: Simulation end time reached."
    INF_VALUE = "Failure: Your controller returned inf motor speeds."
    NAN_VALUE = "Failure: Your controller returned nan motor speeds."
    OVER_SPEED = (
        "Failure: Your quadrotor is out of control; it is going faster than 100 m/s. "
        "The Guinness World Speed Record is 73 m/s."
    )
    OVER_SPIN = (
        "Failure: Your quadrotor is out of control; it is spinning faster than 100 rad/s. "
        "The onboard IMU can only measure up to 52 rad/s (3000 deg/s)."
    )
    FLY_AWAY = "Failure: Your quadrotor is out of control; it flew away with a position error greater than 20 meters."
    COLLISION = "Failure: Your quadrotor collided with an object."


def hover_exit(trajectory, x0):
    """RotorPy's default normal exit: hover at the trajectory's end point.

    Returns ``exit(t, x, v, q)`` that gives COMPLETE when t >= t_min, |x - x_f| < 0.02 m,
    |v| <= 0.03 m/s and the attitude is within 0.02 rad of yaw psi_f, with
    ``x_f, psi_f = trajectory.update(inf)``; t_min is 1 s if the flight starts at x_f.
    """
    final = trajectory.update(np.inf)
    xf = np.asarray(final["x"], dtype=float)
    half = 0.5 * float(final["yaw"])
    qf = (0.0, 0.0, math.sin(half), math.cos(half))
    t_min = 1.0 if np.array_equal(np.asarray(x0, dtype=float), xf) else 0.0

    def check(t, x, v, q):
        if t < t_min or not np.linalg.norm(x - xf) < 0.02 or not np.linalg.norm(v) <= 0.03:
            return None
        # rotation angle of q_f (x) q^-1
        bx, by, bz, bw = -q[0], -q[1], -q[2], q[3]
        ax, ay, az, aw = qf
        ex = aw * bx + ax * bw + ay * bz - az * by
        ey = aw * by - ax * bz + ay * bw + az * bx
        ez = aw * bz + ax * by - ay * bx + az * bw
        ew = aw * bw - ax * bx - ay * by - az * bz
        angle = 2.0 * math.atan2(math.sqrt(ex * ex + ey * ey + ez * ez), abs(ew))
        return ExitStatus.COMPLETE if angle <= 0.02 else None

    return check


def _columns(*slices):
    """One slice if the slices follow each other (a cheap view), else an index array."""
    if all(a.stop == b.start for a, b in zip(slices, slices[1:])):
        return slice(slices[0].start, slices[-1].stop)
    return np.concatenate([np.arange(s.start, s.stop) for s in slices])


class ExitMonitor:
    """The master's ``until`` hook: records why and where the run ended.

    Parameters
    ----------
    index : dict
        ``{"x": slice or indices, "v", "q", "w", "wind", "rotor_speeds", "cmd": ...}`` into
        the recorded values.
    n_final : int
        Index of the last communication point (t_final).
    sim_rate : float
        Points per second.
    world : World or None
        Checked for collisions (None: no check).
    margin : float
        Safety margin, m.
    terminate : None, False or callable
        RotorPy's: None the hover exit, False never, else ``terminate(t, state)``.
    trajectory, x0
        For the hover exit.
    """

    def __init__(self, index, n_final, sim_rate, world, margin, terminate, trajectory, x0):
        self.index = index
        self.n_final = n_final
        self.sim_rate = sim_rate
        self.world = world
        self.margin = margin
        self.safety = _columns(index["v"], index["w"])
        self.limits = np.array([OVER_SPEED_LIMIT] * 3 + [OVER_SPIN_LIMIT] * 3)
        self.finite = _columns(*(index[k] for k in ("x", "v", "w", "q", "cmd")))
        if terminate is None:
            hover = hover_exit(trajectory, x0)
            self.normal = lambda t, values: hover(t, values[index["x"]], values[index["v"]], values[index["q"]])
        elif terminate is False:
            self.normal = None
        else:

            def custom(t, values):
                state = {k: values[index[k]].copy() for k in ("x", "v", "q", "w", "wind", "rotor_speeds")}
                return terminate(t, state)

            self.normal = custom
        self.status = None
        self.k = None
        self._previous_x = None
        self.times = None  # the sample times, if not k / sim_rate (RotorPy's accumulated grid)

    def __call__(self, k, values):
        """Return True (and set :attr:`status`, :attr:`k`) if the run ends at point k."""
        status = self._check(k, values)
        if status:
            self.status, self.k = status, k
            return True
        return False

    def _check(self, k, values):
        safety = np.abs(values[self.safety]) > self.limits
        if safety.any():
            return ExitStatus.OVER_SPEED if safety[:3].any() else ExitStatus.OVER_SPIN
        x = values[self.index["x"]]
        if self.world is not None:
            path = x if self._previous_x is None else np.vstack((self._previous_x, x))
            self._previous_x = x.copy()
            if len(self.world.path_collisions(path, self.margin)):
                return ExitStatus.COLLISION
        checked = values[self.finite]
        if not math.isfinite(checked.sum()):
            return ExitStatus.NAN_VALUE if np.isnan(checked).any() else ExitStatus.INF_VALUE
        if self.normal is not None:
            status = self.normal(k / self.sim_rate if self.times is None else float(self.times[k]), values)
            if status:
                return status
        if k >= self.n_final:
            return ExitStatus.TIMEOUT
        return None


class SafetyExit:
    """RotorPy's safety exits for any system with a ``vehicle`` component, as a master's ``until`` hook.

    At each point: any |v_i| > 20 m/s is OVER_SPEED, any |w_i| > 100 rad/s OVER_SPIN
    (RotorPy's ``safety_exit``; its empty default world checks no bounds). The run ends at
    the first point that breaks one, that point kept; :attr:`status`, :attr:`k` and
    :meth:`describe` say which.

    Parameters
    ----------
    columns : sequence of int
        Where ``vehicle.v[1..3]`` and ``vehicle.w[1..3]`` are in the recorded values
        (:meth:`for_names` finds them).
    names : list of str
        Their names, for the message.
    """

    def __init__(self, columns, names):
        self.columns = np.asarray(columns)
        self.names = names
        self.limits = np.array([OVER_SPEED_LIMIT] * 3 + [OVER_SPIN_LIMIT] * 3)
        self.status = None
        self.k = None
        self.value = None

    @classmethod
    def for_names(cls, names, component="vehicle"):
        """The hook for a run recording ``names``, or None if the component's v and w are not among them."""
        wanted = [f"{component}.{base}[{i}]" for base in ("v", "w") for i in (1, 2, 3)]
        index = {name: i for i, name in enumerate(names)}
        if not all(name in index for name in wanted):
            return None
        return cls([index[name] for name in wanted], wanted)

    def __call__(self, k, values):
        broken = np.abs(values[self.columns]) > self.limits
        if not broken.any():
            return False
        i = int(np.flatnonzero(broken)[0])
        self.status = ExitStatus.OVER_SPEED if i < 3 else ExitStatus.OVER_SPIN
        self.k, self.value = k, (self.names[i], float(values[self.columns[i]]), float(self.limits[i]))
        return True

    def describe(self, time):
        """One line: the exit, where and why, e.g. ``OVER_SPEED at t = 2.43 s: |vehicle.v[3]| = 20.1 > 20``."""
        name, value, limit = self.value
        unit = "m/s" if self.status is ExitStatus.OVER_SPEED else "rad/s"
        return (
            f"{self.status.name} at t = {time:.6g} s: |{name}| = {abs(value):.4g} {unit} > {limit:g} {unit} "
            "(RotorPy's safety exit: the vehicle is out of control)"
        )
