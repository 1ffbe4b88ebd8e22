"""Resolving a system's FMUs to native ones, built on demand.

Above the SSP engine (:mod:`rotorfmu.cosim`) and the native FMU builder
(:mod:`rotorfmu.native`), which it joins; it was ``rotorfmu.native.provision``.
"""

from pathlib import Path

from . import build as python_build
from .cosim.provision import build_on_demand
from .native import build
from .native.build import is_native_path


def build_native_on_demand(path):
    """``path`` itself, built first if it is one of our native FMUs (see :func:`is_native_path`)."""
    if is_native_path(path):
        return build.build_native_fmu(Path(path).stem)
    return build_on_demand(path)


def resolve_native(path):
    """The native twin of one of our pythonfmu FMUs (built on demand); any other FMU as it is.

    Passed as ``resolve_fmu`` to :func:`rotorfmu.cosim.load_system`, it runs a system
    written for the pythonfmu FMUs (``ssp/quadrotor.ssd``) on the native ones, where
    a native twin exists; the others stay pythonfmu FMUs.
    """
    path = Path(path)
    if path.stem in build.MODELS:
        try:
            ours = python_build.fmu_path(path.stem).resolve() == path.resolve()
        except Exception:
            ours = False
        if ours:
            return build.build_native_fmu(path.stem)
    return build_native_on_demand(path)
