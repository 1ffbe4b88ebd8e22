"""``rotorpy.utils.trajgen_utils``: random waypoints and minimum-snap trajectories through them, RotorPy's.

::

    traj = generate_random_minsnap_traj(world, 3, 1.0, 1.0, 2.0, start_position, seed=0)
    x, v, a, j, s, yaw, yaw_dot, yaw_ddot = sample_trajectory(traj, np.linspace(0, 2, 50))

The waypoints are drawn with numpy's global generator in RotorPy's order, so a seed gives
RotorPy's waypoints. Waypoint k is uniform in the box of the world's bounds shrunk by
``world_buffer``, intersected (after the first) with the cube of half-width
``max_distance`` about waypoint k - 1. With ``check_collision`` a draw is repeated while it
lies in an occupied voxel (an :class:`~rotorfmu.utils.occupancy_map.OccupancyMap` of
0.5 m voxels, margin 0.1 m) or nearer than ``min_distance`` or farther than
``max_distance`` from an earlier waypoint; without it every draw is kept (RotorPy's rule).
"""

import numpy as np

from ..errors import UserError
from ..trajectories.minsnap import MinSnap


def sample_waypoints(
    num_waypoints,
    world,
    world_buffer=2,
    check_collision=False,
    min_distance=1,
    max_distance=3,
    max_attempts=1000,
    start_waypoint=None,
    end_waypoint=None,
):
    """Random waypoints in ``world``, RotorPy's ``sample_waypoints``.

    Parameters
    ----------
    num_waypoints : int
        How many, counting ``start_waypoint`` and ``end_waypoint`` when given.
    world : World
    world_buffer : float
        m kept clear of the bounds.
    check_collision : bool
        Redraw waypoints in occupied voxels or at a distance outside [min_distance, max_distance].
    min_distance, max_distance : float
        m between waypoints (see the module docstring).
    max_attempts : int
        Redraws allowed per waypoint.
    start_waypoint, end_waypoint : array_like, shape (3,), optional
        Fixed first and last waypoints.

    Returns
    -------
    ndarray, shape (num_waypoints, 3)

    Raises
    ------
    UserError
        If ``min_distance > max_distance`` or a waypoint needs more than ``max_attempts`` redraws.
    """
    if min_distance > max_distance:
        raise UserError(f"sample_waypoints: min_distance = {min_distance} violates min_distance <= max_distance")
    bounds = np.asarray(world.world["bounds"]["extents"], dtype=float)
    low_world, high_world = bounds[0::2] + world_buffer, bounds[1::2] - world_buffer
    occupancy = None
    if check_collision:
        from .occupancy_map import OccupancyMap

        occupancy = OccupancyMap(world, resolution=[0.5, 0.5, 0.5], margin=0.1)

    def rejected(point, earlier):
        if occupancy is None:
            return False
        distances = [np.linalg.norm(point - w) for w in earlier]
        return occupancy.is_occupied_metric(point) or any(d < min_distance or d > max_distance for d in distances)

    def draw(earlier):
        low, high = low_world, high_world
        if earlier:
            low = np.maximum(low_world, earlier[-1] - max_distance)
            high = np.minimum(high_world, earlier[-1] + max_distance)
        point = np.random.uniform(low=low, high=high, size=(3,))
        attempts = 0
        while rejected(point, earlier):
            point = np.random.uniform(low=low, high=high, size=(3,))
            attempts += 1
            if attempts > max_attempts:
                raise UserError(f"sample_waypoints: no free waypoint after {max_attempts} attempts")
        return point

    waypoints = [np.asarray(start_waypoint)] if start_waypoint is not None else [draw([])]
    inner = num_waypoints - 1 - (end_waypoint is not None)
    for _ in range(inner):
        waypoints.append(draw(waypoints))
    if end_waypoint is not None:
        waypoints.append(np.asarray(end_waypoint))
    return np.array(waypoints)


def sample_trajectory(traj_obj, t_arr):
    """A trajectory's flat outputs at the times ``t_arr`` (N,), RotorPy's ``sample_trajectory``.

    Parameters
    ----------
    traj_obj : object
        Anything with RotorPy's ``update(t)`` returning the flat outputs.
    t_arr : ndarray, shape (N,)
        s.

    Returns
    -------
    position, velocity, acceleration, jerk, snap : ndarray, shape (N, 3)
    yaw, yaw_dot, yaw_ddot : ndarray, shape (N,)
    """
    flats = [traj_obj.update(t) for t in np.asarray(t_arr)]
    vectors = [
        np.array([f[k] for f in flats], dtype=float).reshape(-1, 3)
        for k in ("x", "x_dot", "x_ddot", "x_dddot", "x_ddddot")
    ]
    scalars = [np.array([f[k] for f in flats], dtype=float).reshape(-1) for k in ("yaw", "yaw_dot", "yaw_ddot")]
    return (*vectors, *scalars)


def generate_random_minsnap_traj(
    world, num_waypoints, v_avg_des, min_distance, max_distance, start_position, max_trials=100, seed=None
):
    """A :class:`~rotorfmu.trajectories.minsnap.MinSnap` through random waypoints, RotorPy's.

    Parameters
    ----------
    world : World
    num_waypoints : int
        Waypoints, the first ``start_position``.
    v_avg_des : float
        Average speed, m/s.
    min_distance, max_distance : float
        As :func:`sample_waypoints`.
    start_position : array_like, shape (3,)
    max_trials : int
        Sets of waypoints tried.
    seed : int, optional
        Seeds numpy's global generator first (as RotorPy does).

    Returns
    -------
    MinSnap or None
        None (with a message) if no trial gave a trajectory through all the waypoints.
    """
    if seed is not None:
        np.random.seed(seed)
    for _ in range(max_trials):
        waypoints = sample_waypoints(
            num_waypoints, world, start_waypoint=start_position, min_distance=min_distance, max_distance=max_distance
        )
        try:
            traj = MinSnap(waypoints, v_avg=v_avg_des, verbose=False)
        except (UserError, TypeError):
            continue
        if traj.x_poly is not None and traj.yaw_poly is not None and traj.x_poly.shape == (num_waypoints - 1, 3, 8):
            return traj
    print("Could not generate trajectory! Try decreasing velocity or increasing spacing between waypoints")
    return None


__all__ = ["generate_random_minsnap_traj", "sample_trajectory", "sample_waypoints"]
