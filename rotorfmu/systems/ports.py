"""Port groups, declared once, and the ports of an FMU, read from its declaration.

A port is a variable base name of an FMU (``x`` stands for ``x[1]`` .. ``x[3]``); its
elements, causality, type and unit are read from the variable table of the FMU script
(:mod:`rotorfmu.declarations`), the one the built ``modelDescription.xml`` is written
from, so describing a system builds no FMU; any other FMU (a user's, a native twin)
has its ports read from its ``modelDescription.xml``. Never restated here. A
:class:`PortGroup` names base names that travel together: the wiring rules
(:mod:`.wiring`) and the recorded variables (:mod:`.quadrotor`) are written over groups.
"""

from dataclasses import dataclass
from functools import cache
from pathlib import Path

from .. import declarations
from ..models.trajectories import FlatOutput


@dataclass(frozen=True)
class PortGroup:
    """Base names that travel together, e.g. the state ``x, v, q, w``."""

    name: str
    bases: tuple

    def __iter__(self):
        return iter(self.bases)

    def __add__(self, other):
        return PortGroup(f"{self.name} + {other.name}", self.bases + tuple(other.bases))


STATE = PortGroup("state", ("x", "v", "q", "w"))
ACCELERATIONS = PortGroup("accelerations", ("v_dot", "w_dot"))
VEHICLE_OUTPUTS = STATE + ACCELERATIONS
POSITION = PortGroup("position", ("x",))
FLAT_OUTPUTS = PortGroup("flat outputs", FlatOutput._fields)  # the equations' own: x .. x_ddddot, yaw .. yaw_ddot
ROTOR_SPEEDS = PortGroup("rotor speeds", ("rotor_speeds", "rotor_speeds_dot"))
MOTOR_COMMAND = PortGroup("motor command", ("cmd_motor_speeds",))
COMMANDS = PortGroup(
    "commands",
    ("cmd_motor_speeds", "cmd_motor_thrusts", "cmd_thrust", "cmd_moment", "cmd_q", "cmd_w", "cmd_v", "cmd_acc"),
)
WIND = PortGroup("wind", ("wind",))
# Vectors with one element per rotor slot (declared with the FMUs): a system of n rotors uses elements 1..n.
PER_ROTOR = declarations.PER_ROTOR


BASE_UNITS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


@dataclass(frozen=True)
class Port:
    """One scalar FMU variable: ``name`` (``x[1]``), ``base`` (``x``), causality, FMI type, unit."""

    name: str
    base: str
    causality: str
    type: str
    unit: object


def _exponents(base_unit):
    return {} if base_unit is None else {k: getattr(base_unit, k) for k in BASE_UNITS if getattr(base_unit, k)}


class Ports:
    """The variables of one FMU, by base name, in the FMU's order.

    Made by :func:`ports` (an FMU script's declaration) or :func:`ports_of_fmu` (a
    built FMU's model description).

    Parameters
    ----------
    identifier : str
        The model identifier.
    variables : iterable of Port
        In value-reference order.
    units : dict
        ``{unit name: {SI base unit: exponent}}`` of the units the variables use.
    """

    def __init__(self, identifier, variables, units):
        self.identifier = identifier
        self.units = dict(units)
        self.variables = {}
        self.by_base = {}
        for port in variables:
            self.variables[port.name] = port
            self.by_base.setdefault(port.base, []).append(port)

    @classmethod
    def from_table(cls, identifier, table):
        """The ports of an FMU script's :class:`rotorfmu.fmu_runtime.Table`."""
        from ..fmu_runtime.units import base_units

        variables = [Port(v.name, v.base, v.causality, v.type, v.unit) for v in table.variables]
        units = {v.unit: base_units(v.unit, v.name) for v in table.variables if v.unit is not None}
        return cls(identifier, variables, units)

    @classmethod
    def from_model_description(cls, model_description):
        """The ports of a parsed ``modelDescription.xml`` (:mod:`fmpy.model_description`)."""
        from ..cosim.system import variable_unit

        variables = [
            Port(v.name, v.name.partition("[")[0], v.causality, v.type, variable_unit(v))
            for v in model_description.modelVariables
        ]
        units = {
            u.name: {}
            if u.baseUnit is None
            else {k: getattr(u.baseUnit, k) for k in BASE_UNITS if getattr(u.baseUnit, k)}
            for u in model_description.unitDefinitions
        }
        return cls(model_description.coSimulation.modelIdentifier, variables, units)

    def elements(self, base, num_rotors=None):
        """The element names of ``base`` (one name for a scalar); per-rotor vectors cut to ``num_rotors``.

        Raises
        ------
        KeyError
            If the FMU has no variable ``base``.
        """
        if base not in self.by_base:
            raise KeyError(f"FMU {self.identifier} has no variable {base!r}")
        names = [p.name for p in self.by_base[base]]
        return names[:num_rotors] if num_rotors is not None and base in PER_ROTOR else names

    def has(self, base, causality=None):
        """True if the FMU has ``base`` (with ``causality``, if given)."""
        ports = self.by_base.get(base)
        return bool(ports) and (causality is None or ports[0].causality == causality)

    def bases(self, causality):
        """The base names of the given causality, in the FMU's order."""
        return [b for b, ports in self.by_base.items() if ports[0].causality == causality]


_FMUS = {}


def fmu_path(script):
    """The built FMU of ``fmus/<script>_fmu.py``, built if missing or out of date (once per process)."""
    from .. import build

    if script not in _FMUS:
        _FMUS[script] = Path(build.build_fmu(script))
    return _FMUS[script]


@cache
def _ports_of(path):
    from ..cosim.fmu import load_model_description

    return Ports.from_model_description(load_model_description(path)[1])


@cache
def ports(script):
    """The :class:`Ports` of the FMU that ``fmus/<script>_fmu.py`` declares (no FMU is built)."""
    declared = declarations.fmu_class(script)
    return Ports.from_table(declared.__name__, declared.table())


def ports_of_fmu(path):
    """The :class:`Ports` of the FMU file ``path`` (any FMU: a native twin, an exported user component)."""
    return _ports_of(str(Path(path).resolve()))
