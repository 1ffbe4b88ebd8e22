"""SSP 1.0 system structure descriptions (``.ssd``): plain classes, read and write.

The subset rotorfmu uses and libcosim reads: one flat system of FMU components with
typed connectors, connections (optionally with a linear transformation), parameter
bindings to ``.ssv`` files or inline parameter sets, unit definitions, and a
DefaultExperiment whose OSP annotation carries the base step size. A component's
own step size travels in the OSP ``StepSizeHint`` annotation.
"""

from dataclasses import dataclass, field
from pathlib import Path

from lxml import etree

from ..errors import UserError
from . import ssv
from ._xml import NSMAP, OMS, OMS_ANNOTATION, OSP, OSP_ANNOTATION, SSC, SSD, format_real, number, parse, q, write

KINDS = ("input", "output", "inout", "parameter", "calculatedParameter")
TYPES = ("Real", "Integer", "Boolean", "String")
BASE_UNITS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


@dataclass
class Connector:
    """A component's port: an FMU variable ``name`` of ``kind`` and ``type``."""

    name: str
    kind: str
    type: str = "Real"
    unit: str | None = None


@dataclass
class ParameterBinding:
    """Values for a component: from an ``.ssv`` file (``source``) or inline (``values``)."""

    source: str | None = None
    values: ssv.ParameterSet | None = None
    prefix: str = ""


@dataclass
class Component:
    """An FMU instance in the system; ``step_size`` is its own step (None: the base step)."""

    name: str
    source: str
    connectors: list = field(default_factory=list)
    bindings: list = field(default_factory=list)
    step_size: float | None = None
    type: str = "application/x-fmu-sharedlibrary"
    description: str | None = None

    def connector(self, name):
        """The connector called ``name``, or None."""
        return next((c for c in self.connectors if c.name == name), None)


@dataclass
class Connection:
    """``start_element.start_connector -> end_element.end_connector``, optionally ``y = factor x + offset``."""

    start_element: str
    start_connector: str
    end_element: str
    end_connector: str
    factor: float = 1.0
    offset: float = 0.0

    def __str__(self):
        return f"{self.start_element}.{self.start_connector} -> {self.end_element}.{self.end_connector}"


@dataclass
class DefaultExperiment:
    """Start and stop time, and the base communication step (OSP annotation)."""

    start_time: float = 0.0
    stop_time: float | None = None
    step_size: float | None = None


@dataclass
class SystemStructure:
    """A system structure description; ``base_dir`` is where relative URIs resolve."""

    name: str
    components: list = field(default_factory=list)
    connections: list = field(default_factory=list)
    default_experiment: DefaultExperiment = field(default_factory=DefaultExperiment)
    units: dict = field(default_factory=dict)
    system_name: str | None = None
    description: str | None = None
    base_dir: Path | None = None

    def component(self, name):
        """The component called ``name``, or None."""
        return next((c for c in self.components if c.name == name), None)

    def resolve(self, uri):
        """A relative URI of this file as a path (``file:`` URIs and absolute paths as they are)."""
        if uri.startswith("file:"):
            uri = uri[5:]
            while uri.startswith("//"):
                uri = uri[1:]
        path = Path(uri)
        if not path.is_absolute() and self.base_dir is not None:
            path = self.base_dir / path
        return path


# ---------------------------------------------------------------- writing


def _annotation(parent):
    annotations = etree.SubElement(parent, q(SSD, "Annotations"))
    return etree.SubElement(annotations, q(SSC, "Annotation"), type=OSP_ANNOTATION)


