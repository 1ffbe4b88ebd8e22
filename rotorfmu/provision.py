"""rotorfmu's FMU resolvers: the FMUs a system names, built on demand by rotorfmu's builders.

The SSP engine (:mod:`rotorfmu.cosim`) is generic: :func:`rotorfmu.cosim.load_system`
takes a ``resolve_fmu(path) -> path`` and calls it for each component's FMU before it is
read. The resolvers here know rotorfmu's two builders, the pythonfmu FMUs of
:mod:`rotorfmu.build` and the native ones of :mod:`rotorfmu.native`, and sit above both
and above the engine (this module was ``rotorfmu.cosim.provision`` and
``rotorfmu.native.provision``).
"""

from pathlib import Path

from . import build as python_build
from .paths import shipped_fmu_dir


def _native():
    from .native import build  # casadi: about a second to import, so only when a native FMU is asked for

    return build


def build_on_demand(path):
    """Return ``path``, first building it if it is one of rotorfmu's FMUs.

    An FMU is ours when ``rotorfmu.build.fmu_path(<file stem>)`` is ``path``, or when
    ``path`` is in the folder the shipped systems name (:func:`rotorfmu.paths.shipped_fmu_dir`,
    ``../fmus/build`` next to ``ssp/``, which in an installed package stands for
    rotorfmu's FMU folder); it is then (re)built if missing or out of date with its
    sources. A native FMU of ours (``<build folder>/native/<Id>.fmu``) is built by
    :mod:`rotorfmu.native`. Any other path is returned unchanged, existing or not.
    """
    path = Path(path)
    try:
        ours = (
            python_build.fmu_path(path.stem).resolve() == path.resolve()
            or path.resolve().parent == shipped_fmu_dir().resolve()
        )
    except Exception:
        return path
    if ours:
        return python_build.build_fmu(path.stem)
    if path.parent.name == "native" and _native().is_native_path(path):
        return _native().build_native_fmu(path.stem)
    return path


def build_native_on_demand(path):
    """``path`` itself, built first if it is one of our native FMUs (:func:`rotorfmu.native.build.is_native_path`)."""
    native = _native()
    if native.is_native_path(path):
        return native.build_native_fmu(Path(path).stem)
    return build_on_demand(path)


def resolve_native(path):
    """The native twin of one of our pythonfmu FMUs (built on demand); any other FMU as it is.

    Passed as ``resolve_fmu`` to :func:`rotorfmu.cosim.load_system`, it runs a system
    written for the pythonfmu FMUs (``ssp/quadrotor.ssd``) on the native ones, where
    a native twin exists; the others stay pythonfmu FMUs.
    """
    path, native = Path(path), _native()
    if path.stem in native.MODELS:
        try:
            ours = python_build.fmu_path(path.stem).resolve() == path.resolve()
        except Exception:
            ours = False
        if ours:
            return native.build_native_fmu(path.stem)
    return build_native_on_demand(path)
