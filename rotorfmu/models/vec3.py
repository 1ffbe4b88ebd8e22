"""3-vectors and 3x3 matrices as plain tuples.

A vector is ``(x, y, z)``; a matrix is a tuple of three rows. Only +, -, * and / are
used, so the entries may be floats or casadi symbols.
"""

E3 = (0.0, 0.0, 1.0)
ZERO = (0.0, 0.0, 0.0)


def add(a, b):
    """a + b."""
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a, b):
    """a - b."""
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def scale(s, a):
    """s a for a scalar s."""
    return (s * a[0], s * a[1], s * a[2])


def dot(a, b):
    """a . b."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    """a x b."""
    return (
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    )


def matvec(m, a):
    """M a."""
    return (dot(m[0], a), dot(m[1], a), dot(m[2], a))


def transpose_matvec(m, a):
    """M^T a."""
    return (
        m[0][0] * a[0] + m[1][0] * a[1] + m[2][0] * a[2],
        m[0][1] * a[0] + m[1][1] * a[1] + m[2][1] * a[2],
        m[0][2] * a[0] + m[1][2] * a[1] + m[2][2] * a[2],
    )


def transpose(m):
    """M^T."""
    return tuple(zip(*m))


def matmul(a, b):
    """A B."""
    bt = transpose(b)
    return tuple(tuple(dot(row, col) for col in bt) for row in a)


def determinant(m):
    """det M."""
    return dot(m[0], cross(m[1], m[2]))


def inverse(m):
    """M^-1 by the adjugate (rows of the inverse are columns of the cofactors)."""
    det = determinant(m)
    c0 = cross(m[1], m[2])
    c1 = cross(m[2], m[0])
    c2 = cross(m[0], m[1])
    return tuple(tuple(c[j] / det for c in (c0, c1, c2)) for j in range(3))


def hat(a):
    """The skew matrix with hat(a) b = a x b."""
    return (
        (0.0, -a[2], a[1]),
        (a[2], 0.0, -a[0]),
        (-a[1], a[0], 0.0),
    )


def vee(m):
    """The vector of a skew matrix: vee(hat(a)) = a."""
    return (m[2][1], m[0][2], m[1][0])