def to_element(structure, openmodelica=False):
    """The ``ssd:SystemStructureDescription`` element of ``structure``.

    ``openmodelica``: also write OMSimulator's system annotation (a fixed-step master at
    the base step), without which OMSimulator refuses the system.
    """
    nsmap = {**NSMAP, "oms": OMS} if openmodelica else NSMAP
    root = etree.Element(q(SSD, "SystemStructureDescription"), nsmap=nsmap, version="1.0", name=structure.name)
    system = etree.SubElement(root, q(SSD, "System"), name=structure.system_name or structure.name)
    if structure.description:
        system.set("description", structure.description)
    elements = etree.SubElement(system, q(SSD, "Elements"))
    for component in structure.components:
        node = etree.SubElement(elements, q(SSD, "Component"), name=component.name, source=component.source)
        if component.type != "application/x-fmu-sharedlibrary":
            node.set("type", component.type)
        if component.description:
            node.set("description", component.description)
        if component.connectors:
            connectors = etree.SubElement(node, q(SSD, "Connectors"))
            for c in component.connectors:
                if c.kind not in KINDS or c.type not in TYPES:
                    raise ValueError(f"connector {component.name}.{c.name}: bad kind {c.kind!r} or type {c.type!r}")
                connector = etree.SubElement(connectors, q(SSD, "Connector"), name=c.name, kind=c.kind)
                typed = etree.SubElement(connector, q(SSC, c.type))
                if c.unit and c.type == "Real":
                    typed.set("unit", c.unit)
        if component.bindings:
            bindings = etree.SubElement(node, q(SSD, "ParameterBindings"))
            for b in component.bindings:
                binding = etree.SubElement(bindings, q(SSD, "ParameterBinding"))
                if b.prefix:
                    binding.set("prefix", b.prefix)
                if b.source is not None:
                    binding.set("source", b.source)
                else:
                    values = etree.SubElement(binding, q(SSD, "ParameterValues"))
                    values.append(ssv.to_element(b.values))
        if component.step_size is not None:
            hint = etree.SubElement(_annotation(node), q(OSP, "StepSizeHint"))
            hint.set("value", format_real(component.step_size))
    if structure.connections:
        connections = etree.SubElement(system, q(SSD, "Connections"))
        for c in structure.connections:
            connection = etree.SubElement(
                connections,
                q(SSD, "Connection"),
                startElement=c.start_element,
                startConnector=c.start_connector,
                endElement=c.end_element,
                endConnector=c.end_connector,
            )
            if c.factor != 1.0 or c.offset != 0.0:
                etree.SubElement(
                    connection,
                    q(SSC, "LinearTransformation"),
                    factor=format_real(c.factor),
                    offset=format_real(c.offset),
                )
    if openmodelica:
        annotation = etree.SubElement(
            etree.SubElement(system, q(SSD, "Annotations")), q(SSC, "Annotation"), type=OMS_ANNOTATION
        )
        information = etree.SubElement(
            etree.SubElement(annotation, q(OMS, "Annotations")), q(OMS, "SimulationInformation")
        )
        master = etree.SubElement(information, q(OMS, "FixedStepMaster"), description="oms-ma")
        master.set("stepSize", format_real(structure.default_experiment.step_size or 0.01))
        master.set("relativeTolerance", "0.0001")
    if structure.units:
        units = etree.SubElement(root, q(SSD, "Units"))
        for name, exponents in structure.units.items():
            unit = etree.SubElement(units, q(SSC, "Unit"), name=name)
            etree.SubElement(unit, q(SSC, "BaseUnit"), {k: str(v) for k, v in exponents.items()})
    experiment = structure.default_experiment
    node = etree.SubElement(root, q(SSD, "DefaultExperiment"), startTime=format_real(experiment.start_time))
    if experiment.stop_time is not None:
        node.set("stopTime", format_real(experiment.stop_time))
    if experiment.step_size is not None:
        algorithm = etree.SubElement(_annotation(node), q(OSP, "Algorithm"))
        etree.SubElement(algorithm, q(OSP, "FixedStepAlgorithm"), baseStepSize=format_real(experiment.step_size))
    return root


def write_ssd(structure, path):
    """Write ``structure`` to ``path`` as an ``.ssd`` file."""
    write(to_element(structure), path)


# ---------------------------------------------------------------- reading


def _osp_annotations(node):
    annotations = node.find(q(SSD, "Annotations"))
    for annotation in annotations if annotations is not None else ():
        if annotation.tag == q(SSC, "Annotation") and annotation.get("type") == OSP_ANNOTATION:
            yield annotation


