"""SSP 1.0 parameter sets (``.ssv``): read, write, and the same as an inline element.

A :class:`ParameterSet` is a name and an ordered list of :class:`Parameter`; each
parameter has an FMI name, a type (``Real``, ``Integer``, ``Boolean``, ``String``)
and a value of the matching Python type.
"""

from dataclasses import dataclass, field

from lxml import etree

from ..errors import UserError
from ..parsing import integer
from ._xml import NSMAP, SSV, format_real, number, parse, q, write

TYPES = ("Real", "Integer", "Boolean", "String")


@dataclass
class Parameter:
    """One named value; ``type`` is one of :data:`TYPES`."""

    name: str
    type: str
    value: object
    unit: str | None = None


@dataclass
class ParameterSet:
    """An SSP parameter set: ``name`` and its :class:`Parameter` list, in order."""

    name: str
    parameters: list = field(default_factory=list)
    description: str | None = None

    def add(self, name, value, type=None, unit=None):
        """Append a parameter; the type is inferred from the Python value if not given."""
        self.parameters.append(Parameter(name, type or infer_type(value), value, unit))
        return self

    def as_dict(self):
        """``{name: value}``; later duplicates win."""
        return {p.name: p.value for p in self.parameters}


def infer_type(value):
    """The SSP type of a Python value (bool before int: ``True`` is an int)."""
    if isinstance(value, bool):
        return "Boolean"
    if isinstance(value, int) or (hasattr(value, "dtype") and value.dtype.kind in "iu"):
        return "Integer"
    if isinstance(value, str):
        return "String"
    return "Real"


def _value_text(parameter):
    if parameter.type == "Real":
        return format_real(parameter.value)
    if parameter.type == "Integer":
        return str(int(parameter.value))
    if parameter.type == "Boolean":
        return "true" if parameter.value else "false"
    return str(parameter.value)


def _parse_value(type_, text, what):
    if type_ == "Real":
        return number(text, what)
    if type_ == "Integer":
        try:
            return integer(text)
        except (TypeError, ValueError):
            raise UserError(f"{what}: {text!r} is not an integer") from None
    if type_ == "Boolean":
        if text in ("true", "1"):
            return True
        if text in ("false", "0"):
            return False
        raise UserError(f"{what}: {text!r} is not a Boolean (true/false)")
    return text


def to_element(parameter_set):
    """The ``ssv:ParameterSet`` element of ``parameter_set``."""
    root = etree.Element(q(SSV, "ParameterSet"), nsmap={"ssv": NSMAP["ssv"]}, version="1.0", name=parameter_set.name)
    if parameter_set.description:
        root.set("description", parameter_set.description)
    parameters = etree.SubElement(root, q(SSV, "Parameters"))
    for p in parameter_set.parameters:
        if p.type not in TYPES:
            raise ValueError(f"parameter {p.name}: unsupported type {p.type!r}")
        node = etree.SubElement(parameters, q(SSV, "Parameter"), name=p.name)
        value = etree.SubElement(node, q(SSV, p.type), value=_value_text(p))
        if p.unit and p.type == "Real":
            value.set("unit", p.unit)
    return root


def from_element(root, where="parameter set"):
    """A :class:`ParameterSet` from an ``ssv:ParameterSet`` element."""
    if root.tag != q(SSV, "ParameterSet"):
        raise UserError(f"{where}: expected an ssv:ParameterSet, found {etree.QName(root).localname}")
    result = ParameterSet(root.get("name", ""), description=root.get("description"))
    parameters = root.find(q(SSV, "Parameters"))
    for node in parameters if parameters is not None else ():
        if node.tag != q(SSV, "Parameter"):
            continue
        name = node.get("name")
        typed = [
            child for child in node if etree.QName(child).namespace == SSV and etree.QName(child).localname in TYPES
        ]
        if not typed:
            raise UserError(f"{where}: parameter {name!r} has no Real, Integer, Boolean or String value")
        type_ = etree.QName(typed[0]).localname
        value = _parse_value(type_, typed[0].get("value"), f"{where}: parameter {name!r}")
        result.parameters.append(Parameter(name, type_, value, typed[0].get("unit")))
    return result


def read_ssv(path):
    """Read an ``.ssv`` file into a :class:`ParameterSet`."""
    return from_element(parse(path), where=str(path))


def write_ssv(parameter_set, path):
    """Write ``parameter_set`` to ``path`` as an ``.ssv`` file."""
    write(to_element(parameter_set), path)
