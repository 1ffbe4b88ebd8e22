"""Recorded time series of a run: a time vector and one column per ``component.variable``.

The master hands its rows, in chunks, to recorders as it goes: :class:`MemoryRecorder`
keeps them (every row, or an evenly thinned bounded set), :class:`CsvWriter` streams
them to a file written aside and renamed into place when the run ends, so memory stays
flat in simulated time and a file under the final name is never half written.
"""

import csv
import io
from pathlib import Path

import numpy as np

from .files import StreamedFile, read_partial

LEGACY_PARTIAL_MARK = "# partial: "  # how files written before the marker file ended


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
    partial : str, optional
        Why the run ended early (the results stop there), or None for a complete run.
    """

    def __init__(self, time, names, values, types=None, algorithm=None, partial=None):
        self.time = np.asarray(time, dtype=float)
        self.names = list(names)
        self.values = np.asarray(values, dtype=float).reshape(len(self.time), len(self.names))
        self.types = list(types) if types is not None else ["Real"] * len(self.names)
        self.algorithm = algorithm
        self.partial = partial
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
        dtype = [("time", "f8")] + [
            (n, "i4" if t in ("Integer", "Boolean") else "f8") for n, t in zip(self.names, self.types)
        ]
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
        """Write a CSV file: header ``time`` then the names (quoted where needed); reals to full precision.

        The file is written aside and renamed into place; a partial result gets the
        marker ``NAME.partial`` beside it (see :class:`CsvWriter`).
        """
        writer = CsvWriter(path, self.names, self.types)
        try:
            writer.write(self.time, self.values)
        except BaseException:
            writer.discard()
            raise
        return writer.close(self.partial)

    @classmethod
    def read_csv(cls, path):
        """Read a CSV written by :meth:`to_csv` (all columns as floats; ``partial`` from its marker file)."""
        partial = read_partial(path)
        with open(path, newline="") as f:
            header = next(csv.reader(f))
            for line in f:
                if line.startswith(LEGACY_PARTIAL_MARK):
                    partial = partial or line[len(LEGACY_PARTIAL_MARK) :].strip()
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2, comments="#")
        data = data.reshape(-1, len(header))
        return cls(data[:, 0], header[1:], data[:, 1:], partial=partial)


class MemoryRecorder:
    """Keeps the rows in memory: all of them, or at most about ``max_points`` evenly spaced.

    With ``max_points`` the kept rows are every s-th one, s doubling whenever the
    store is full, so memory is bounded whatever the simulated time (the last row is
    always added by :meth:`results`).
    """

    def __init__(self, width, max_points=None, reserve=1024):
        self.max_points = max_points
        self.stride = 1
        self.seen = 0  # rows offered so far
        self._n = 0
        capacity = reserve if max_points is None else min(reserve, max_points)
        self._time = np.empty(max(capacity, 1))
        self._values = np.empty((max(capacity, 1), width))
        self._last = None

    def __len__(self):
        return self._n

    def write(self, time, values):
        """Take a chunk of rows (times, values)."""
        first = self.seen
        self.seen += len(time)
        if len(time):
            self._last = (float(time[-1]), values[-1].copy())
        if self.max_points is not None:
            index = np.arange(first, first + len(time))
            keep = index % self.stride == 0
            while self._n + np.count_nonzero(keep) > self.max_points:
                self._thin()
                keep = index % self.stride == 0
            time, values = time[keep], values[keep]
        need = self._n + len(time)
        if need > len(self._time):
            capacity = max(need, 2 * len(self._time))
            if self.max_points is not None:
                capacity = max(need, min(capacity, self.max_points))
            grown_time = np.empty(capacity)
            grown_time[: self._n] = self._time[: self._n]
            grown = np.empty((capacity, self._values.shape[1]))
            grown[: self._n] = self._values[: self._n]
            self._time, self._values = grown_time, grown
        self._time[self._n : need] = time
        self._values[self._n : need] = values
        self._n = need

    def _thin(self):
        """Keep every other stored row (those on the doubled stride)."""
        self.stride *= 2
        kept = slice(0, self._n, 2)
        n = len(range(0, self._n, 2))
        self._time[:n] = self._time[kept]
        self._values[:n] = self._values[kept]
        self._n = n

    def truncate(self, rows):
        """Forget the rows from index ``rows`` on (only when every row is kept)."""
        if self.max_points is not None:
            raise ValueError("a thinned recorder cannot be truncated")
        self._n = min(self._n, rows)
        self.seen = self._n

    def arrays(self):
        """Copies of the kept (time, values); a thinned store also gets the last row."""
        time, values = self._time[: self._n], self._values[: self._n]
        if self.max_points is not None and self._last is not None and (not self._n or time[-1] != self._last[0]):
            return np.append(time, self._last[0]), np.vstack([values, self._last[1]])
        return time.copy(), values.copy()


class CsvWriter:
    """Streams rows to the CSV file ``path``: written aside, renamed into place by :meth:`close`.

    The header is ``time`` then the names, quoted where a name holds a comma or a quote;
    reals are written to full precision (``repr``), Integer and Boolean columns as
    integers. The file is a plain CSV that any reader takes as it is; a partial run
    (stopped early, or by a disk that filled up: the whole rows written so far are kept)
    leaves the marker ``NAME.partial`` beside it, holding the reason
    (:func:`~rotorfmu.cosim.files.partial_marker`). See :class:`~rotorfmu.cosim.files.StreamedFile`.

    Parameters
    ----------
    path : path-like
    names, types : lists of str
        The columns after ``time`` and their FMI types.
    option : str
        How the user named the path (for messages), e.g. ``"--out"``.
    """

    def __init__(self, path, names, types, option="results file"):
        self.path = Path(path)
        self.option = option
        self._file = StreamedFile(self.path, option)
        self.aside = self._file.aside  # None: a device or a pipe, written in place
        self._integer = [i for i, t in enumerate(types) if t in ("Integer", "Boolean")]
        header = io.StringIO()
        csv.writer(header, lineterminator="\n").writerow(["time"] + list(names))
        self._file.write(header.getvalue())

    @property
    def rows(self):
        """Rows written to the disk so far."""
        return max(0, self._file.lines - 1)

    @property
    def failure(self):
        """Why writing failed (the file then holds the rows written before), or None."""
        return self._file.failure

    def write(self, time, values):
        """Append rows: ``time`` shape (n,), ``values`` shape (n, columns); OutputFailed if the disk refuses."""
        integer = self._integer
        lines = []
        for t, row in zip(time.tolist(), values.tolist()):
            for i in integer:
                row[i] = int(row[i])
            lines.append(",".join(map(repr, [t] + row)))
        if lines:
            self._file.write("\n".join(lines) + "\n")

    def close(self, partial=None):
        """Finish the file (marked partial with ``partial``, the reason, if given) and rename it into place."""
        return self._file.close(partial)

    def discard(self):
        """Drop the file written aside (the final name is left as it was)."""
        self._file.discard()
