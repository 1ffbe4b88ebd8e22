"""Generated XML files compared as a reader would: the same structure, numbers equal to a tolerance.

A generated ``.ssd`` or ``.ssv`` carries numbers computed through LAPACK (the LQR gains)
whose last digits depend on the CPU's BLAS kernels (AVX2, AVX-512, NEON): regenerated on
another machine they differ at about 1e-9 relative. Comparing the bytes then reports a
stale file where nothing changed. Here tags, attribute names, element order and every
non-numeric text must be equal; a text that reads as a number on both sides is compared
as a float, ``|a - b| <= atol + rtol * max(|a|, |b|)``.
"""

import math

from ._xml import parse

RTOL = 1e-8  # a hundred times the spread of the LQR gains over OpenBLAS's x86-64 kernels
ATOL = 1e-12  # the LQR export rounds |value| < 1e-12 to zero


def _number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def same_value(expected, actual, rtol=RTOL, atol=ATOL):
    """Whether two attribute or element texts agree: equal, or both numbers within the tolerance."""
    if expected == actual:
        return True
    a, b = _number(expected), _number(actual)
    if a is None or b is None:
        return False
    return math.isclose(a, b, rel_tol=rtol, abs_tol=atol)


def _text(value):
    return (value or "").strip()


def _where(path, element):
    tag = element.tag if isinstance(element.tag, str) else "comment"
    name = element.get("name") if isinstance(element.tag, str) else None
    return f"{path}/{tag.rpartition('}')[2]}" + (f"[{name}]" if name is not None else "")


def element_difference(expected, actual, rtol=RTOL, atol=ATOL, where=""):
    """The first difference between two lxml elements as one line, or ``None`` if they agree."""
    here = _where(where, expected)
    if expected.tag != actual.tag:
        return f"{here}: element {actual.tag} where {expected.tag} was expected"
    if set(expected.attrib) != set(actual.attrib):
        return f"{here}: attributes {sorted(actual.attrib)} where {sorted(expected.attrib)} were expected"
    for key, value in expected.attrib.items():
        if not same_value(value, actual.attrib[key], rtol, atol):
            return f"{here}: {key}={actual.attrib[key]!r} where {value!r} was expected"
    if not same_value(_text(expected.text), _text(actual.text), rtol, atol):
        return f"{here}: text {_text(actual.text)!r} where {_text(expected.text)!r} was expected"
    children, others = list(expected), list(actual)
    if len(children) != len(others):
        return f"{here}: {len(others)} child elements where {len(children)} were expected"
    for child, other in zip(children, others):
        found = element_difference(child, other, rtol, atol, here)
        if found:
            return found
        if not same_value(_text(child.tail), _text(other.tail), rtol, atol):
            return f"{_where(here, child)}: trailing text {_text(other.tail)!r}"
    return None


def xml_difference(expected, actual, rtol=RTOL, atol=ATOL):
    """The first difference between two XML files as one line, or ``None`` if they agree.

    Parameters
    ----------
    expected, actual : path-like
        The committed file and the regenerated one.
    rtol, atol : float
        Relative and absolute tolerance of numbers, ``|a - b| <= atol + rtol * max(|a|, |b|)``.

    Returns
    -------
    str or None
        E.g. ``"/ParameterSet[crazyflie_lqr]/Parameters/Parameter[K[1,9]]/Real: value='8.97' where
        '8.96' was expected"``.
    """
    return element_difference(parse(expected), parse(actual), rtol, atol)
