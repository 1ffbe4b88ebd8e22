"""``modelDescription.xml`` of a native FMU (FMI 2.0): the twin's, plus what native code adds.

The twin's description (:func:`rotorfmu.fmu_runtime.description.model_description`:
units, variables, output dependencies, InitialUnknowns, DefaultExperiment) is taken
as it is; then the CoSimulation element says what the C runtime can do (no execution
tool, FMU state get/set and serialisation), lists the C sources (a source FMU), and
an FMU with continuous states gets a ModelExchange element, the derivative variables
(appended after the twin's, so no value reference moves) and ``<Derivatives>``.
"""

from xml.etree.ElementTree import Element, SubElement

from ..fmu_runtime.description import model_description
from ..fmu_runtime.table import LOCAL, OUTPUT, REAL, boolean, real

LOG_CATEGORIES = {
    "logStatusWarning": "Log messages with fmi2Warning status.",
    "logStatusDiscard": "Log messages with fmi2Discard status.",
    "logStatusError": "Log messages with fmi2Error status.",
    "logStatusFatal": "Log messages with fmi2Fatal status.",
    "logAll": "Log all messages.",
}

_PER_SECOND = {"m": "m/s", "m/s": "m/s2", "1": "1/s", "rad/s": "rad/s2"}

CAPABILITIES = {
    "needsExecutionTool": "false",
    "canBeInstantiatedOnlyOncePerProcess": "false",
    "canNotUseMemoryManagementFunctions": "true",
    "canGetAndSetFMUstate": "true",
    "canSerializeFMUstate": "true",
    "providesDirectionalDerivative": "false",
}


class Derivative:
    """A Model Exchange derivative variable (``der(x[1])``: not a structured name the table allows)."""

    base = "der"
    type = REAL
    causality = LOCAL
    start = 0.0

    def __init__(self, name, description, unit):
        self.name, self.description, self.unit = name, description, unit


def derivative_variables(table, state_bases):
    """``der(<state>)`` for every element of the state vectors, in order (Real, local)."""
    derivatives = []
    for base in state_bases:
        for name in table.names(base):
            state = table.variables[table.index[name]]
            derivatives.append(Derivative(f"der({name})", f"time derivative of {name}", _PER_SECOND.get(state.unit)))
    return derivatives


def event_variables():
    """The ground contact of Model Exchange (``rf_ground.h``): its discrete state and its event indicator.

    Appended after the derivatives, so no value reference moves.
    """
    return [
        boolean("landed", LOCAL, "Model Exchange: the vehicle rests on the ground (discrete state of the contact)"),
        real(
            "ground_indicator",
            LOCAL,
            "Model Exchange event indicator of the ground contact: z - 0.001 m in flight; while landed, the "
            "vertical acceleration without the ground's normal force (lift-off when positive)",
            None,
        ),
    ]


def _shim(twin, identifier):
    attributes = {
        "modelName": identifier,
        "description": twin.description,
        "log_categories": LOG_CATEGORIES,
        "default_experiment": twin.default_experiment,
    }
    return type(f"{identifier}Description", (), attributes)()


def native_description(
    twin, identifier, guid, sources, state_bases=(), generation_tool="rotorfmu.native", ground_event=False
):
    """The model description as an ``xml.etree`` element.

    Parameters
    ----------
    twin : type
        The pythonfmu class (its table, description and default experiment).
    identifier, guid : str
    sources : sequence of str
        C files under ``sources/`` to compile (a source FMU).
    state_bases : sequence of str
        Base names of the continuous states (Model Exchange); empty for Co-Simulation only.
    generation_tool : str
    ground_event : bool
        Model Exchange with the ground contact as an event: :func:`event_variables` appended after
        the derivatives, one event indicator.
    """
    table = twin.table()
    root = model_description(_shim(twin, identifier), table, guid=guid, generation_tool=generation_tool)
    cosim = root.find("CoSimulation")
    cosim.attrib.update(CAPABILITIES)
    cosim.set("canHandleVariableCommunicationStepSize", "true")
    files = SubElement(cosim, "SourceFiles")
    for name in sources:
        SubElement(files, "File", {"name": name})
    if not state_bases:
        return root

    derivatives = derivative_variables(table, state_bases)
    exchange = Element(
        "ModelExchange", {"modelIdentifier": identifier, **CAPABILITIES, "completedIntegratorStepNotNeeded": "true"}
    )
    files = SubElement(exchange, "SourceFiles")
    for name in sources:
        SubElement(files, "File", {"name": name})
    root.insert(list(root).index(cosim), exchange)

    variables = root.find("ModelVariables")
    n = len(table.variables)
    states = [table.index[name] for base in state_bases for name in table.names(base)]
    units = {u.get("name") for u in root.iter("Unit")}
    for k, (vr, der) in enumerate(zip(states, derivatives)):
        node = SubElement(
            variables,
            "ScalarVariable",
            {
                "name": der.name,
                "valueReference": str(n + k),
                "description": der.description,
                "causality": "local",
                "variability": "continuous",
                "initial": "calculated",
            },
        )
        attrib = {"derivative": str(vr + 1)}
        if der.unit in units:
            attrib["unit"] = der.unit
        SubElement(node, "Real", attrib)
    if ground_event:
        root.set("numberOfEventIndicators", "1")
        for k, var in enumerate(event_variables()):
            node = SubElement(
                variables,
                "ScalarVariable",
                {
                    "name": var.name,
                    "valueReference": str(n + len(states) + k),
                    "description": var.description,
                    "causality": "local",
                    "variability": var.variability,
                    "initial": "calculated",
                },
            )
            SubElement(node, var.type, {})

    # In Model Exchange the knowns are the inputs and the states: outputs list both.
    structure = root.find("ModelStructure")
    state_index = {vr: str(vr + 1) for vr in states}
    for unknown in structure.find("Outputs"):
        vr = int(unknown.get("index")) - 1
        deps = unknown.get("dependencies").split()
        extra = (
            [state_index[vr]] if vr in state_index else (list(state_index.values()) if table.dependencies[vr] else [])
        )
        deps = sorted(set(deps) | set(extra), key=int)
        unknown.set("dependencies", " ".join(deps))
        unknown.set("dependenciesKind", " ".join("dependent" for _ in deps))
    node = Element("Derivatives")
    for k in range(len(states)):
        SubElement(node, "Unknown", {"index": str(n + k + 1)})
    children = list(structure)
    position = 1 if children and children[0].tag == "Outputs" else 0
    structure.insert(position, node)
    initial = structure.find("InitialUnknowns")
    for k in range(len(states)):
        SubElement(initial, "Unknown", {"index": str(n + k + 1)})
    return root


def output_vrs(table):
    """Value references of the twin's outputs."""
    return [vr for vr, v in enumerate(table.variables) if v.causality == OUTPUT]
