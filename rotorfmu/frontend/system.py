"""The system builder: an Environment's components as an SSP system, run on the master.

A flight is a :class:`Layout` (which components, how they are wired) plus parameter
values. The layout becomes an SSD (:func:`structure`) whose FMU components are
rotorfmu's own FMUs, built on demand. Systems of one layout are loaded once per process
(:func:`cached_system`, the SSD written into the cache folder) and reused: the values
of an Environment go to the master as start values (``component.variable``), which is
what the master does with SSP parameter bindings. :func:`structure` with ``values``
gives the same system with those values as inline SSP parameter bindings, for export.

Components: ``trajectory`` (Trajectory) -> ``controller`` (SE3Controller) ->
[``abstraction`` (ControlAbstraction)] -> ``motors`` (Motors) -> ``vehicle``
(Multirotor); ``wind`` (Wind) <-> ``vehicle``; ``vehicle`` -> ``imu`` (IMU), ``mocap``
(Mocap); with ``use_mocap`` the controller reads the mocap outputs, else the vehicle's.
With an estimator, ``estimator`` (WindUKF) reads q, w, v from ``mocap`` (or the
vehicle), ``imu.accel`` and ``motors.rotor_speeds`` and ``rotor_speeds_dot``.
"""

import hashlib
import os
from dataclasses import dataclass, replace
from pathlib import Path

from lxml import etree

from ..cosim.archive import cache_root
from ..cosim.fmu import load_model_description
from ..cosim.ssd import (Component, Connection, Connector, DefaultExperiment, ParameterBinding, SystemStructure,
                         to_element)
from ..cosim.ssv import ParameterSet
from ..cosim.system import load_system, variable_unit

SCRIPTS = {"trajectory": "trajectory", "controller": "se3_controller", "abstraction": "control_abstraction",
           "motors": "motors", "vehicle": "multirotor", "wind": "wind", "imu": "imu", "mocap": "mocap",
           "estimator": "wind_ukf"}
FLAT_VECTORS = ("x", "x_dot", "x_ddot", "x_dddot", "x_ddddot")
FLAT_SCALARS = ("yaw", "yaw_dot", "yaw_ddot")
STATE = (("x", 3), ("v", 3), ("q", 4), ("w", 3))
IMU_OUTPUTS = ("accel", "gyro", "accel_true", "gyro_true")
MOCAP_OUTPUTS = (("x_measured", 3), ("v_measured", 3), ("q_measured", 4), ("w_measured", 3))


@dataclass(frozen=True)
class Layout:
    """What decides a system's structure: rotor count, low-level loop, controller feedback,
    estimator (``""`` none; ``"mocap"`` or ``"state"``: where the WindUKF reads q, w, v)."""

    num_rotors: int
    abstraction: bool
    use_mocap: bool
    estimator: str = ""

    @property
    def components(self):
        """Component names in the SSD's order."""
        names = ["trajectory", "controller"] + (["abstraction"] if self.abstraction else [])
        return names + ["motors", "vehicle", "wind", "imu", "mocap"] + (["estimator"] if self.estimator else [])


def _vec(name, n):
    return [f"{name}[{i}]" for i in range(1, n + 1)]


def command_sizes(n):
    """Sizes of the controller's command outputs for ``n`` rotors."""
    return {"cmd_motor_speeds": n, "cmd_motor_thrusts": n, "cmd_thrust": 1, "cmd_moment": 3, "cmd_q": 4,
            "cmd_w": 3, "cmd_v": 3, "cmd_acc": 3}


def _names(name, n):
    return [name] if n == 1 else _vec(name, n)


