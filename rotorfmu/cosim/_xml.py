"""Namespaces and small lxml helpers shared by the SSP readers and writers."""

from pathlib import Path

from lxml import etree

from ..errors import UserError

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
OSP = "http://opensimulationplatform.com/SSP/OSPAnnotations"
OSP_ANNOTATION = "com.opensimulationplatform"
# OpenModelica's OMSimulator imports an SSP only with its system annotation (the form it accepts)
OMS = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"
OMS_ANNOTATION = "org.openmodelica"

# libcosim matches element names with these literal prefixes, so we always write them.
NSMAP = {"ssd": SSD, "ssc": SSC, "ssv": SSV, "osp": OSP}


def q(namespace, tag):
    """The qualified name ``{namespace}tag``."""
    return f"{{{namespace}}}{tag}"


def parse(path):
    """Parse an XML file; a missing or malformed file is a :class:`UserError`."""
    path = Path(path)
    if not path.is_file():
        raise UserError(f"{path}: no such file")
    try:
        return etree.parse(str(path)).getroot()
    except etree.XMLSyntaxError as error:
        raise UserError(f"{path}: not well-formed XML: {error}") from None


def write(root, path):
    """Write ``root`` to ``path`` as indented UTF-8 XML with a declaration."""
    etree.indent(root, space="  ")
    Path(path).write_bytes(etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True))


def number(text, what):
    """``text`` as a float (plain ASCII, :func:`rotorfmu.parsing.real`), or a :class:`UserError` naming ``what``."""
    from ..parsing import real

    try:
        return real(text)
    except (TypeError, ValueError):
        raise UserError(f"{what}: {text!r} is not a number") from None


def format_real(value):
    """The shortest text that reads back as the same double."""
    return repr(float(value))
