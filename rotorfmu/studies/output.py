"""Writing a study's files: checked before the study, written aside and renamed."""

import os
from pathlib import Path

from ..errors import UserError


def check_outputs(outputs, inputs=()):
    """Refuse output paths in a missing folder, naming an input, a folder, or the same file twice (UserError).

    Parameters
    ----------
    outputs : list of (path or None, option)
    inputs : list of path
        Files the user gave as input (never overwritten).
    """
    seen = {}
    protected = {Path(p).resolve() for p in inputs}
    for path, option in outputs:
        if not path:
            continue
        full = Path(path).resolve()
        if full in protected:
            raise UserError(f"{option} {path}: is an input of this command; it would be overwritten")
        if full in seen:
            raise UserError(f"{option} {path}: {seen[full]} writes the same file")
        if full.is_dir():
            raise UserError(f"{option} {path}: is a folder")
        if not full.parent.is_dir():
            raise UserError(f"{option} {path}: the folder {full.parent} does not exist")
        if not os.access(full.parent, os.W_OK):
            raise UserError(f"{option} {path}: the folder {full.parent} is not writable")
        seen[full] = option


def write_csv(frame, path):
    """Write ``frame`` as CSV next to ``path`` and rename it into place (never a truncated file)."""
    path = Path(path)
    partial = path.with_name(f".{path.name}.{os.getpid()}.partial")
    try:
        frame.to_csv(partial, index=False)
        partial.replace(path)
    finally:
        if partial.exists():
            partial.unlink()
    return path
