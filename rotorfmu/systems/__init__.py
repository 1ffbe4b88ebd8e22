"""The system-description layer: the quadrotor's components and how they connect, in one place.

Above :mod:`rotorfmu.cosim` (a generic SSP engine) and below the front ends
(:class:`rotorfmu.Environment`, the CLI, the analyses). Ports are read from the built
FMUs (:mod:`.ports`), port groups are declared once (:mod:`.ports`), the wiring is one
set of rules over them (:mod:`.wiring`, :data:`.quadrotor.RULES`), and every generated
system — what ``Environment.run`` runs, the repository's ``ssp/`` files
(:mod:`.repository`, ``python -m rotorfmu.systems``) — comes from those rules. A
front-end object yields a :class:`~.components.ComponentDescription`; a sensor also
declares its :class:`~.components.Sensor` place. See ``docs/architecture.md``.
"""

from .components import ComponentDescription, Sensor
from .ports import PortGroup
from .wiring import Rule

__all__ = ["ComponentDescription", "PortGroup", "Rule", "Sensor"]
