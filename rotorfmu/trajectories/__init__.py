"""RotorPy's trajectories, as descriptions of the ``Trajectory`` FMU.

Same names and constructor arguments as ``rotorpy.trajectories``::

    from rotorfmu.trajectories import HoverTraj, ThreeDCircularTraj, TwoDLissajous, ConstantSpeed, MinSnap

Each object knows the FMU parameters it stands for (:meth:`fmu_parameters`) and, like
RotorPy's, evaluates itself: ``update(t)`` returns the flat outputs ``x, x_dot,
x_ddot, x_dddot, x_ddddot, yaw, yaw_dot, yaw_ddot`` as numpy arrays and floats, from
the same equations (:mod:`rotorfmu.models.trajectories`, :mod:`rotorfmu.models.minsnap`)
the FMU runs. Deliberate differences from RotorPy 3.0.0: ``yaw_ddot`` is the true
second derivative where RotorPy's is wrong (circle and Lissajous with ``yaw_bool``),
and the circle's vertical jerk has the right sign. ``yaw_traj='forward'`` (or a
:class:`ForwardYaw`) faces the direction of travel with RotorPy's backward-difference
yaw rate, or with the exact one (``ForwardYaw(exact=True)``).
"""

import math

import numpy as np

from ..errors import UserError
from ..frontend.arguments import flag, indexed, indexed_matrix, integer, number, vector
from ..models import minsnap as _minsnap
from ..models import trajectories as _models

MAX_WAYPOINTS = 32
KINDS = {"hover": 0, "circle": 1, "lissajous": 2, "constant_speed": 3, "minsnap": 4}
_FLAT_KEYS = _models.FlatOutput._fields  # x, x_dot, ..., yaw_ddot: the equations' flat outputs


class ForwardYaw:
    """Face the direction of travel (RotorPy 3.0.0's ``ForwardYaw``).

    Pass it, or the string ``'forward'``, as ``yaw_traj`` of a trajectory.

    Parameters
    ----------
    speed_threshold : float
        Below this horizontal speed (m/s) the last heading is held.
    exact : bool
        False (default): RotorPy's yaw rate, a backward difference between communication
        points (0 at the first), and zero yaw acceleration — the same numbers as RotorPy.
        True: the exact yaw rate and acceleration of the heading.
    """

    def __init__(self, speed_threshold=1e-2, exact=False):
        self.speed_threshold = number(speed_threshold, "ForwardYaw speed_threshold", nonnegative=True)
        self.exact = flag(exact, "ForwardYaw exact")


def _yaw_traj(yaw_traj, owner):
    """The ForwardYaw of ``yaw_traj`` (None, 'forward' or a ForwardYaw), or None."""
    if yaw_traj is None:
        return None
    if isinstance(yaw_traj, str) and yaw_traj == "forward":
        return ForwardYaw()
    if isinstance(yaw_traj, ForwardYaw):
        return yaw_traj
    raise UserError(f"{owner}: yaw_traj={yaw_traj!r}; expected None, 'forward' or rotorfmu.trajectories.ForwardYaw")


def _as_dict(flat):
    out = {}
    for key, value in zip(_FLAT_KEYS, flat):
        out[key] = np.array(value, dtype=float) if isinstance(value, tuple) else float(value)
    return out


def _nan_flat():
    nan3 = (math.nan,) * 3
    return _as_dict((nan3,) * 5 + (math.nan,) * 3)


class _Trajectory:
    """Common part: ``update`` from a model with ``evaluate(t)``."""

    component = "trajectory"
    _periodic = False

    _yaw = None  # a ForwardYaw to face the direction of travel
    _heading = None  # its state for update(), made on first use

    def update(self, t):
        """The flat outputs at time ``t`` (s) as RotorPy's dict."""
        t = float(t)
        if not math.isfinite(t):
            return _nan_flat() if self._periodic else _as_dict(self._flat(self._t_end()))
        return _as_dict(self._flat(t))

    def _flat(self, t):
        flat = self._model.evaluate(t)
        if self._yaw is not None:
            if self._heading is None:
                self._heading = _models.ForwardYaw(self._yaw.speed_threshold, self._yaw.exact)
            flat = self._heading.apply(flat, t)
        return flat

    def _t_end(self):
        return 0.0

    def fmu_parameters(self):
        """The Trajectory FMU's parameters for this trajectory, ``{name: value}``."""
        yaw = (
            {}
            if self._yaw is None
            else {"yaw_mode": 2 if self._yaw.exact else 1, "yaw_speed_threshold": self._yaw.speed_threshold}
        )
        return {"kind": KINDS[self._kind], **self._parameters(), **yaw}


class HoverTraj(_Trajectory):
    """Hold position ``x0`` with zero yaw.

    Parameters
    ----------
    x0 : array_like, shape (3,)
        Position to hold, m.
    yaw_traj : None, 'forward' or ForwardYaw
        Face the direction of travel instead (:class:`ForwardYaw`).
    """

    _kind = "hover"

    def __init__(self, x0=np.array([0, 0, 0]), yaw_traj=None):
        self._yaw = _yaw_traj(yaw_traj, "HoverTraj")
        self.x0 = np.array(vector(x0, 3, "HoverTraj x0"))
        self._model = _models.Hover(self.x0)

    def _parameters(self):
        return indexed("x0", self.x0)


