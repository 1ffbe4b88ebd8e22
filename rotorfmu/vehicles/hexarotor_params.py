"""``rotorpy.vehicles.hexarotor_params``: a re-export of :mod:`rotorfmu.parameters.hexarotor_params`."""

from ..parameters.hexarotor_params import quad_params

__all__ = ["quad_params"]