def connections(layout):
    """The connections of ``layout`` as ``(source, output, target, input)`` tuples."""
    n = layout.num_rotors
    links = []

    def connect(src, out_names, dst, in_names):
        links.extend((src, o, dst, i) for o, i in zip(out_names, in_names))

    for name in FLAT_VECTORS:
        connect("trajectory", _vec(name, 3), "controller", _vec(f"flat_{name}", 3))
    for name in FLAT_SCALARS:
        connect("trajectory", [name], "controller", [f"flat_{name}"])
    for (name, size), (measured, _) in zip(STATE, MOCAP_OUTPUTS):
        if layout.use_mocap:
            connect("mocap", _vec(measured, size), "controller", _vec(name, size))
        else:
            connect("vehicle", _vec(name, size), "controller", _vec(name, size))
    if layout.abstraction:
        for name, size in command_sizes(n).items():
            connect("controller", _names(name, size), "abstraction", _names(name, size))
        for name, size in STATE:
            connect("vehicle", _vec(name, size), "abstraction", _vec(name, size))
        connect("abstraction", _vec("motor_speeds_command", n), "motors", _vec("cmd_motor_speeds", n))
    else:
        connect("controller", _vec("cmd_motor_speeds", n), "motors", _vec("cmd_motor_speeds", n))
    for name in ("rotor_speeds", "rotor_speeds_dot"):
        connect("motors", _vec(name, n), "vehicle", _vec(name, n))
    connect("wind", _vec("wind", 3), "vehicle", _vec("wind", 3))
    connect("vehicle", _vec("x", 3), "wind", _vec("x", 3))
    for name, size in (("q", 4), ("w", 3), ("v_dot", 3), ("w_dot", 3)):
        connect("vehicle", _vec(name, size), "imu", _vec(name, size))
    for name, size in STATE:
        connect("vehicle", _vec(name, size), "mocap", _vec(name, size))
    if layout.estimator:
        for (name, size), (measured, _) in zip(STATE, MOCAP_OUTPUTS):
            if name != "x":
                source = ("mocap", measured) if layout.estimator == "mocap" else ("vehicle", name)
                connect(source[0], _vec(source[1], size), "estimator", _vec(name, size))
        connect("imu", _vec("accel", 3), "estimator", _vec("accel", 3))
        connect("motors", _vec("rotor_speeds", n), "estimator", _vec("rotor_speeds", n))
        connect("motors", _vec("rotor_speeds_dot", n), "estimator", _vec("rotor_speeds_dot", n))
    return links


def recorded(layout):
    """What a run records, as ``[(key, [component.variable, ...])]`` in column order.

    Keys are ``(group, name)`` pairs of RotorPy's results dict, e.g. ``("state", "x")``.
    """
    n = layout.num_rotors
    # x, v, w, q, then the motor commands: the exit checks read contiguous columns
    groups = [(("state", name), [f"vehicle.{v}" for v in _vec(name, size)])
              for name, size in (("x", 3), ("v", 3), ("w", 3), ("q", 4))]
    groups.append((("control", "cmd_motor_speeds"), [f"controller.{v}" for v in _vec("cmd_motor_speeds", n)]))
    groups.append((("state", "wind"), [f"wind.{v}" for v in _vec("wind", 3)]))
    groups.append((("state", "rotor_speeds"), [f"motors.{v}" for v in _vec("rotor_speeds", n)]))
    for name, size in list(command_sizes(n).items())[1:]:
        groups.append((("control", name), [f"controller.{v}" for v in _names(name, size)]))
    for name in FLAT_VECTORS:
        groups.append((("flat", name), [f"trajectory.{v}" for v in _vec(name, 3)]))
    for name in FLAT_SCALARS:
        groups.append((("flat", name), [f"trajectory.{name}"]))
    for name in IMU_OUTPUTS:
        groups.append((("imu", name), [f"imu.{v}" for v in _vec(name, 3)]))
    for name, size in MOCAP_OUTPUTS:
        groups.append((("mocap", name[0]), [f"mocap.{v}" for v in _vec(name, size)]))
    if layout.estimator:
        groups.append((("state_estimate", "filter_state"), [f"estimator.{v}" for v in _vec("filter_state", 6)]))
        groups.append((("state_estimate", "covariance"),
                       [f"estimator.covariance_matrix[{i},{j}]" for i in range(1, 7) for j in range(1, 7)]))
    return groups


def column_index(layout):
    """``{key: slice}`` into the recorded columns, for the keys of :func:`recorded`."""
    index, start = {}, 0
    for key, names in recorded(layout):
        index[key] = slice(start, start + len(names))
        start += len(names)
    return index


