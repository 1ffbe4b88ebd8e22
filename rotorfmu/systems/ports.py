"""Port groups, declared once, and the ports of an FMU, read from its own model description.

A port is a variable base name of an FMU (``x`` stands for ``x[1]`` .. ``x[3]``); its
elements, causality, type and unit are read from the built FMU's
``modelDescription.xml`` (which ``rotorfmu.fmu_runtime`` writes from the FMU script's
variable table), never restated here. A :class:`PortGroup` names base names that travel
together: the wiring rules (:mod:`.wiring`) and the recorded variables
(:mod:`.quadrotor`) are written over groups.
"""

from dataclasses import dataclass
from functools import cache
from pathlib import Path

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
# Vectors with one element per rotor slot: a system of n rotors uses elements 1..n.
PER_ROTOR = frozenset(
    {"rotor_speeds", "rotor_speeds_dot", "cmd_motor_speeds", "cmd_motor_thrusts", "motor_speeds_command"}
)


@dataclass(frozen=True)
class Port:
    """One scalar FMU variable: ``name`` (``x[1]``), ``base`` (``x``), causality, FMI type, unit."""

    name: str
    base: str
    causality: str
    type: str
    unit: object


class Ports:
    """The variables of one built FMU, by base name, in the FMU's order.

    Parameters
    ----------
    model_description : fmpy.model_description.ModelDescription
    """

    def __init__(self, model_description):
        from ..cosim.system import variable_unit

        self.model_description = model_description
        self.identifier = model_description.coSimulation.modelIdentifier
        self.variables = {}
        self.by_base = {}
        for v in model_description.modelVariables:
            base = v.name.partition("[")[0]
            port = Port(v.name, base, v.causality, v.type, variable_unit(v))
            self.variables[v.name] = port
            self.by_base.setdefault(base, []).append(port)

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

    return Ports(load_model_description(path)[1])


def ports(script):
    """The :class:`Ports` of the FMU built from ``fmus/<script>_fmu.py``."""
    return _ports_of(str(fmu_path(script)))


def ports_of_fmu(path):
    """The :class:`Ports` of the FMU file ``path`` (any FMU: a native twin, an exported user component)."""
    return _ports_of(str(Path(path).resolve()))
