"""Numbers typed by a user, read strictly: ASCII digits only, no underscores.

Python's ``float`` and ``int`` read ``"0_03"`` as 3 and ``"٣"`` (an Arabic-Indic
digit) as 3: a typo becomes a valid, wrong value. :func:`real` and :func:`integer`
accept only the plain notation (``-1``, ``0.03``, ``3e-2``, ``.5``, ``inf``, ``nan``)
and raise ``ValueError`` for anything else, so every caller keeps its own message.
"""

import re

_REAL = re.compile(r"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|inf|infinity|nan)", re.ASCII | re.IGNORECASE)
_INTEGER = re.compile(r"[+-]?\d+", re.ASCII)


def real(value):
    """``value`` as a float; text must be a plain ASCII number (``ValueError`` otherwise).

    Non-text values (numbers, numpy scalars) go to ``float`` unchanged.
    """
    if isinstance(value, (str, bytes)):
        text = value.decode("ascii", "replace") if isinstance(value, bytes) else value
        if not _REAL.fullmatch(text.strip()):
            raise ValueError(f"not a plain number: {value!r}")
        return float(text)
    return float(value)


def integer(value):
    """``value`` as an int; text must be plain ASCII digits with an optional sign (``ValueError`` otherwise)."""
    if isinstance(value, (str, bytes)):
        text = value.decode("ascii", "replace") if isinstance(value, bytes) else value
        if not _INTEGER.fullmatch(text.strip()):
            raise ValueError(f"not a plain integer: {value!r}")
        return int(text)
    if isinstance(value, float):
        raise ValueError(f"not an integer: {value!r}")
    return int(value)
