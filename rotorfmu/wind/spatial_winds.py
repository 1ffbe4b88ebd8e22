"""``rotorpy.wind.spatial_winds``: RotorPy's wind tunnel, :class:`rotorfmu.wind.WindTunnel`."""

from . import WindTunnel

__all__ = ["WindTunnel"]