class ThreeDCircularTraj(_Trajectory):
    """x = c + (r_x cos w_x t, r_y sin w_y t, r_z sin w_z t), w = 2 pi f.

    Parameters
    ----------
    center, radius, freq : array_like, shape (3,)
        Centre (m), radius per axis (m), frequency per axis (Hz).
    yaw_bool : bool
        Command psi = 0.4 pi sin 2.5 t.
    yaw_traj : None, 'forward' or ForwardYaw
        Face the direction of travel instead (:class:`ForwardYaw`).
    """

    _kind = "circle"
    _periodic = True

    def __init__(
        self,
        center=np.array([0, 0, 0]),
        radius=np.array([1, 1, 1]),
        freq=np.array([0.2, 0.2, 0.2]),
        yaw_bool=False,
        yaw_traj=None,
    ):
        self._yaw = _yaw_traj(yaw_traj, "ThreeDCircularTraj")
        self.center = np.array(vector(center, 3, "ThreeDCircularTraj center"))
        self.radius = np.array(vector(radius, 3, "ThreeDCircularTraj radius"))
        self.freq = np.array(vector(freq, 3, "ThreeDCircularTraj freq"))
        self.yaw_bool = flag(yaw_bool, "ThreeDCircularTraj yaw_bool")
        self._model = _models.Circle3D(self.center, self.radius, self.freq, self.yaw_bool)

    def _parameters(self):
        return {
            **indexed("center", self.center),
            **indexed("radius", self.radius),
            **indexed("freq", self.freq),
            "yaw_bool": self.yaw_bool,
        }


class TwoDLissajous(_Trajectory):
    """x = (x_offset + A sin(a t + delta), y_offset + B sin(b t), height).

    Parameters
    ----------
    A, B : float
        Amplitudes, m.
    a, b : float
        Angular frequencies, rad/s.
    delta : float
        Phase of x, rad.
    x_offset, y_offset, height : float
        m.
    yaw_bool : bool
        Command psi = pi/4 sin pi t.
    yaw_traj : None, 'forward' or ForwardYaw
        Face the direction of travel instead (:class:`ForwardYaw`).
    """

    _kind = "lissajous"
    _periodic = True

    def __init__(self, A=1, B=1, a=1, b=1, delta=0, x_offset=0, y_offset=0, height=0, yaw_bool=False, yaw_traj=None):
        self._yaw = _yaw_traj(yaw_traj, "TwoDLissajous")
        values = dict(A=A, B=B, a=a, b=b, delta=delta, x_offset=x_offset, y_offset=y_offset, height=height)
        for key, value in values.items():
            setattr(self, key, number(value, f"TwoDLissajous {key}"))
        self.yaw_bool = flag(yaw_bool, "TwoDLissajous yaw_bool")
        self._model = _models.Lissajous2D(
            self.A, self.B, self.a, self.b, self.delta, self.x_offset, self.y_offset, self.height, self.yaw_bool
        )

    def _parameters(self):
        return {
            "A": self.A,
            "B": self.B,
            "a": self.a,
            "b": self.b,
            "delta": self.delta,
            "x_offset": self.x_offset,
            "y_offset": self.y_offset,
            "height": self.height,
            "yaw_bool": self.yaw_bool,
        }


class ConstantSpeed(_Trajectory):
    """Move at ``speed`` along ``axis`` from ``init_pos`` for ``dist``, then hold (a velocity step).

    Parameters
    ----------
    init_pos : array_like, shape (3,)
        Start, m.
    dist, speed : float
        Distance (m) and speed (m/s), both > 0.
    axis : {0, 1, 2}
    repeat : bool
        Accepted and, as in RotorPy, without effect.
    yaw_traj : None, 'forward' or ForwardYaw
        Face the direction of travel instead (:class:`ForwardYaw`).
    """

    _kind = "constant_speed"

    def __init__(self, init_pos, dist=1, speed=1, axis=0, repeat=False, yaw_traj=None):
        self._yaw = _yaw_traj(yaw_traj, "ConstantSpeed")
        self.init_pos = np.array(vector(init_pos, 3, "ConstantSpeed init_pos"))
        self.dist = number(dist, "ConstantSpeed dist", positive=True)
        self.speed = number(speed, "ConstantSpeed speed", positive=True)
        self.axis = integer(axis, "ConstantSpeed axis", low=0, high=2)
        self.repeat = repeat
        self._model = _models.ConstantSpeed(self.init_pos, self.dist, self.speed, self.axis)

    def _t_end(self):
        return self._model.t_width + 1.0

    def _parameters(self):
        return {**indexed("init_pos", self.init_pos), "dist": self.dist, "speed": self.speed, "axis": self.axis}


