"""Recorded time series of a run: a time vector and one column per ``component.variable``."""

from pathlib import Path

import numpy as np


class Results:
    """Values at the communication points t_k = t0 + k h.

    Parameters
    ----------
    time : numpy.ndarray
        Shape (n,).
    names : list of str
        Column names ``component.variable``.
    values : numpy.ndarray
        Shape (n, len(names)), float64 (Integer and Boolean values are exact in it).
    types : list of str
        FMI type of each column (``Real``, ``Integer``, ``Boolean``).
    algorithm : str
        The master algorithm that produced them.
    """

    def __init__(self, time, names, values, types=None, algorithm=None):
        self.time = np.asarray(time, dtype=float)
        self.names = list(names)
        self.values = np.asarray(values, dtype=float).reshape(len(self.time), len(self.names))
        self.types = list(types) if types is not None else ["Real"] * len(self.names)
        self.algorithm = algorithm
        self._index = {name: i for i, name in enumerate(self.names)}

    def __len__(self):
        return len(self.time)

    def __contains__(self, name):
        return name == "time" or name in self._index

    def __getitem__(self, name):
        """The column ``name`` (``"time"`` or ``"component.variable"``) as an array."""
        if name == "time":
            return self.time
        return self.values[:, self._index[name]]

    def columns(self, prefix):
        """Names of the columns starting with ``prefix``, in order."""
        return [n for n in self.names if n.startswith(prefix)]

    def to_structured(self):
        """A numpy structured array with a ``time`` field and one field per column."""
        dtype = [("time", "f8")] + [(n, "i4" if t in ("Integer", "Boolean") else "f8") for n, t in zip(self.names, self.types)]
        out = np.empty(len(self.time), dtype=dtype)
        out["time"] = self.time
        for i, name in enumerate(self.names):
            out[name] = self.values[:, i]
        return out

    def to_dataframe(self):
        """A pandas DataFrame with columns ``time`` and the recorded names."""
        import pandas as pd

        frame = pd.DataFrame(self.values, columns=self.names)
        for name, t in zip(self.names, self.types):
            if t in ("Integer", "Boolean"):
                frame[name] = frame[name].astype("int64")
        frame.insert(0, "time", self.time)
        return frame

    def to_csv(self, path):
        """Write a CSV file: header ``time`` then the names; reals to full precision."""
        integer = [t in ("Integer", "Boolean") for t in self.types]
        with open(Path(path), "w", newline="") as f:
            f.write(",".join(["time"] + self.names) + "\n")
            for t, row in zip(self.time, self.values):
                cells = [repr(float(t))]
                cells += [str(int(v)) if is_int else repr(float(v)) for v, is_int in zip(row, integer)]
                f.write(",".join(cells) + "\n")
        return Path(path)

    @classmethod
    def read_csv(cls, path):
        """Read a CSV written by :meth:`to_csv` (all columns as floats)."""
        with open(path) as f:
            header = f.readline().strip().split(",")
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        return cls(data[:, 0], header[1:], data[:, 1:])
