"""``ssp/quadrotor_native_plant.ssd``: the native system with its Motors and Multirotor one MultirotorPlant.

The file is ``ssp/quadrotor_native.ssd`` with the components ``motors`` and ``vehicle``
joined into one ``vehicle`` on ``MultirotorPlant.fmu``: its connectors are the
vehicle's without the rotor speed inputs plus the motors' (the commands in, the rotor
speeds out), its parameter bindings the vehicle's then the motors', the connections
from ``motors`` to ``vehicle`` gone and the others of ``motors`` now the vehicle's. The
plant's variables are the two twins' under the same names, so nothing else changes.
Regenerate it with ``python -m rotorfmu.native.plant_system`` after
``quadrotor_native.ssd`` changes (a test checks that the two agree).
"""

import copy
import sys
from pathlib import Path
from xml.etree import ElementTree

from .systems import SSP

NAMESPACES = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}
PLANT_SOURCE = "../fmus/build/native/MultirotorPlant.fmu"
_ROTOR_INPUTS = ("rotor_speeds[", "rotor_speeds_dot[")


def _tag(name):
    prefix, local = name.split(":")
    return f"{{{NAMESPACES[prefix]}}}{local}"


def plant_text(text, motors="motors", vehicle="vehicle"):
    """The text of a native ``.ssd`` with ``motors`` and ``vehicle`` joined into one MultirotorPlant ``vehicle``."""
    for prefix, uri in NAMESPACES.items():
        ElementTree.register_namespace(prefix, uri)
    root = ElementTree.fromstring(text)
    elements = root.find("ssd:System/ssd:Elements", NAMESPACES)
    components = {c.get("name"): c for c in elements.findall("ssd:Component", NAMESPACES)}
    body, motor = components[vehicle], components[motors]
    body.set("source", PLANT_SOURCE)
    connectors = body.find("ssd:Connectors", NAMESPACES)
    for connector in list(connectors):
        if connector.get("kind") == "input" and connector.get("name").startswith(_ROTOR_INPUTS):
            connectors.remove(connector)
    for connector in motor.find("ssd:Connectors", NAMESPACES):
        connectors.append(copy.deepcopy(connector))
    bindings = body.find("ssd:ParameterBindings", NAMESPACES)
    for binding in motor.find("ssd:ParameterBindings", NAMESPACES):
        bindings.append(copy.deepcopy(binding))
    elements.remove(motor)
    connections = root.find("ssd:System/ssd:Connections", NAMESPACES)
    for connection in list(connections):
        ends = (connection.get("startElement"), connection.get("endElement"))
        if ends == (motors, vehicle):
            connections.remove(connection)
            continue
        for key in ("startElement", "endElement"):
            if connection.get(key) == motors:
                connection.set(key, vehicle)
    system = root.find("ssd:System", NAMESPACES)
    system.set("description", system.get("description", "") + "; motors and body one native MultirotorPlant")
    ElementTree.indent(root)
    return ElementTree.tostring(root, encoding="unicode", xml_declaration=False).join(
        ["<?xml version='1.0' encoding='UTF-8'?>\n", "\n"]
    )


def write(source=SSP / "quadrotor_native.ssd", target=SSP / "quadrotor_native_plant.ssd"):
    """Write the plant variant of ``source`` to ``target``; returns ``target``."""
    Path(target).write_text(plant_text(Path(source).read_text(encoding="utf-8")), encoding="utf-8")
    return Path(target)


if __name__ == "__main__":
    print(write(*sys.argv[1:3]))
