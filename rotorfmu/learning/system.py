"""The learning environment's FMU system: the vehicle, its motors, the control abstraction and the wind.

::

    abstraction (ControlAbstraction)  . . .  motors (Motors) -> vehicle (Multirotor) <-> wind (Wind)
          ^ v, q, w  <------------------------------------------ vehicle

The abstraction's command inputs (``cmd_thrust``, ``cmd_w[1]``, ...) are the action;
its output ``motor_speeds_command`` is not connected to the motors: the environment
carries it across after setting the action (dotted), so that an action taken at t_k
acts over [t_k, t_k+1], as in RotorPy, rather than one step later.
"""

import hashlib
import os

from lxml import etree

from ..cosim.archive import cache_root
from ..cosim.ssd import (
    Component,
    Connection,
    Connector,
    DefaultExperiment,
    SystemStructure,
    to_element,
)
from ..cosim.system import load_system, variable_unit
from ..frontend.system import fmu_paths
from ..models.checks import MAX_ROTORS

COMPONENTS = ("abstraction", "motors", "vehicle", "wind")
COMMANDS = {"cmd_motor_speeds": None, "cmd_motor_thrusts": None, "cmd_thrust": 1, "cmd_moment": 3, "cmd_q": 4,
            "cmd_w": 3, "cmd_v": 3, "cmd_acc": 3}


def _vec(name, n):
    return [f"{name}[{i}]" for i in range(1, n + 1)]


def command_inputs(name, n):
    """The abstraction's input names of command ``name`` for ``n`` rotors."""
    size = COMMANDS[name] or n
    return [name] if size == 1 and name == "cmd_thrust" else _vec(name, size)


def connections(n):
    """The links ``(source, output, target, input)`` of the system for ``n`` rotors."""
    links = []
    for name in ("rotor_speeds", "rotor_speeds_dot"):
        links += [("motors", v, "vehicle", v) for v in _vec(name, n)]
    links += [("wind", v, "vehicle", v) for v in _vec("wind", 3)]
    links += [("vehicle", v, "wind", v) for v in _vec("x", 3)]
    for name, size in (("v", 3), ("q", 4), ("w", 3)):
        links += [("vehicle", v, "abstraction", v) for v in _vec(name, size)]
    return links


def recorded(n):
    """The recorded outputs, in column order: x, v, q, w (the observation), wind, rotor speeds."""
    names = [f"vehicle.{v}" for name, size in (("x", 3), ("v", 3), ("q", 4), ("w", 3)) for v in _vec(name, size)]
    names += [f"wind.{v}" for v in _vec("wind", 3)]
    return names + [f"motors.{v}" for v in _vec("rotor_speeds", n)]


_SYSTEMS = {}


def learning_system(num_rotors, sim_rate, max_time):
    """The loaded :class:`~rotorfmu.cosim.system.System` for ``num_rotors`` (SSD written once into the cache)."""
    if not 1 <= num_rotors <= MAX_ROTORS:
        raise ValueError(f"num_rotors = {num_rotors} outside 1 .. {MAX_ROTORS}")
    system = _SYSTEMS.get(num_rotors)
    if system is None:
        from ..cosim.fmu import load_model_description

        fmus = fmu_paths(COMPONENTS)
        links = connections(num_rotors)
        used = {c: set() for c in COMPONENTS}
        for src, out, dst, inp in links:
            used[src].add(out)
            used[dst].add(inp)
        for key in recorded(num_rotors):
            component, _, variable = key.partition(".")
            used[component].add(variable)
        for name in COMMANDS:
            used["abstraction"].update(command_inputs(name, num_rotors))
        used["abstraction"].update(_vec("motor_speeds_command", num_rotors))
        used["motors"].update(_vec("cmd_motor_speeds", num_rotors))
        components = []
        for name in COMPONENTS:
            md = load_model_description(fmus[name])[1]
            connectors = [Connector(v.name, v.causality, v.type, variable_unit(v)) for v in md.modelVariables
                          if v.name in used[name]]
            components.append(Component(name, str(fmus[name].resolve()), connectors, []))
        structure = SystemStructure("rotorfmu_learning", components, [Connection(*link) for link in links],
                                    DefaultExperiment(0.0, 10.0, 0.01), {}, system_name="learning",
                                    description="rotorfmu.learning.QuadrotorEnv: control abstraction, motors, "
                                                "vehicle, wind")
        text = etree.tostring(to_element(structure), xml_declaration=True, encoding="UTF-8", pretty_print=True)
        path = cache_root() / "learning" / hashlib.sha256(text).hexdigest()[:20] / "system.ssd"
        if not path.is_file():
            path.parent.mkdir(parents=True, exist_ok=True)
            partial = path.with_name(f".system.{os.getpid()}.partial")
            partial.write_bytes(text)
            partial.replace(path)
        system = _SYSTEMS[num_rotors] = load_system(path, step_size=0.01, stop_time=10.0)
    from dataclasses import replace

    return replace(system, step_size=1.0 / float(sim_rate), stop_time=float(max_time))
