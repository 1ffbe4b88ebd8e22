"""Component descriptions and connections -> an SSP :class:`~rotorfmu.cosim.ssd.SystemStructure`.

Each component gets the connectors it uses (its connections and the recorded
variables), with causality, type and unit read from its FMU's declaration
(:func:`rotorfmu.systems.ports.ports`); the system's unit definitions are those of the
connectors, read from the declarations too.
"""

from ..cosim.ssd import Component, Connection, Connector, DefaultExperiment, ParameterBinding, SystemStructure
from ..cosim.ssv import ParameterSet
from .ports import ports as fmu_ports


def _unit_definitions(all_ports, used):
    units = {}
    for ports in all_ports:
        for name, exponents in ports.units.items():
            units.setdefault(name, exponents)
    return {name: units.get(name, {}) for name in used}


def parameter_set(name, values, ports):
    """``{variable: value}`` as a ParameterSet, each value typed as the FMU declares the variable.

    Raises
    ------
    KeyError
        For a name the FMU lacks.
    """
    result = ParameterSet(name)
    for variable, value in values.items():
        port = ports.variables.get(variable)
        if port is None:
            raise KeyError(f"FMU {ports.identifier} has no variable {variable!r}")
        result.add(variable, value, port.type)
    return result


def assemble(components, links, *, recorded=(), name, system_name, description, experiment, fmu_source):
    """The SSD of ``components`` wired by ``links``.

    Parameters
    ----------
    components : sequence of rotorfmu.systems.components.ComponentDescription
        In the SSD's order.
    links : sequence of (source, output, target, input)
    recorded : iterable of str
        ``component.variable`` names that need a connector although unconnected.
    name, system_name, description : str
    experiment : tuple
        (start, stop, step) of the DefaultExperiment.
    fmu_source : callable
        ``fmu_source(description, ports)``: the component's ``source`` attribute.

    Returns
    -------
    rotorfmu.cosim.ssd.SystemStructure
    """
    used = {c.name: set() for c in components}
    for src, out, dst, inp in links:
        used[src].add(out)
        used[dst].add(inp)
    for key in recorded:
        component, _, variable = key.partition(".")
        used[component].add(variable)
    elements, unit_names, all_ports = [], [], []
    for description_ in components:
        ports = fmu_ports(description_.fmu)
        all_ports.append(ports)
        connectors = [
            Connector(p.name, p.causality, p.type, p.unit)
            for p in ports.variables.values()
            if p.name in used[description_.name]
        ]
        unit_names += [c.unit for c in connectors if c.unit and c.unit not in unit_names]
        bindings = [ParameterBinding(source=s) for s in description_.sources]
        if description_.parameters:
            # libcosim applies the first binding and those named "": the inline set after files is ""
            set_name = "" if description_.sources else description_.name
            bindings.append(ParameterBinding(values=parameter_set(set_name, description_.parameters, ports)))
        elements.append(Component(description_.name, fmu_source(description_, ports), connectors, bindings))
    return SystemStructure(
        name,
        elements,
        [Connection(*link) for link in links],
        DefaultExperiment(*experiment),
        _unit_definitions(all_ports, unit_names),
        system_name=system_name,
        description=description,
    )
