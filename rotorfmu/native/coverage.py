"""Which parameter values the native FMUs model, and the FMUs a front-end system runs on.

A native FMU refuses at exitInitializationMode what it does not model (see
``rotorfmu/native/README.md``); :func:`unsupported` says so before a run, so that
:func:`native_fmus` can run that component on its pythonfmu twin instead, with a warning.
"""

import warnings

from .. import build as python_build
from . import build

# identifier -> [(parameter, values the native FMU models, what it lacks)]; the native
# Trajectory models every kind and yaw mode since its minimum snap is prepared in C
_LIMITS = {}


def unsupported(identifier, values):
    """Why the native ``identifier`` cannot run with parameters ``values`` (name -> value), or None."""
    if identifier not in build.MODELS:
        return "no native twin"
    for name, allowed, lacking in _LIMITS.get(identifier, ()):
        if name in values and values[name] not in allowed:
            return f"{name} = {values[name]!r}: the native {identifier} has no {lacking}"
    return None


_BUILT = {}
_IDENTIFIERS = {}


def _built(identifier):
    """The native FMU, built on demand once per process (as the front end's systems are cached)."""
    if identifier not in _BUILT:
        _BUILT[identifier] = build.build_native_fmu(identifier)
    return _BUILT[identifier]


def native_fmus(scripts, values, warn=True):
    """``{component: native FMU path}`` for the components whose native twin models their parameters.

    Parameters
    ----------
    scripts : dict
        ``{component: FMU script name}`` (``Layout.scripts()``).
    values : dict
        ``{component: {parameter: value}}`` the run sets.
    warn : bool
        Warn, naming the component and the reason, for each one left on its pythonfmu FMU.

    Returns
    -------
    dict
        The native FMUs, built on demand (checked once per process).
    """
    chosen = {}
    for component, script in scripts.items():
        if script not in _IDENTIFIERS:
            _IDENTIFIERS[script] = python_build.model_identifier(script)
        identifier = _IDENTIFIERS[script]
        reason = unsupported(identifier, values.get(component, {}))
        if reason is None:
            chosen[component] = _built(identifier)
        elif warn:
            warnings.warn(f"fmus='native': component {component!r} runs its pythonfmu FMU ({reason})", stacklevel=3)
    return chosen
