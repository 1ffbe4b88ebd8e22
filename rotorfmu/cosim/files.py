"""Writing output files safely: checked before a run, written aside, renamed into place.

An output is never written under its final name until it is complete, so a name the
user sees is either the old file or the whole new one; and an output that is an
input of the same command is refused (:func:`same_file`).
"""

import os
import stat
import tempfile
from pathlib import Path

from ..errors import SimulationError, UserError


def same_file(a, b):
    """Whether paths ``a`` and ``b`` name one file (the same path, a link to it, a hard link)."""
    a, b = Path(a), Path(b)
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
        return os.path.abspath(a) == os.path.abspath(b) or a.resolve() == b.resolve()
    except OSError:
        return False


def check_output_path(path, option):
    """Refuse an output path that cannot be written, before anything runs; return it as a Path.

    The folder must exist and the name fit; a folder under that name is refused. The
    real test of writability is :class:`CsvWriter` creating its file aside at once.
    """
    path = Path(path)
    folder = path.parent
    if path.name in ("", ".", ".."):
        raise UserError(f"{option} {path}: not a file name")
    try:
        if not folder.is_dir():
            raise UserError(f"{option} {path}: folder {folder} does not exist")
        try:
            limit = os.pathconf(folder, "PC_NAME_MAX")
        except (OSError, ValueError):
            limit = 255
        if len(os.fsencode(path.name)) > limit:
            raise UserError(f"{option} {path.name[:40]}...: file name longer than {limit} bytes")
        if path.is_dir():
            raise UserError(f"{option} {path}: is a folder")
    except OSError as error:
        raise UserError(f"{option} {path}: {error.strerror or error}") from None
    return path


def write_aside(path, option):
    """Open a new file beside ``path`` (same folder, hidden name); return (file, its path, final path).

    A ``path`` that exists and is no regular file (a device such as ``/dev/stdout``, a
    pipe) is opened itself, and the path returned is None: there is nothing to rename,
    and a device must never be replaced by a file. A symbolic link is written through
    (the final path is its target).
    Raises a UserError naming ``option`` if the folder cannot be written.
    """
    path = check_output_path(path, option)
    try:
        mode = path.stat().st_mode
    except OSError:
        mode = None
    if mode is not None and not stat.S_ISREG(mode):
        try:
            return open(path, "w", newline=""), None, path
        except OSError as error:
            raise UserError(f"{option} {path}: cannot write: {error.strerror or error}") from None
    path = path.resolve() if path.is_symlink() else path
    folder = path.parent
    try:
        fd, aside = tempfile.mkstemp(prefix=".rotorfmu-", suffix=".part" + path.suffix, dir=folder)
    except OSError as error:
        raise UserError(f"{option} {path}: cannot write in {folder}: {error.strerror or error}") from None
    try:
        os.fchmod(fd, 0o666 & ~_umask())  # as open() would have made it, not mkstemp's 0600
    except OSError:
        pass
    return os.fdopen(fd, "w", newline=""), Path(aside), path


def _umask():
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


PARTIAL_SUFFIX = ".partial"  # the marker beside a file that holds the rows of a run that stopped early
MARK_BYTES = 1024  # room reserved for the marker's one line, so that a full disk can still take it


def partial_marker(path):
    """The marker file of ``path``: ``NAME.partial`` beside it (its target's, for a link).

    It exists only while ``path`` holds a partial result; its one line says why.
    """
    path = Path(path)
    path = path.resolve() if path.is_symlink() else path
    return path.with_name(path.name + PARTIAL_SUFFIX)


def read_partial(path):
    """The reason written in ``path``'s marker, or None if ``path`` is complete."""
    try:
        return partial_marker(path).read_text().strip() or "partial"
    except OSError:
        return None


class OutputFailed(SimulationError):
    """A run stopped because its output could not be written (a full disk, a size limit).

    What was written up to there is kept, whole lines only, and marked partial.
    """


