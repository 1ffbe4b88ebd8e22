"""Vehicle parameter sets as RotorPy ``quad_params`` dicts.

``crazyflie``, ``crazyflie_brushless`` and ``hummingbird`` carry RotorPy 3.0.0's keys
and values; ``hexarotor`` is rotorfmu's own (see :mod:`.hexarotor_params` for how each
number was derived). Use them where RotorPy takes ``quad_params``::

    from rotorfmu.vehicles import crazyflie
    crazyflie["mass"]          # 0.03 kg

:func:`get` returns a fresh, checked copy by name; :data:`VEHICLES` lists the names.
Below the SSP systems and the front ends (which read them); RotorPy's import paths for
them, ``rotorfmu.vehicles`` and ``rotorfmu.vehicles.<name>_params``, re-export them.
"""

import copy

from ..errors import UserError
from ..models import checks
from .aerosonde_params import aircraft_params as aerosonde
from .crazyflie_brushless_params import quad_params as crazyflie_brushless
from .crazyflie_params import quad_params as crazyflie
from .hexarotor_params import quad_params as hexarotor
from .hummingbird_params import quad_params as hummingbird

VEHICLES = {
    "crazyflie": crazyflie,
    "crazyflie_brushless": crazyflie_brushless,
    "hummingbird": hummingbird,
    "hexarotor": hexarotor,
}

AIRCRAFT = {
    "aerosonde": aerosonde,
}
"""Fixed-wing parameter sets (the keys of :data:`rotorfmu.models.fixed_wing.PARAMETERS` and the input limits)."""


def get(name):
    """A deep copy of the parameter set called ``name``.

    Raises
    ------
    UserError
        If there is no such vehicle.
    """
    try:
        params = VEHICLES[name]
    except KeyError:
        raise UserError(f"unknown vehicle {name!r}; known vehicles: {', '.join(VEHICLES)}") from None
    return copy.deepcopy(params)


def get_aircraft(name):
    """A copy of the fixed-wing parameter set called ``name`` (see :data:`AIRCRAFT`).

    Raises
    ------
    UserError
        If there is no such aircraft.
    """
    try:
        return dict(AIRCRAFT[name])
    except KeyError:
        raise UserError(f"unknown aircraft {name!r}; known aircraft: {', '.join(AIRCRAFT)}") from None


def validate(quad_params):
    """Check a ``quad_params`` dict against physical bounds.

    Raises
    ------
    UserError
        Naming the first parameter out of bounds, its value and the bound.
    """
    try:
        checks.multirotor(quad_params)
    except checks.ParameterError as error:
        raise UserError(str(error)) from None


__all__ = [
    "AIRCRAFT",
    "VEHICLES",
    "aerosonde",
    "get_aircraft",
    "crazyflie",
    "crazyflie_brushless",
    "hexarotor",
    "hummingbird",
    "get",
    "validate",
]
