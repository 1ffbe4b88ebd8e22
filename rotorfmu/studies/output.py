"""Writing a study's table: each row streamed to the CSV as it finishes, the file renamed at the end.

:class:`RowWriter` is the study engine's ``writer``. The CSV is written aside through
:class:`~rotorfmu.cosim.files.StreamedFile` (the writer of ``rotorfmu simulate``), so a
signal, lost workers or a disk that fills up keep every finished row, marked partial
(``NAME.partial`` beside the file, holding the reason); the complete file is the
study's table in its own order.
"""

import pandas as pd

from ..cosim.files import StreamedFile


class RowWriter:
    """A study's CSV, row by row as the trials finish, in the study's order at the end.

    Parameters
    ----------
    path : path-like
    option : str
        How the user named the path (for messages), e.g. ``"--out"``.
    transform : callable, optional
        ``transform(frame) -> frame`` applied to the rows before they are written (for
        example one row per trial and filter); default: the rows as they are.
    """

    def __init__(self, path, option="--out", transform=None):
        self.path = path
        self._file = StreamedFile(path, option)
        self._transform = transform or (lambda frame: frame)
        self._rows = {}
        self.columns = []

    @property
    def rows(self):
        """Data rows on the disk so far."""
        return max(0, self._file.lines - 1)

    @property
    def rescued(self):
        """Where the rows went when the output's folder went away (else None)."""
        return self._file.rescued

    def add(self, index, row):
        """Write the finished row ``row`` of trial ``index`` (OutputFailed if the disk refuses it)."""
        self._rows[index] = row
        frame = self._transform(pd.DataFrame([row]))
        grown = [c for c in frame.columns if c not in self.columns]
        if grown and (not self.columns or self._file.aside is not None):
            # the header changes: the file is written again, with every row so far (a device or
            # a pipe, written once, keeps its first header)
            self.columns += grown
            everything = self._transform(pd.DataFrame([self._rows[i] for i in sorted(self._rows)]))
            self._file.rewrite(everything.reindex(columns=self.columns).to_csv(index=False))
        else:
            self._file.write(frame.reindex(columns=self.columns).to_csv(index=False, header=False))

    def finish(self, frame, partial=None):
        """Write ``frame`` (the study's table, in its order) and rename the file into place.

        ``partial``: why the study stopped early (the file is then marked partial).
        Returns the path.
        """
        if self._file.failure is None:
            self._file.rewrite(self._transform(frame).to_csv(index=False))
        return self._file.close(partial)

    def discard(self):
        """Drop the file written aside (the final name is left as it was)."""
        self._file.discard()
