"""``rotorfmu.models.scalar.norm3`` on each kind of argument it takes."""

import math

import casadi as ca
import numpy as np

from rotorfmu.linear import linearize, trim
from rotorfmu.models.scalar import norm3


def test_norm3_on_symbols_is_guarded_at_the_origin():
    # casadi's SX has __array_ufunc__ like numpy's arrays; it must still take the guarded root, whose
    # derivative at zero airspeed is 0 (the bare sqrt's is NaN: the hover linearisation with drag broke)
    v = ca.SX.sym("v", 3)
    jacobian = ca.Function("j", [v], [ca.jacobian(norm3(v[0], v[1], v[2]), v)])
    np.testing.assert_array_equal(np.array(jacobian([0.0, 0.0, 0.0])), [[0.0, 0.0, 0.0]])
    assert np.isfinite(np.asarray(linearize("hummingbird", trim("hummingbird")).A)).all()


def test_norm3_on_numbers_and_arrays_is_the_correctly_rounded_root():
    assert norm3(3.0, 4.0, 12.0) == 13.0
    a = np.array([1.0, 0.1, 3.0])
    expected = [math.sqrt(x * x + (2 * x) * (2 * x) + (3 * x) * (3 * x)) for x in a]  # math.sqrt per element
    np.testing.assert_array_equal(norm3(a, 2 * a, 3 * a), expected)
