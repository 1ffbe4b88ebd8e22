"""Moved to :mod:`rotorfmu.parameters.fmu_parameters`; this path re-exports it for existing imports."""

from ..parameters.fmu_parameters import *  # noqa: F403
