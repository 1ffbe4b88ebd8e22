"""Where the SSP systems that ship with rotorfmu are.

The systems live in the repository's top-level ``ssp/`` folder. The package reaches them
as ``rotorfmu/ssp``: in a checkout (and an editable install) a symbolic link to
``../ssp``, in a wheel or an sdist a copy shipped as package data. The systems name
their FMUs as ``../fmus/build/<Id>.fmu``, the repository's build folder;
:func:`rotorfmu.provision.build_on_demand` reads that folder as rotorfmu's FMU
folder (:func:`rotorfmu.build.default_out_dir`) wherever the package is installed.
"""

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
