"""A downward range finder: the distance from the vehicle to the ground plane z = 0 along its body -z axis."""

from .rotation import rotation_matrix


def slant_range(x, q, max_range):
    """Range along the body -z axis to z = 0, m; ``max_range`` when the ground is farther or not below.

    The ray x - s R e3 (s >= 0) meets z = 0 at s = x_z / R_33 when R_33 > 0.
    """
    r33 = rotation_matrix(q)[2][2]
    if r33 <= 0.0 or x[2] < 0.0:
        return max_range
    return min(x[2] / r33, max_range)
