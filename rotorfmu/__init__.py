"""rotorfmu: RotorPy's multirotor models as FMI 2.0 Co-Simulation FMUs.

The equations live in :mod:`rotorfmu.models`, the parameter sets in
:mod:`rotorfmu.vehicles`, the FMU sources in the repository's ``fmus/`` folder.

RotorPy's front end (imported on first use, so ``import rotorfmu`` stays cheap)::

    from rotorfmu import Environment, Multirotor, SE3Control, ExitStatus, results_to_dataframe
"""

__version__ = "0.1.0"

_LAZY = {
    "Environment": ("rotorfmu.environment", "Environment"),
    "ExitStatus": ("rotorfmu.frontend.exits", "ExitStatus"),
    "Multirotor": ("rotorfmu.frontend.multirotor", "Multirotor"),
    "SE3Control": ("rotorfmu.frontend.controller", "SE3Control"),
    "results_to_dataframe": ("rotorfmu.results", "results_to_dataframe"),
}

__all__ = ["__version__", *_LAZY]


def _release_wrapper_states():
    from ._wrapper_state import release_loaded

    release_loaded()


import atexit as _atexit  # noqa: E402

_atexit.register(_release_wrapper_states)  # whoever hosted a bare pythonfmu FMU: see _wrapper_state


def __getattr__(name):
    if name in _LAZY:
        import importlib

        module, attribute = _LAZY[name]
        value = getattr(importlib.import_module(module), attribute)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'rotorfmu' has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + list(_LAZY))
