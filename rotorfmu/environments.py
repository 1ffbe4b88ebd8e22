"""``rotorpy.environments``: the simulation front end, :class:`rotorfmu.Environment`."""

from .environment import Environment

__all__ = ["Environment"]
