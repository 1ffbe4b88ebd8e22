"""FMI 3.0 ``modelDescription.xml`` and ``buildDescription.xml`` of a native FMU.

The FMI 3.0 description is the FMI 2.0 one of :mod:`.description` restated in FMI 3.0
terms, so both versions carry the same variables, units, dependencies and experiment:
Real, Integer and Boolean become Float64, Int32 and Boolean; indices into the variable
list become value references (equal to the position minus one in rotorfmu's tables);
the guid becomes the instantiation token; and the independent variable ``time`` is
appended after the last variable, so no value reference moves.
"""

import re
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


def fmi3_description(fmi2, event_indicators=(), arrays=False):
    """The FMI 3.0 model description (an ``xml.etree`` element) of an FMI 2.0 one from :mod:`.description`.

    Parameters
    ----------
    fmi2 : xml.etree.ElementTree.Element
    event_indicators : sequence of str
        The names of the variables that are the event indicators (FMI 2.0 counts them only;
        FMI 3.0 lists them in ``ModelStructure``).
    arrays : bool
        Vectors and matrices as FMI 3.0 arrays (:func:`with_arrays`) rather than scalars.
    """
    root = _scalar_description(fmi2, event_indicators)
    return with_arrays(root) if arrays else root


def _scalar_description(fmi2, event_indicators):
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


_ELEMENT = re.compile(r"^(der\()?([A-Za-z_][A-Za-z0-9_]*)\[([0-9,]+)\]\)?$")
_ELEMENT_TEXT = re.compile(r", (element [0-9]+|row [0-9]+, column [0-9]+)$")


def _array_of(name):
    """(array name, index tuple) of an element name (``x[2]``, ``rotor_pos[1,3]``, ``der(x[2])``), or None."""
    match = _ELEMENT.match(name)
    if match is None or bool(match.group(1)) != name.endswith(")"):
        return None
    base = f"der({match.group(2)})" if match.group(1) else match.group(2)
    return base, tuple(int(i) for i in match.group(3).split(","))


def with_arrays(root):
    """An FMI 3.0 description of scalars (:func:`fmi3_description`) with each vector and matrix one array.

    An array keeps its first element's value reference (the others are not addressable, as the
    C runtime's ``length`` says), the elements' start values in order, a ``Dimension`` per index
    (``rotor_pos`` is 8 x 3), the description without its ", element i"; a derivative array's
    ``derivative`` is its state array, and ModelStructure names each array once, its
    dependencies mapped onto arrays.
    """
    variables = root.find("ModelVariables")
    owner, arrays, order = {}, {}, []
    for node in list(variables):
        element = _array_of(node.get("name"))
        key = element[0] if element else node.get("name")
        if key not in arrays:
            arrays[key], order = [], [*order, key]
        arrays[key].append((node, element[1] if element else None))
        owner[node.get("valueReference")] = arrays[key][0][0].get("valueReference")
    for node in list(variables):
        variables.remove(node)
    for key in order:
        nodes = arrays[key]
        first, index = nodes[0]
        if index is None:
            variables.append(first)
            continue
        node = Element(first.tag, dict(first.attrib))
        node.set("name", key)
        text = f"time derivative of {key[4:-1]}" if key.startswith("der(") else first.get("description", "")
        node.set("description", _ELEMENT_TEXT.sub("", text))
        if first.get("start") is not None:
            node.set("start", " ".join(n.get("start") for n, _ in nodes))
        if first.get("derivative") is not None:
            node.set("derivative", owner[first.get("derivative")])
        for extent in (max(i[k] for _, i in nodes) for k in range(len(index))):
            SubElement(node, "Dimension", {"start": str(extent)})
        variables.append(node)
    structure = root.find("ModelStructure")
    seen = set()
    for unknown in list(structure):
        vr = owner[unknown.get("valueReference")]
        if (unknown.tag, vr) in seen:
            structure.remove(unknown)
            continue
        seen.add((unknown.tag, vr))
        same = [u for u in structure if u.tag == unknown.tag and owner[u.get("valueReference")] == vr]
        unknown.set("valueReference", vr)
        if unknown.get("dependencies") is not None:
            kinds = {}
            for u in same:
                for d, kind in zip(u.get("dependencies").split(), u.get("dependenciesKind", "").split()):
                    kinds.setdefault(owner[d], kind)
            deps = sorted(kinds, key=int)
            unknown.set("dependencies", " ".join(deps))
            unknown.set("dependenciesKind", " ".join(kinds[d] for d in deps))
    return root
