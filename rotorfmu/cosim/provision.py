"""Finding the FMUs a system names, building rotorfmu's own on demand."""

from pathlib import Path


def build_on_demand(path):
    """Return ``path``, first building it with :mod:`rotorfmu.build` if it is one of ours.

    An FMU is ours when ``rotorfmu.build.fmu_path(<file stem>)`` is ``path``, or when
    ``path`` is in the folder the shipped systems name (:func:`rotorfmu.paths.shipped_fmu_dir`,
    ``../fmus/build`` next to ``ssp/``, which in an installed package stands for
    rotorfmu's FMU folder); it is then (re)built if missing or out of date with its
    sources. Any other path is returned unchanged, existing or not.
    """
    path = Path(path)
    try:
        from .. import build
        from ..paths import shipped_fmu_dir
    except ImportError:  # pragma: no cover - build is part of the package
        return path
    try:
        ours = (
            build.fmu_path(path.stem).resolve() == path.resolve()
            or path.resolve().parent == shipped_fmu_dir().resolve()
        )
    except Exception:
        return path
    if ours:
        return build.build_fmu(path.stem)
    if path.parent.name == "native":  # rotorfmu.native's FMUs live in <build folder>/native/
        from ..native import build as native

        if native.is_native_path(path):
            return native.build_native_fmu(path.stem)
    return path
