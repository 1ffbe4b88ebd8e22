"""What a user types, read strictly: numbers (ASCII digits only, no underscores) and ``CC``.

Python's ``float`` and ``int`` read ``"0_03"`` as 3 and ``"٣"`` (an Arabic-Indic
digit) as 3: a typo becomes a valid, wrong value. :func:`real` and :func:`integer`
accept only the plain notation (``-1``, ``0.03``, ``3e-2``, ``.5``, ``inf``, ``nan``)
and raise ``ValueError`` for anything else, so every caller keeps its own message.
"""

import os
import re
import shlex
import shutil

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


def c_compiler():
    """The C compiler's command as a list, or None if there is none.

    ``CC`` (default ``cc``) is split into words as make's shell splits it, so
    ``CC='gcc -O0'`` or ``CC='ccache gcc'`` work; its first word must be a program on ``PATH``.
    """
    text = os.environ.get("CC", "").strip() or "cc"
    try:
        words = shlex.split(text)
    except ValueError:  # an unbalanced quote
        return None
    if not words or shutil.which(words[0]) is None:
        return None
    return words
