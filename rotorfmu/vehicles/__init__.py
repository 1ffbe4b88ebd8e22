"""``rotorpy.vehicles``: RotorPy's vehicle modules, as re-exports.

The parameter sets live in :mod:`rotorfmu.parameters` (low in the layers: the systems
and the FMU parameters read them), RotorPy's ``Multirotor`` in
:mod:`rotorfmu.frontend.multirotor`; this package keeps RotorPy's import paths
(``rotorfmu.vehicles.crazyflie_params``, ``rotorfmu.vehicles.multirotor``, ...) and is
imported by nothing in rotorfmu::

    from rotorfmu.vehicles import crazyflie
    crazyflie["mass"]          # 0.03 kg

:func:`get` returns a fresh, checked copy by name; :data:`VEHICLES` lists the names.
"""

from ..parameters import (
    AIRCRAFT,
    VEHICLES,
    aerosonde,
    crazyflie,
    crazyflie_brushless,
    get,
    hexarotor,
    hummingbird,
    validate,
)

__all__ = [
    "AIRCRAFT",
    "VEHICLES",
    "aerosonde",
    "crazyflie",
    "crazyflie_brushless",
    "hexarotor",
    "hummingbird",
    "get",
    "validate",
]
