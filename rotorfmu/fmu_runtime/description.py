"""``modelDescription.xml`` from a variable table, valid under ``fmpy validate``.

pythonfmu's own description leaves non-Real variables continuous, writes no units,
no output dependencies and no ``<InitialUnknowns>``. This one writes, in the order
of the FMI 2.0 schema: CoSimulation, UnitDefinitions, LogCategories,
DefaultExperiment, ModelVariables and a ModelStructure whose ``<Outputs>`` carry the
direct dependencies on inputs (1-based indices into ModelVariables, ``""`` for
outputs of the state) and whose ``<InitialUnknowns>`` list every calculated output.
"""

from xml.etree.ElementTree import Element, SubElement

from .table import OUTPUT, REAL
from .units import base_units

# pythonfmu's option names and defaults; the builder overrides them from its flags.
CO_SIMULATION_DEFAULTS = (
    ("needsExecutionTool", "true"),
    ("canHandleVariableCommunicationStepSize", "true"),
    ("canInterpolateInputs", "false"),
    ("canBeInstantiatedOnlyOncePerProcess", "false"),
    ("canGetAndSetFMUstate", "false"),
    ("canSerializeFMUstate", "false"),
)


def _number(value):
    return repr(float(value)) if not isinstance(value, bool) else str(value).lower()


def _start(variable):
    if variable.type == REAL:
        return repr(variable.start)
    if variable.type == "Boolean":
        return "true" if variable.start else "false"
    return str(variable.start)


def _bound(variable, value):
    return repr(float(value)) if variable.type == REAL else str(int(value))


def model_description(
    slave,
    table,
    model_options=None,
    guid="{00000000-0000-0000-0000-000000000000}",
    generation_tool="rotorfmu_fmu_runtime (PythonFMU)",
):
    """The model description of ``slave`` as an ``xml.etree`` element.

    Parameters
    ----------
    slave : pythonfmu.Fmi2Slave
        Supplies ``modelName``, ``description``, ``log_categories`` and ``default_experiment``.
    table : Table
        The variables.
    model_options : dict, optional
        CoSimulation capability flags (name -> value), as pythonfmu passes them.
    guid, generation_tool : str
        The builder replaces both after the build.

    Returns
    -------
    xml.etree.ElementTree.Element
    """
    attrib = {
        "fmiVersion": "2.0",
        "modelName": slave.modelName,
        "guid": guid,
        "generationTool": generation_tool,
        "variableNamingConvention": "structured",
        "numberOfEventIndicators": "0",
    }
    description = getattr(type(slave), "description", None) or getattr(slave, "description", None)
    if description:
        attrib["description"] = description
    root = Element("fmiModelDescription", attrib)

    options = dict(CO_SIMULATION_DEFAULTS)
    for key, value in (model_options or {}).items():
        options[key] = str(value).lower()
    options["modelIdentifier"] = slave.modelName
    options["canNotUseMemoryManagementFunctions"] = "true"
    SubElement(root, "CoSimulation", options)

    units = sorted({v.unit for v in table.variables if v.unit is not None})
    if units:
        definitions = SubElement(root, "UnitDefinitions")
        for unit in units:
            owner = next(v.name for v in table.variables if v.unit == unit)
            node = SubElement(definitions, "Unit", {"name": unit})
            exponents = base_units(unit, owner)
            if exponents:
                SubElement(node, "BaseUnit", {k: str(e) for k, e in exponents.items()})

    categories = SubElement(root, "LogCategories")
    for name, text in slave.log_categories.items():
        SubElement(categories, "Category", {"name": name, "description": text})

    experiment = getattr(type(slave), "default_experiment", None)
    if experiment is not None:
        fields = (
            ("startTime", experiment.start_time),
            ("stopTime", experiment.stop_time),
            ("stepSize", experiment.step_size),
            ("tolerance", experiment.tolerance),
        )
        SubElement(root, "DefaultExperiment", {k: _number(v) for k, v in fields if v is not None})

    variables = SubElement(root, "ModelVariables")
    for vr, v in enumerate(table.variables):
        text = v.description
        if v.min_strict or v.max_strict:
            text = f"{text} (strict bound: {v.bound_text()}; FMI's min/max include the bound, the FMU does not)"
        node_attrib = {
            "name": v.name,
            "valueReference": str(vr),
            "description": text,
            "causality": v.causality,
            "variability": v.variability,
        }
        if v.initial is not None:
            node_attrib["initial"] = v.initial
        node = SubElement(variables, "ScalarVariable", node_attrib)
        type_attrib = {}
        if v.unit is not None:
            type_attrib["unit"] = v.unit
        if v.min is not None:
            type_attrib["min"] = _bound(v, v.min)
        if v.max is not None:
            type_attrib["max"] = _bound(v, v.max)
        if v.initial != "calculated":
            type_attrib["start"] = _start(v)
        SubElement(node, v.type, type_attrib)

    structure = SubElement(root, "ModelStructure")
    outputs = [vr for vr, v in enumerate(table.variables) if v.causality == OUTPUT]
    if outputs:
        node = SubElement(structure, "Outputs")
        for vr in outputs:
            deps = table.dependencies[vr]
            SubElement(
                node,
                "Unknown",
                {
                    "index": str(vr + 1),
                    "dependencies": " ".join(str(d + 1) for d in deps),
                    "dependenciesKind": " ".join("dependent" for _ in deps),
                },
            )
    initial = [
        vr for vr, v in enumerate(table.variables) if v.causality == OUTPUT and v.initial in ("approx", "calculated")
    ]
    if initial:
        node = SubElement(structure, "InitialUnknowns")
        for vr in initial:
            SubElement(node, "Unknown", {"index": str(vr + 1)})
    return root
