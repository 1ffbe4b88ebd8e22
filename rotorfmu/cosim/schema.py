"""Validation against the SSP 1.0 XML schemas bundled with fmpy (``fmpy/ssp/schema``).

The 1.0 SSD schema admits inline parameter sets only through a lax wildcard, so an
inline ``ssv:ParameterSet`` is validated separately against the SSV schema.
"""

import functools
from pathlib import Path

from lxml import etree

from ._xml import SSD, SSV, parse, q

SCHEMAS = {
    q(SSD, "SystemStructureDescription"): "SystemStructureDescription.xsd",
    q(SSV, "ParameterSet"): "SystemStructureParameterValues.xsd",
}


def schema_dir():
    """The folder holding fmpy's SSP 1.0 schemas."""
    import fmpy

    return Path(fmpy.__file__).parent / "ssp" / "schema"


@functools.cache
def _schema(filename):
    return etree.XMLSchema(etree.parse(str(schema_dir() / filename)))


def _check(root, filename, where):
    schema = _schema(filename)
    if schema.validate(root):
        return []
    return [f"{where}:{e.line}: {e.message}" for e in schema.error_log]


def validate_element(root, where="<element>"):
    """Schema errors of an SSD or SSV root element, as ``where:line: message`` strings."""
    filename = SCHEMAS.get(root.tag)
    if filename is None:
        return [f"{where}: root element {root.tag} is neither an SSD nor an SSV"]
    errors = _check(root, filename, where)
    if root.tag == q(SSD, "SystemStructureDescription"):
        for inline in root.iter(q(SSV, "ParameterSet")):
            errors += _check(inline, SCHEMAS[inline.tag], where)
    return errors


def validate(path):
    """Schema errors of the ``.ssd`` or ``.ssv`` file at ``path`` (an empty list when valid)."""
    return validate_element(parse(path), where=str(path))
