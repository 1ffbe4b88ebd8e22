"""Trim, linearisation and autopilot design of a fixed-wing aircraft (Beard & McLain, chapters 5-6).

The equations are :mod:`rotorfmu.models.fixed_wing`, evaluated on casadi symbols:

* :func:`trim` — straight and level flight, climbs (``gamma``) and constant turns
  (``radius``) at an airspeed, solved exactly (casadi Newton);
* :func:`linearize` — the 12-state model of the book's Euler state, and its
  :func:`longitudinal` and :func:`lateral` parts (the book's A_lon, B_lon, A_lat, B_lat);
* :func:`transfer_coefficients` — the book's a_phi1 ... a_V3 of chapter 5;
* :func:`modes` — short period, phugoid, roll, spiral and dutch roll;
* :func:`design_autopilot` — the chapter-6 successive-loop-closure gains, and
  :func:`closed_loop` — the linearised aircraft under that autopilot.
"""

from .closed_loop import closed_loop
from .design import AutopilotGains, design_autopilot
from .linearize import INPUTS, STATES, lateral, linearize, longitudinal
from .modes import AircraftMode, modes
from .transfer import transfer_coefficients
from .trim import AircraftOperatingPoint, AircraftTrimError, aircraft, minimum_radius, stall_speed, trim

__all__ = [
    "INPUTS",
    "STATES",
    "AircraftMode",
    "AircraftOperatingPoint",
    "AircraftTrimError",
    "AutopilotGains",
    "aircraft",
    "closed_loop",
    "design_autopilot",
    "lateral",
    "linearize",
    "longitudinal",
    "minimum_radius",
    "modes",
    "stall_speed",
    "transfer_coefficients",
    "trim",
]