class StreamedFile:
    """A text file written aside in whole lines, renamed into place by :meth:`close`.

    Each :meth:`write` goes to the disk at once (nothing is held back); if one fails
    (a full disk, ``RLIMIT_FSIZE``, an I/O error) the file is cut back to its last whole
    line, what it holds so far is kept and :class:`OutputFailed` is raised. :meth:`close` renames it into place,
    with its marker (:func:`partial_marker`) when the run stopped early; room for the
    marker is reserved when the file is opened, so a full disk can still take it. A
    device or a pipe (``/dev/stdout``) is written in place, without a marker.

    Parameters
    ----------
    path : path-like
    option : str
        How the user named the path (for messages), e.g. ``"--out"``.
    """

    def __init__(self, path, option="output"):
        self.path = Path(path)
        self.option = option
        self.lines = 0  # whole lines on the disk
        self.failure = None  # why a write failed
        self.rescued = None  # where the rows went when the output's folder went away
        self._mark = self._fd = None
        handle, self.aside, self._target = write_aside(self.path, option)
        self._fd = os.dup(handle.fileno())
        handle.close()
        self._size = 0
        if self.aside is not None:
            try:
                fd, mark = tempfile.mkstemp(prefix=".rotorfmu-", suffix=".part" + PARTIAL_SUFFIX, dir=self.aside.parent)
                self._mark = Path(mark)
                try:
                    os.fchmod(fd, 0o666 & ~_umask())
                except OSError:
                    pass
                with os.fdopen(fd, "w") as f:
                    f.write(" " * MARK_BYTES)
            except OSError as error:
                self.discard()
                raise UserError(f"{option} {self.path}: cannot write: {error.strerror or error}") from None

    def write(self, text):
        """Append ``text`` (whole lines, each ending in a newline); :class:`OutputFailed` if the disk refuses it."""
        if self.failure is not None:
            raise OutputFailed(self.failure)
        data, done = text.encode(), 0
        try:
            while done < len(data):
                done += os.write(self._fd, data[done:] if done else data)
        except BrokenPipeError:
            self.discard()
            raise
        except OSError as error:
            whole = data.rfind(b"\n", 0, done) + 1  # the lines that made it whole; the rest is cut off
            self._size += whole
            self.lines += data.count(b"\n", 0, whole)
            try:
                if self.aside is not None:
                    os.ftruncate(self._fd, self._size)
            except OSError:
                pass
            self.failure = f"{self.option} {self.path}: cannot write: {error.strerror or error}"
            raise OutputFailed(self.failure) from None
        self._size += done
        self.lines += data.count(b"\n")

    def rewrite(self, text):
        """Replace the whole content by ``text`` (whole lines); a device or pipe takes it only when still empty."""
        if self.aside is None:
            if not self.lines:
                self.write(text)
            return
        os.lseek(self._fd, 0, os.SEEK_SET)
        self._size, self.lines = 0, 0
        self.write(text)
        try:
            os.ftruncate(self._fd, self._size)
        except OSError:
            pass

    def close(self, partial=None):
        """Finish the file and rename it to :attr:`path`, marked partial (``partial``: why) if given.

        A write that failed before marks it partial with its own reason. Returns the path.
        """
        if self.failure is not None and self.failure not in str(partial or ""):
            partial = self.failure if not partial else f"{partial}; {self.failure}"
        if self.aside is None:
            self._close_fd()
            return self.path
        marker = partial_marker(self._target)
        try:
            if partial:
                line = (" ".join(str(partial).split())[: MARK_BYTES - 1] + "\n").encode()
                with open(self._mark, "r+b") as f:
                    f.write(line)
                    f.truncate(len(line))
                os.replace(self._mark, marker)
                self._mark = None
            elif marker.exists() and not marker.is_dir():
                os.unlink(marker)  # a complete file now: the marker of an earlier run is stale
            os.replace(self.aside, self._target)
            self.aside = None
        except OSError as error:
            why = f"{self.option} {self.path}: cannot write: {error.strerror or error}"
            rescued = self._rescue(partial or why) if self.lines > 1 else None
            self.discard()
            if rescued is None:
                raise UserError(why) from None
            self.rescued = rescued
            raise OutputFailed(f"{why}; the rows are kept in {rescued} (marked partial)") from None
        finally:
            self._drop_mark()
        self._close_fd()
        return self.path

    def _rescue(self, why):
        """The rows written so far, copied out of the open file into the current (or the temporary)
        folder when the output's own folder went away; the copy's path, or None."""
        try:
            os.lseek(self._fd, 0, os.SEEK_SET)
            data = os.read(self._fd, self._size)
        except (OSError, TypeError):
            return None
        for folder in (Path.cwd, lambda: Path(tempfile.gettempdir())):
            try:
                fd, path = tempfile.mkstemp(
                    prefix=f"{self._target.stem}-rescued-", suffix=self._target.suffix, dir=folder()
                )
                with os.fdopen(fd, "wb") as f:
                    f.write(data)
                partial_marker(path).write_text(" ".join(str(why).split()) + "\n")
                return Path(path)
            except OSError:
                continue
        return None

    def _close_fd(self):
        if self._fd is not None:
            try:
                os.close(self._fd)
            except OSError:
                pass
            self._fd = None

    def discard(self):
        """Drop the file written aside (the final name is left as it was)."""
        self._close_fd()
        if self.aside is not None:
            try:
                os.unlink(self.aside)
            except OSError:
                pass
        self._drop_mark()

    def _drop_mark(self):
        if self._mark is not None:
            try:
                os.unlink(self._mark)
            except OSError:
                pass
            self._mark = None
