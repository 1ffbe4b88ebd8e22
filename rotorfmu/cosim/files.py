"""Writing output files safely: checked before a run, written aside, renamed into place.

An output is never written under its final name until it is complete, so a name the
user sees is either the old file or the whole new one; and an output that is an
input of the same command is refused (:func:`same_file`).
"""

import os
import stat
import tempfile
from pathlib import Path

from ..errors import UserError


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
