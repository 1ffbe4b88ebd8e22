"""``rotorpy.utils.numpy_encoding``: JSON with numpy arrays, in RotorPy's layout.

::

    text = json.dumps(data, cls=NumpyJSONEncoder, indent=4)   # arrays written as lists
    data = to_ndarray(json.loads(text))                        # numeric lists back to arrays

:class:`NumpyJSONEncoder` writes a value on one line when its compact form fits in
``MAX_WIDTH`` (80) characters; a longer list or dict gets one element per line, indented
by ``indent`` per level. :func:`to_ndarray` turns every list that numpy can read as a
rectangular array of ``dtype`` into one, and leaves other values alone.
"""

import json

import numpy as np


def to_ndarray(obj, dtype=np.float64):
    """Convert the numeric lists in ``obj`` to arrays, recursively.

    Parameters
    ----------
    obj : object
        A dict (converted in place and returned), a list, or any other value (returned as it is).
    dtype : numpy dtype
        The dtype of the arrays made from lists at this level; the values of a dict are
        converted with float64, as RotorPy does.

    Returns
    -------
    object
        ``obj`` with each list numpy can read as an array of ``dtype`` replaced by that
        array, and each other list by the list of its converted elements.
    """
    if isinstance(obj, dict):
        for key in obj:
            obj[key] = to_ndarray(obj[key])
        return obj
    if isinstance(obj, list):
        try:
            return np.array(obj, dtype=dtype)
        except (TypeError, ValueError):
            return [to_ndarray(item) for item in obj]
    return obj


def _plain(o):
    """``o`` with numpy arrays and scalars as Python lists and numbers (for ``json.dumps``)."""
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, dict):
        return {key: _plain(value) for key, value in o.items()}
    if isinstance(o, (list, tuple)):
        return [_plain(value) for value in o]
    return o


class NumpyJSONEncoder(json.JSONEncoder):
    """A JSON encoder that writes numpy arrays as lists and short collections on one line.

    Use it as ``json.dumps(data, cls=NumpyJSONEncoder, indent=4)``. A value whose compact
    JSON (``json.dumps`` with its default separators) is at most :attr:`MAX_WIDTH`
    characters long is written as that one line; otherwise a list or dict is written
    with one element per line.
    """

    MAX_WIDTH = 80  # characters of a value written on one line
    MAX_ITEMS = 80  # RotorPy's constant (it does not use it either)

    def encode(self, o):
        """The JSON text of ``o``."""
        return self._encode(_plain(o), 0)

    def _encode(self, o, level):
        line = json.dumps(o)
        if len(line) <= self.MAX_WIDTH:
            return line
        pad = self.indent if isinstance(self.indent, str) else " " * (self.indent or 0)
        inner, outer = pad * (level + 1), pad * level
        if isinstance(o, list):
            items = [inner + self._encode(item, level + 1) for item in o]
            return "[\n" + ",\n".join(items) + "\n" + outer + "]"
        if isinstance(o, dict):
            items = [f"{inner}{json.dumps(key)}: {self._encode(value, level + 1)}" for key, value in o.items()]
            return "{\n" + ",\n".join(items) + "\n" + outer + "}"
        return line


__all__ = ["NumpyJSONEncoder", "to_ndarray"]
