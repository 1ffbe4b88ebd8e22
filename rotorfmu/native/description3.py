"""FMI 3.0 ``modelDescription.xml`` and ``buildDescription.xml`` of a native FMU.

The FMI 3.0 description is the FMI 2.0 one of :mod:`.description` restated in FMI 3.0
terms, so both versions carry the same variables, units, dependencies and experiment:
Real, Integer and Boolean become Float64, Int32 and Boolean; indices into the variable
list become value references (equal to the position minus one in rotorfmu's tables);
the guid becomes the instantiation token; and the independent variable ``time`` is
appended after the last variable, so no value reference moves.
"""

from xml.etree.ElementTree import Element, SubElement

_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
_INTERFACE = {
    "ModelExchange": (
        "modelIdentifier",
        "needsExecutionTool",
        "canBeInstantiatedOnlyOncePerProcess",
        "canGetAndSetFMUState",
        "canSerializeFMUState",
        "providesDirectionalDerivative",
    ),
    "CoSimulation": (
        "modelIdentifier",
        "needsExecutionTool",
        "canBeInstantiatedOnlyOncePerProcess",
        "canGetAndSetFMUState",
        "canSerializeFMUState",
        "providesDirectionalDerivative",
        "canHandleVariableCommunicationStepSize",
    ),
}


def _interface(node):
    attrib = {k.replace("FMUstate", "FMUState"): v for k, v in node.attrib.items()}
    return Element(node.tag, {k: attrib[k] for k in _INTERFACE[node.tag] if k in attrib})


def _vr(index):
    return str(int(index) - 1)


def fmi3_description(fmi2, event_indicators=()):
    """The FMI 3.0 model description (an ``xml.etree`` element) of an FMI 2.0 one from :mod:`.description`.

    ``event_indicators``: the names of the variables that are the event indicators (FMI 2.0 counts
    them only; FMI 3.0 lists them in ``ModelStructure``).
    """
    attrib = dict(fmi2.attrib)
    attrib["fmiVersion"] = "3.0"
    attrib["instantiationToken"] = attrib.pop("guid")
    attrib.pop("numberOfEventIndicators", None)
    root = Element("fmiModelDescription", attrib)
    for tag in ("ModelExchange", "CoSimulation"):
        node = fmi2.find(tag)
        if node is not None:
            root.append(_interface(node))
    for tag in ("UnitDefinitions", "LogCategories", "DefaultExperiment"):
        node = fmi2.find(tag)
        if node is not None:
            root.append(node)
    variables = SubElement(root, "ModelVariables")
    count = 0
    for scalar in fmi2.find("ModelVariables"):
        typed = scalar[0]
        attrib = {
            k: scalar.get(k)
            for k in ("name", "valueReference", "description", "causality", "variability", "initial")
            if scalar.get(k) is not None
        }
        for key in ("unit", "start"):
            if typed.get(key) is not None:
                attrib[key] = typed.get(key)
        if typed.get("derivative") is not None:
            attrib["derivative"] = _vr(typed.get("derivative"))
        SubElement(variables, _TYPES[typed.tag], attrib)
        count += 1
    SubElement(
        variables,
        "Float64",
        {
            "name": "time",
            "valueReference": str(count),
            "causality": "independent",
            "variability": "continuous",
            "description": "simulation time",
            **({"unit": "s"} if any(u.get("name") == "s" for u in root.iter("Unit")) else {}),
        },
    )
    structure = SubElement(root, "ModelStructure")
    old = fmi2.find("ModelStructure")
    for tag, new in (
        ("Outputs", "Output"),
        ("Derivatives", "ContinuousStateDerivative"),
        ("InitialUnknowns", "InitialUnknown"),
    ):
        group = old.find(tag)
        if group is None:
            continue
        for unknown in group:
            attrib = {"valueReference": _vr(unknown.get("index"))}
            deps = unknown.get("dependencies")
            if deps is not None:
                attrib["dependencies"] = " ".join(_vr(d) for d in deps.split())
                attrib["dependenciesKind"] = unknown.get("dependenciesKind", "")
            SubElement(structure, new, attrib)
    for name in event_indicators:
        scalar = next(v for v in fmi2.find("ModelVariables") if v.get("name") == name)
        SubElement(structure, "EventIndicator", {"valueReference": scalar.get("valueReference")})
    return root


def build_description(identifier, sources):
    """``sources/buildDescription.xml``: one build configuration compiling ``sources`` as C99."""
    root = Element("fmiBuildDescription", {"fmiVersion": "3.0"})
    configuration = SubElement(root, "BuildConfiguration", {"modelIdentifier": identifier})
    files = SubElement(configuration, "SourceFileSet", {"language": "C99"})
    for name in sources:
        SubElement(files, "SourceFile", {"name": name})
    return root
