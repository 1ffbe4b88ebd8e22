"""The one guard of the files a command will write, run before anything runs.

A command refuses, in one line naming the option, an output it could not write (a
missing folder, a folder in its place, a name too long, a read-only place, an unknown
figure format), two outputs under one name, and above all an output that names one
of the files it reads (the system, its FMUs, parameter files and archives, resolved
through links; the output's partial marker included): nothing the run reads is ever
overwritten. Every command calls :func:`guard_outputs`.
"""

import shutil
from pathlib import Path

from ..cosim.files import check_output_path, same_file
from ..errors import UserError

CSV_BYTES_PER_VALUE = 20  # a full-precision real and its comma, about


def system_inputs(system):
    """The files a loaded system was read from: the system file, its FMUs and parameter files."""
    files = {"the system file": system.path}
    structure = system.structure
    for info, component in zip(system.components, structure.components):
        files[f"the FMU of component {info.name!r}"] = info.fmu
        for binding in component.bindings:
            if binding.source is not None:
                files[f"a parameter file of component {info.name!r}"] = structure.resolve(binding.source)
    return files


def guard_outputs(outputs, inputs):
    """Check every output before the run: writable place, not an input, no two alike.

    Parameters
    ----------
    outputs : dict
        ``{option: path or None}`` of what will be written, e.g. ``{"--out": "r.csv"}``.
    inputs : dict
        ``{what: path}`` of what the run reads (see :func:`system_inputs`).

    Returns
    -------
    dict
        ``{option: Path or None}``.

    Raises
    ------
    UserError
        Naming the option and the culprit.
    """
    from ..cosim.files import partial_marker

    checked = {}
    for option, path in outputs.items():
        if path is not None and not str(path).strip():
            raise UserError(f"{option} {str(path)!r}: not a file name")
        checked[option] = check_output_path(path, option) if path is not None else None
    refuse_inputs(checked, inputs)
    for option, path in checked.items():
        marker = partial_marker(path) if path is not None else None
        for what, source in inputs.items() if marker is not None else ():
            if same_file(marker, source):
                raise UserError(f"{option} {path}: its partial marker {marker.name} is {what}; choose another name")
    return checked


def refuse_inputs(outputs, inputs):
    """Refuse an output that is an input, or two outputs that are one file.

    Parameters
    ----------
    outputs : dict
        ``{option: path}`` of what will be written, e.g. ``{"--out": "r.csv"}``.
    inputs : dict
        ``{what: path}`` of what was read (see :func:`system_inputs`).
    """
    given = [(option, Path(path)) for option, path in outputs.items() if path is not None]
    for option, path in given:
        for what, source in inputs.items():
            if same_file(path, source):
                raise UserError(f"{option} {path}: is {what}; writing there would destroy it, choose another name")
    for i, (option, path) in enumerate(given):
        for other, other_path in given[i + 1 :]:
            if same_file(path, other_path):
                raise UserError(f"{option} {path} and {other} {other_path} name the same file")


def check_plot_path(path, option="--plot"):
    """Refuse a figure path that cannot be written or whose suffix is no format matplotlib writes."""
    path = check_output_path(path, option)
    from matplotlib.backend_bases import FigureCanvasBase

    formats = FigureCanvasBase.get_supported_filetypes()
    suffix = path.suffix.lower().lstrip(".")
    if suffix not in formats:
        raise UserError(
            f"{option} {path}: unknown figure format {path.suffix or '(no suffix)'!r}; "
            f"use one of {', '.join('.' + f for f in sorted(formats))}"
        )
    return path


def check_disk_space(path, rows, columns, option="--out"):
    """Refuse a CSV of ``rows`` x ``columns`` that clearly cannot fit on the disk holding ``path``."""
    folder = Path(path).parent if str(Path(path).parent) else Path(".")
    need = rows * (columns + 1) * CSV_BYTES_PER_VALUE
    try:
        free = shutil.disk_usage(folder).free
    except OSError:
        return
    if need > free:
        raise UserError(
            f"{option} {path}: {rows} points of {columns} variables make about {_size(need)} of CSV, "
            f"but only {_size(free)} are free there (shorten --stop-time, lengthen --step)"
        )


def _size(n):
    for unit in ("B", "kB", "MB", "GB", "TB"):
        if n < 1000 or unit == "TB":
            return f"{n:.3g} {unit}"
        n /= 1000
    return f"{n:.3g} PB"  # pragma: no cover


def save_figure(draw, path, option="--plot"):
    """``draw(file)`` saves a figure: written aside and renamed to ``path``; a UserError if it cannot be written."""
    import os

    from ..cosim.files import write_aside

    handle, aside, target = write_aside(path, option)
    handle.close()
    try:
        if aside is None:  # a device or a pipe: written in place
            draw(path)
        else:
            draw(aside)  # its name ends in the figure's suffix: the format is the one asked for
            os.replace(aside, target)
    except OSError as error:
        raise UserError(f"{option} {path}: cannot write: {error.strerror or error}") from None
    finally:
        if aside is not None and aside.exists():
            aside.unlink()
    return path
