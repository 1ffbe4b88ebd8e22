"""What a run of a loaded system records by default: every output, less the rotor slots nobody uses.

rotorfmu's FMUs that take rotors have room for eight (``MAX_ROTORS``) and an Integer
parameter ``num_rotors`` saying how many are used; their per-rotor outputs
(:data:`rotorfmu.declarations.PER_ROTOR`: ``rotor_speeds``, ``cmd_motor_speeds``, ...)
hold zeros in the unused slots. A quadrotor's results carry its four rotors, not
eight columns of zeros for rotors 5 to 8. A component without ``num_rotors`` records
every output, so any other system records what it did before.
"""

from ..declarations import ROTOR_COUNT, unused_rotor_slot
from .fmu import DTYPE


def num_rotors(info, parameters=None):
    """The rotor count a component runs with, or ``None`` if it has no ``num_rotors`` parameter.

    Parameters
    ----------
    info : rotorfmu.cosim.system.ComponentInfo
        A component of a loaded system (its parameter bindings applied, last one wins).
    parameters : dict, optional
        ``{"component.variable": value}`` set on top, as ``rotorfmu simulate --set`` does.

    Returns
    -------
    int or None
    """
    variable = info.variables.get(ROTOR_COUNT)
    if variable is None:
        return None
    value = (parameters or {}).get(f"{info.name}.{ROTOR_COUNT}")
    if value is None:
        bound = [v for var, v, _ in info.values if var.name == ROTOR_COUNT]
        value = bound[-1] if bound else variable.start
    try:
        return int(value)
    except (TypeError, ValueError):
        return None  # the master refuses the value itself, naming it


def recorded_outputs(system, parameters=None):
    """``component.variable`` of every recordable output, less the per-rotor slots a component does not use.

    Parameters
    ----------
    system : rotorfmu.cosim.system.System
    parameters : dict, optional
        As for :func:`num_rotors`.

    Returns
    -------
    list of str
        In the components' order and each FMU's variable order, as :class:`~rotorfmu.cosim.master.Master`
        records every output by default.
    """
    names = []
    for info in system.components:
        n = num_rotors(info, parameters)
        for v in info.model_description.modelVariables:
            if v.causality == "output" and v.type in DTYPE and not unused_rotor_slot(v.name, n):
                names.append(f"{info.name}.{v.name}")
    return names
