"""Moved to :mod:`rotorfmu.parameters.ssv`; this path re-exports it for existing imports."""

from ..parameters.ssv import *  # noqa: F403