def _rotorpy_polynomials(model):
    """RotorPy's ``x_poly`` (m, 3, 8) and ``yaw_poly`` (m, 1, 8): per segment, highest power first, in the
    time since the segment's start (s); one waypoint gives RotorPy's (1, 3, 6) constant."""
    if not model.coefficients:
        x_poly = np.zeros((1, 3, 6))
        x_poly[0, :, -1] = model.points[0]
        yaw_poly = np.zeros((1, 1, 6))
        yaw_poly[0, 0, -1] = model.yaw[0]
        return x_poly, yaw_poly
    polys = np.array(
        [
            [[c[j] / T**j for j in range(len(c))][::-1] for c in axes]
            for axes, T in zip(model.coefficients, model.delta_t)
        ]
    )
    return polys[:, :3, :], polys[:, 3:, :]


class MinSnap(_Trajectory):
    """Minimum-snap piecewise 7th-order polynomials through waypoints (our own solver).

    Parameters
    ----------
    points : array_like, shape (m, 3)
        Waypoints, m; at most 32; waypoints closer than 0.1 m to the previous are dropped.
    yaw_angles : array_like, shape (m,), optional
        Yaw at each waypoint, rad (default 0).
    yaw_rate_max : float
        Bound on the yaw rate at segment midpoints, rad/s.
    poly_degree, yaw_poly_degree : int
        Only 7 is supported.
    v_max : float
        Bound on each velocity component at segment midpoints, m/s.
    v_avg : float
        Average speed of the time allocation, m/s.
    v_start, v_end : array_like, shape (3,)
        Boundary velocities, m/s.
    verbose : bool
        Accepted; the solver prints nothing.

    Attributes
    ----------
    t_keyframes, delta_t : ndarray
        Waypoint times and segment durations, s.
    x_poly, yaw_poly : ndarray, shape (m, 3, 8) and (m, 1, 8)
        RotorPy's polynomial coefficients per segment, highest power first, in the time
        since the segment's start (``np.polyval(x_poly[i, axis], t - t_keyframes[i])``).
    """

    _kind = "minsnap"

    def __init__(
        self,
        points,
        yaw_angles=None,
        yaw_rate_max=2 * np.pi,
        poly_degree=7,
        yaw_poly_degree=7,
        v_max=3,
        v_avg=1,
        v_start=[0, 0, 0],
        v_end=[0, 0, 0],
        verbose=True,
    ):
        if poly_degree != 7 or yaw_poly_degree != 7:
            raise UserError(
                f"MinSnap: poly_degree = {poly_degree!r}, yaw_poly_degree = {yaw_poly_degree!r}; only 7 is supported"
            )
        points = np.asarray(points, dtype=float)
        if points.ndim != 2 or points.shape[1] != 3 or len(points) < 1 or not np.all(np.isfinite(points)):
            raise UserError(f"MinSnap points has shape {points.shape}; expected (m, 3) finite waypoints")
        if len(points) > MAX_WAYPOINTS:
            raise UserError(f"MinSnap: {len(points)} waypoints violates at most {MAX_WAYPOINTS} (the FMU's capacity)")
        self.points = points
        if yaw_angles is None:
            yaw_angles = np.zeros(len(points))
        self.yaw_angles = np.array(vector(yaw_angles, len(points), "MinSnap yaw_angles"))
        self.yaw_rate_max = number(yaw_rate_max, "MinSnap yaw_rate_max", positive=True)
        self.v_max = number(v_max, "MinSnap v_max", positive=True)
        self.v_avg = number(v_avg, "MinSnap v_avg", positive=True)
        self.v_start = np.array(vector(v_start, 3, "MinSnap v_start"))
        self.v_end = np.array(vector(v_end, 3, "MinSnap v_end"))
        self._model = _minsnap.MinSnapTrajectory(
            points, self.yaw_angles, self.v_avg, self.v_start, self.v_end, self.v_max, self.yaw_rate_max
        )
        self.t_keyframes = np.array(self._model.t_keyframes)
        self.delta_t = np.array(self._model.delta_t)
        self.x_poly, self.yaw_poly = _rotorpy_polynomials(self._model)

    def _t_end(self):
        return self._model.t_keyframes[-1]

    def _parameters(self):
        n = len(self.points)
        waypoints = [tuple(p) for p in self.points] + [(0.0, 0.0, 0.0)] * (MAX_WAYPOINTS - n)
        yaws = list(self.yaw_angles) + [0.0] * (MAX_WAYPOINTS - n)
        return {
            "num_waypoints": n,
            **indexed_matrix("waypoints", waypoints),
            **indexed("yaw_angles", yaws),
            "v_avg": self.v_avg,
            **indexed("v_start", self.v_start),
            **indexed("v_end", self.v_end),
            "v_max": self.v_max,
            "yaw_rate_max": self.yaw_rate_max,
        }


__all__ = ["HoverTraj", "ThreeDCircularTraj", "TwoDLissajous", "ConstantSpeed", "MinSnap", "ForwardYaw"]