_FMUS = {}


def fmu_paths(components=None):
    """``{component: FMU path}`` for ``components`` (default all), each FMU built if missing
    or out of date (once per process)."""
    from .. import build

    wanted = list(SCRIPTS) if components is None else list(components)
    for component in wanted:
        if component not in _FMUS:
            _FMUS[component] = Path(build.build_fmu(SCRIPTS[component]))
    return {component: _FMUS[component] for component in wanted}


def _descriptions(paths):
    return {name: load_model_description(path)[1] for name, path in paths.items()}


def structure(layout, *, sim_rate=100.0, t_final=10.0, values=None, fmus=None):
    """The SSD of ``layout`` as a :class:`~rotorfmu.cosim.ssd.SystemStructure`.

    Parameters
    ----------
    layout : Layout
    sim_rate, t_final : float
        The DefaultExperiment: base step 1/sim_rate, stop time.
    values : dict, optional
        ``{component: {variable: value}}`` written as inline parameter bindings.
    fmus : dict, optional
        ``{component: FMU path}``; default :func:`fmu_paths`.
    """
    fmus = fmus or fmu_paths(layout.components)
    descriptions = _descriptions({c: fmus[c] for c in layout.components})
    links = connections(layout)
    used = {c: [] for c in layout.components}
    for src, out, dst, inp in links:
        used[src].append(out)
        used[dst].append(inp)
    for _, names in recorded(layout):
        for key in names:
            component, _, variable = key.partition(".")
            used[component].append(variable)
    components = []
    for name in layout.components:
        md = descriptions[name]
        wanted = set(used[name])
        connectors = [Connector(v.name, v.causality, v.type, variable_unit(v)) for v in md.modelVariables
                      if v.name in wanted]
        bindings = []
        if values and values.get(name):
            by_name = {v.name: v for v in md.modelVariables}
            parameter_set = ParameterSet(name)
            for variable, value in values[name].items():
                parameter_set.add(variable, value, by_name[variable].type)
            bindings.append(ParameterBinding(values=parameter_set))
        components.append(Component(name, str(Path(fmus[name]).resolve()), connectors, bindings))
    units = {}
    for md in descriptions.values():
        for u in md.unitDefinitions:
            b = u.baseUnit
            if b is not None:
                units[u.name] = {k: getattr(b, k) for k in ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
                                 if getattr(b, k)}
    return SystemStructure("rotorfmu_environment", components,
                           [Connection(*link) for link in links],
                           DefaultExperiment(0.0, float(t_final), 1.0 / float(sim_rate)), units,
                           system_name="environment",
                           description="rotorfmu.Environment: trajectory, SE(3) control, motors, vehicle, wind, "
                                       "IMU, mocap")


_SYSTEMS = {}


def cached_system(layout, sim_rate, t_final):
    """The loaded :class:`~rotorfmu.cosim.system.System` of ``layout`` with the given step and stop time.

    The SSD is written once into ``<cache>/environment/<hash of its text>/system.ssd``
    and loaded once per process and layout.
    """
    # FMUs rebuilt while the process runs are not picked up: pythonfmu FMUs of one process
    # share sys.modules, so mixing FMUs built from different sources is unsafe.
    key = layout
    system = _SYSTEMS.get(key)
    if system is None:
        fmus = fmu_paths(layout.components)
        text = etree.tostring(to_element(structure(layout, fmus=fmus)), xml_declaration=True, encoding="UTF-8",
                              pretty_print=True)
        path = cache_root() / "environment" / hashlib.sha256(text).hexdigest()[:20] / "system.ssd"
        if not path.is_file():
            path.parent.mkdir(parents=True, exist_ok=True)
            partial = path.with_name(f".system.{os.getpid()}.partial")
            partial.write_bytes(text)
            partial.replace(path)
        system = _SYSTEMS[key] = load_system(path, step_size=0.01, stop_time=10.0)
    return replace(system, step_size=1.0 / float(sim_rate), stop_time=float(t_final))