def _read_component(node, where):
    name = node.get("name")
    if name is None or node.get("source") is None:
        raise UserError(f"{where}: a Component needs a name and a source")
    component = Component(
        name,
        node.get("source"),
        type=node.get("type", "application/x-fmu-sharedlibrary"),
        description=node.get("description"),
    )
    for c in node.iterfind(f"{q(SSD, 'Connectors')}/{q(SSD, 'Connector')}"):
        typed = [t for t in c if etree.QName(t).namespace == SSC and etree.QName(t).localname in TYPES]
        type_ = etree.QName(typed[0]).localname if typed else "Real"
        unit = typed[0].get("unit") if typed else None
        component.connectors.append(Connector(c.get("name"), c.get("kind"), type_, unit))
    for b in node.iterfind(f"{q(SSD, 'ParameterBindings')}/{q(SSD, 'ParameterBinding')}"):
        binding = ParameterBinding(source=b.get("source"), prefix=b.get("prefix", ""))
        inline = b.find(f"{q(SSD, 'ParameterValues')}/{q(ssv.SSV, 'ParameterSet')}")
        if binding.source is None:
            if inline is None:
                raise UserError(f"{where}: component {name!r} has a ParameterBinding with neither source nor values")
            binding.values = ssv.from_element(inline, where=f"{where}: component {name!r}")
        component.bindings.append(binding)
    for annotation in _osp_annotations(node):
        hint = annotation.find(q(OSP, "StepSizeHint"))
        if hint is not None:
            component.step_size = number(hint.get("value"), f"{where}: component {name!r} StepSizeHint")
    return component


def from_element(root, where="system structure", base_dir=None):
    """A :class:`SystemStructure` from an ``ssd:SystemStructureDescription`` element."""
    if root.tag != q(SSD, "SystemStructureDescription"):
        raise UserError(f"{where}: not an SSP system structure description (root {etree.QName(root).localname})")
    system = root.find(q(SSD, "System"))
    if system is None:
        raise UserError(f"{where}: no System element")
    structure = SystemStructure(
        root.get("name", ""), system_name=system.get("name"), description=system.get("description"), base_dir=base_dir
    )
    if system.find(q(SSD, "ParameterBindings")) is not None:
        raise UserError(
            f"{where}: system-level ParameterBindings are not supported (libcosim ignores them too); "
            "bind parameters on the components"
        )
    elements = system.find(q(SSD, "Elements"))
    for node in elements if elements is not None else ():
        if not isinstance(node.tag, str):
            continue
        if node.tag != q(SSD, "Component"):
            raise UserError(
                f"{where}: element {node.get('name')!r} is a {etree.QName(node).localname}; "
                "only flat systems of FMU components are supported"
            )
        structure.components.append(_read_component(node, where))
    for c in system.iterfind(f"{q(SSD, 'Connections')}/{q(SSD, 'Connection')}"):
        connection = Connection(
            c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector")
        )
        if connection.start_element is None or connection.end_element is None:
            raise UserError(f"{where}: connection {connection}: system-level connectors are not supported")
        transformation = c.find(q(SSC, "LinearTransformation"))
        if transformation is not None:
            connection.factor = number(transformation.get("factor", "1"), f"{where}: connection {connection} factor")
            connection.offset = number(transformation.get("offset", "0"), f"{where}: connection {connection} offset")
        elif any(etree.QName(t).namespace == SSC for t in c if isinstance(t.tag, str)):
            raise UserError(f"{where}: connection {connection}: only LinearTransformation is supported")
        structure.connections.append(connection)
    for unit in root.iterfind(f"{q(SSD, 'Units')}/{q(SSC, 'Unit')}"):
        base = unit.find(q(SSC, "BaseUnit"))
        structure.units[unit.get("name")] = dict(base.attrib) if base is not None else {}
    experiment = root.find(q(SSD, "DefaultExperiment"))
    if experiment is not None:
        de = structure.default_experiment
        de.start_time = number(experiment.get("startTime", "0"), f"{where}: DefaultExperiment startTime")
        if experiment.get("stopTime") is not None:
            de.stop_time = number(experiment.get("stopTime"), f"{where}: DefaultExperiment stopTime")
        for annotation in _osp_annotations(experiment):
            fixed = annotation.find(f"{q(OSP, 'Algorithm')}/{q(OSP, 'FixedStepAlgorithm')}")
            if fixed is not None:
                de.step_size = number(fixed.get("baseStepSize"), f"{where}: FixedStepAlgorithm baseStepSize")
    return structure


def read_ssd(path):
    """Read an ``.ssd`` file; relative URIs in it resolve against its folder."""
    path = Path(path)
    return from_element(parse(path), where=str(path), base_dir=path.resolve().parent)
