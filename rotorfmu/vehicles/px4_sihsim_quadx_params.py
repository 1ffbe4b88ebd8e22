"""``rotorpy.vehicles.px4_sihsim_quadx_params``: a re-export of :mod:`rotorfmu.parameters.px4_sihsim_quadx_params`."""

from ..parameters.px4_sihsim_quadx_params import quad_params

__all__ = ["quad_params"]
