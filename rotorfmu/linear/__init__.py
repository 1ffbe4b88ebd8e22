"""Trim, linearisation and control analysis of the multirotor equations.

The equations are those of :mod:`rotorfmu.models`, evaluated on casadi symbols (see
:mod:`.symbolic`); the analyses are thin, tested layers over python-control. See this
folder's README.md for the state, the equations and a walk-through.
"""

from . import analysis
from .controller import LinearStateFeedback
from .linearize import allocation_matrix, jacobians, linearize, wind_input_matrix
from .operating_point import OperatingPoint
from .se3_closed_loop import se3_closed_loop
from .trim import TrimError, trim

__all__ = [
    "LinearStateFeedback",
    "OperatingPoint",
    "TrimError",
    "allocation_matrix",
    "analysis",
    "jacobians",
    "linearize",
    "se3_closed_loop",
    "trim",
    "wind_input_matrix",
]
