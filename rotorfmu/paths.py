"""Where the SSP systems that ship with rotorfmu are, and the one cache root.

The systems live in the repository's top-level ``ssp/`` folder. The package reaches them
as ``rotorfmu/ssp``: in a checkout (and an editable install) a symbolic link to
``../ssp``, in a wheel or an sdist a copy shipped as package data. The systems name
their FMUs as ``../fmus/build/<Id>.fmu``, the repository's build folder;
:func:`rotorfmu.provision.build_on_demand` reads that folder as rotorfmu's FMU
folder (:func:`rotorfmu.build.default_out_dir`) wherever the package is installed.

Everything rotorfmu caches lives under :func:`cache_root` (``$ROTORFMU_CACHE``, else
``$XDG_CACHE_HOME/rotorfmu``, else ``~/.cache/rotorfmu``): ``build/`` the FMUs an
installed rotorfmu builds, ``fmu/`` and ``ssp/`` extracted FMUs and archives
(``rotorfmu cache``), ``sweep/`` the master's compiled C sweep, ``environment/`` and
``learning/`` the systems the front ends write. An environment variable set to the
empty string counts as unset (:func:`environment_path`), so ``ROTORFMU_CACHE=`` never
means the current folder.
"""

import os
from pathlib import Path

_PACKAGED = Path(__file__).resolve().parent / "ssp"
DEFAULT_SYSTEM_NAME = "quadrotor.ssd"


def systems_dir():
    """The folder of the shipped systems (``ssp/`` of the repository).

    Returns
    -------
    pathlib.Path
        An absolute path with symbolic links resolved: ``<checkout>/ssp`` in a checkout,
        ``<site-packages>/rotorfmu/ssp`` in a non-editable install.
    """
    return _PACKAGED.resolve()


def shipped_fmu_dir():
    """The FMU folder the shipped systems name (``../fmus/build`` relative to them).

    Returns
    -------
    pathlib.Path
    """
    return systems_dir().parent / "fmus" / "build"


def default_system():
    """The default system of ``rotorfmu simulate``: the paper's benchmark flight.

    Returns
    -------
    pathlib.Path
        ``quadrotor.ssd`` in :func:`systems_dir`.
    """
    return systems_dir() / DEFAULT_SYSTEM_NAME


def environment_path(name):
    """The path an environment variable names, or ``None`` if it is unset or empty.

    Parameters
    ----------
    name : str
        E.g. ``"ROTORFMU_CACHE"``.

    Returns
    -------
    pathlib.Path or None
        Empty (or blank) is unset: ``ROTORFMU_CACHE=`` does not mean the current folder.
    """
    value = os.environ.get(name, "")
    return Path(value) if value.strip() else None


def cache_root():
    """The folder under which rotorfmu caches everything (see the module docstring).

    Returns
    -------
    pathlib.Path
        ``$ROTORFMU_CACHE``; else ``$XDG_CACHE_HOME/rotorfmu`` if that is an absolute
        path (the XDG rule: a relative one is ignored); else ``~/.cache/rotorfmu``.
    """
    root = environment_path("ROTORFMU_CACHE")
    if root is not None:
        return root
    xdg = environment_path("XDG_CACHE_HOME")
    return (xdg if xdg is not None and xdg.is_absolute() else Path.home() / ".cache") / "rotorfmu"
