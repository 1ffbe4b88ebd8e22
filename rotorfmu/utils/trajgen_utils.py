"""``rotorpy.utils.trajgen_utils``: random waypoints and minimum-snap trajectories through them (RotorPy 3.0.0's).

The same draws from numpy's global generator as RotorPy's, so a seed gives RotorPy's
waypoints; the trajectories are :class:`rotorfmu.trajectories.MinSnap`. As in RotorPy, the
distances between waypoints are only enforced with ``check_collision`` (the sampling box
around the previous waypoint bounds them otherwise).
"""

import numpy as np

from ..errors import UserError
from ..trajectories import MinSnap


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
    """``num_waypoints`` random (x, y, z) waypoints in ``world`` (RotorPy's ``sample_waypoints``), an (n, 3) array."""
    if min_distance > max_distance:
        raise UserError(f"sample_waypoints: min_distance = {min_distance} violates min_distance <= max_distance")
    occupancy_map = None
    if check_collision:
        from .occupancy_map import OccupancyMap

        occupancy_map = OccupancyMap(world=world, resolution=[0.5, 0.5, 0.5], margin=0.1)
    extents = np.asarray(world.world["bounds"]["extents"], dtype=float)
    low_world, high_world = extents[0::2] + world_buffer, extents[1::2] - world_buffer

    def far(point, points):
        return any(not min_distance <= np.linalg.norm(point - p) <= max_distance for p in points)

    def sample(points):
        low, high = low_world, high_world
        if points:
            low = np.max(np.vstack((low_world, points[-1] - max_distance)), axis=0)
            high = np.min(np.vstack((high_world, points[-1] + max_distance)), axis=0)
        point = np.random.uniform(low=low, high=high, size=(3,))  # noqa: NPY002 - RotorPy's global draws
        attempts = 0
        while occupancy_map is not None and (occupancy_map.is_occupied_metric(point) or far(point, points)):
            point = np.random.uniform(low=low, high=high, size=(3,))  # noqa: NPY002
            attempts += 1
            if attempts > max_attempts:
                raise UserError(f"sample_waypoints: no waypoint found in {max_attempts} attempts")
        return point

    points = [np.asarray(start_waypoint, dtype=float)] if start_waypoint is not None else [sample([])]
    for _ in range(num_waypoints - 1 - (end_waypoint is not None)):
        points.append(sample(points))
    if end_waypoint is not None:
        points.append(np.asarray(end_waypoint, dtype=float))
    return np.array(points)


def sample_trajectory(traj_obj, t_arr):
    """A trajectory's flat outputs at the times ``t_arr``: position, velocity, ..., yaw_ddot (RotorPy's order)."""
    flats = [traj_obj.update(t) for t in np.asarray(t_arr, dtype=float)]
    vectors = [np.array([f[k] for f in flats], dtype=float).reshape(-1, 3) for k in ("x", "x_dot", "x_ddot")]
    vectors += [np.array([f[k] for f in flats], dtype=float).reshape(-1, 3) for k in ("x_dddot", "x_ddddot")]
    scalars = [np.array([float(f[k]) for f in flats]) for k in ("yaw", "yaw_dot", "yaw_ddot")]
    return (*vectors, *scalars)


def generate_random_minsnap_traj(
    world, num_waypoints, v_avg_des, min_distance, max_distance, start_position, max_trials=100, seed=None
):
    """A :class:`~rotorfmu.trajectories.MinSnap` through random waypoints from ``start_position`` (RotorPy's).

    Returns None (and says so) when no trajectory with ``num_waypoints - 1`` segments was
    found in ``max_trials`` draws.
    """
    if seed is not None:
        np.random.seed(seed)  # noqa: NPY002 - RotorPy seeds the global generator
    for _ in range(max_trials):
        points = sample_waypoints(
            num_waypoints, world, start_waypoint=start_position, min_distance=min_distance, max_distance=max_distance
        )
        try:
            trajectory = MinSnap(points, v_avg=v_avg_des, verbose=False)
        except UserError:
            continue
        if trajectory.x_poly.shape == (num_waypoints - 1, 3, 8):
            return trajectory
    print("Could not generate trajectory! Try decreasing velocity or increasing spacing between waypoints")
    return None


__all__ = ["sample_waypoints", "sample_trajectory", "generate_random_minsnap_traj"]
