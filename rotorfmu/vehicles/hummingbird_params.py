"""``rotorpy.vehicles.hummingbird_params``: a re-export of :mod:`rotorfmu.parameters.hummingbird_params`."""

from ..parameters.hummingbird_params import quad_params

__all__ = ["quad_params"]
