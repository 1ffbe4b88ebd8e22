"""The quadrotor system: its components, its wiring rules and what a run records.

Components (names are the SSP element names): ``trajectory`` (Trajectory) ->
``controller`` (SE3Controller, or LinearController) -> [``abstraction``
(ControlAbstraction)] -> ``motors`` (Motors) -> ``vehicle`` (Multirotor); ``wind``
(Wind) <-> ``vehicle``; the sensors (``imu`` (IMU), ``mocap`` (Mocap), and any
:class:`~rotorfmu.systems.components.Sensor` a front end adds) read the vehicle's
outputs; with ``mocap_feedback`` the controller reads the mocap, else the vehicle;
``estimator`` (WindUKF) reads q, w, v from ``mocap`` (flag ``estimator_mocap``) or the
vehicle, ``imu.accel`` and the motors' rotor speeds. Every generated system —
``Environment.run``, ``ssp/*.ssd`` (:mod:`.repository`) — is these rules applied to
the components present.
"""

import hashlib
import os
from dataclasses import dataclass, replace
from pathlib import Path

from .assembly import assemble
from .components import ComponentDescription, Sensor
from .ports import (
    COMMANDS,
    FLAT_OUTPUTS,
    MOTOR_COMMAND,
    POSITION,
    ROTOR_SPEEDS,
    STATE,
    VEHICLE_OUTPUTS,
    WIND,
    PortGroup,
    fmu_path,
    ports,
    ports_of_fmu,
)
from .wiring import SENSORS, Rule, connect

SCRIPTS = {
    "trajectory": "trajectory",
    "controller": "se3_controller",
    "abstraction": "control_abstraction",
    "motors": "motors",
    "vehicle": "multirotor",
    "wind": "wind",
    "imu": "imu",
    "mocap": "mocap",
    "estimator": "wind_ukf",
}

IMU = Sensor("imu", "imu", "imu_measurements", (("accel_true", ("imu_gt", "accel")), ("gyro_true", ("imu_gt", "gyro"))))
MOCAP = Sensor(
    "mocap", "mocap", "mocap_measurements", tuple((f"{b}_measured", ("mocap_measurements", b)) for b in STATE)
)
DEFAULT_SENSORS = (IMU, MOCAP)
# RotorPy's Environment defaults: Imu noise densities, MotionCapture's mocap_params
IMU_DEFAULTS = {"accel_noise_density": 0.038**2, "gyro_noise_density": 0.01**2}
MOCAP_DEFAULTS = {
    "pos_noise_density": 0.0005,
    "vel_noise_density": 0.0010,
    "att_noise_density": 0.0005,
    "rate_noise_density": 0.0005,
}

RULES = (
    Rule("trajectory", "controller", FLAT_OUTPUTS, target_name="flat_{}", unless=("state_feedback",)),
    Rule("vehicle", "controller", STATE, unless=("mocap_feedback",)),
    Rule("mocap", "controller", STATE, source_name="{}_measured", when=("mocap_feedback",)),
    Rule("controller", "abstraction", COMMANDS),
    Rule("vehicle", "abstraction", STATE),
    # unless the front end carries the command across itself (rotorfmu.learning: the action acts over [t_k, t_k+1])
    Rule("abstraction", "motors", MOTOR_COMMAND, source_name="motor_speeds_command", unless=("carried_command",)),
    Rule("controller", "motors", MOTOR_COMMAND, unless=("abstraction",)),
    Rule("motors", "vehicle", ROTOR_SPEEDS),
    Rule("motors", "controller", ROTOR_SPEEDS, optional=True),  # a state-feedback controller's rotor speeds
    Rule("wind", "vehicle", WIND),
    Rule("vehicle", "wind", POSITION),
    Rule("vehicle", SENSORS, VEHICLE_OUTPUTS),
    Rule("mocap", "estimator", STATE, source_name="{}_measured", when=("estimator_mocap",), optional=True),
    Rule("vehicle", "estimator", STATE, unless=("estimator_mocap",), optional=True),
    Rule("imu", "estimator", PortGroup("accelerometer", ("accel",))),
    Rule("motors", "estimator", ROTOR_SPEEDS),
)


@dataclass(frozen=True)
class Layout:
    """What decides a system's structure: rotor count, low-level loop, controller feedback,
    estimator (``""`` none; ``"mocap"`` or ``"state"``: where the WindUKF reads q, w, v)
    and the sensors."""

    num_rotors: int
    abstraction: bool
    use_mocap: bool
    estimator: str = ""
    sensors: tuple = DEFAULT_SENSORS
    controller: str = SCRIPTS["controller"]  # or "linear_controller": a state feedback about a trim

    @property
    def components(self):
        """Component names in the SSD's order."""
        names = ["trajectory", "controller"] + (["abstraction"] if self.abstraction else [])
        names += ["motors", "vehicle", "wind"] + [s.name for s in self.sensors]
        return names + (["estimator"] if self.estimator else [])

    @property
    def flags(self):
        """The options of :data:`RULES` this layout sets."""
        return _flags(self)

    def scripts(self):
        """``{component: FMU script}``."""
        extra = {s.name: s.fmu for s in self.sensors}
        extra["controller"] = self.controller
        return {c: extra.get(c) or SCRIPTS[c] for c in self.components}


def _flags(layout):
    flags = set()
    if layout.use_mocap:
        flags.add("mocap_feedback")
    if layout.estimator == "mocap":
        flags.add("estimator_mocap")
    if layout.controller != SCRIPTS["controller"]:
        flags.add("state_feedback")  # the controller follows its trim, not the trajectory
    return flags


def system_connections(scripts, flags=(), num_rotors=None, sensors=(), unused_slots=False):
    """:data:`RULES` applied to the components ``{name: FMU script}``; see :func:`rotorfmu.systems.wiring.connect`."""
    return connect(
        RULES, {name: ports(script) for name, script in scripts.items()}, flags, num_rotors, sensors, unused_slots
    )


def connections(layout):
    """The connections of ``layout`` as ``(source, output, target, input)`` tuples."""
    return system_connections(layout.scripts(), _flags(layout), layout.num_rotors, [s.name for s in layout.sensors])


def _records(layout):
    """``[(results key, component, base)]`` in column order."""
    out = [(("state", b), "vehicle", b) for b in ("x", "v", "w", "q")]  # the exit checks read these first
    out.append((("control", "cmd_motor_speeds"), "controller", "cmd_motor_speeds"))
    out.append((("state", "wind"), "wind", "wind"))
    out.append((("state", "rotor_speeds"), "motors", "rotor_speeds"))
    commanded = ports(layout.scripts()["controller"])
    out += [(("control", b), "controller", b) for b in COMMANDS.bases[1:] if commanded.has(b, "output")]
    out += [(("flat", b), "trajectory", b) for b in FLAT_OUTPUTS]
    for sensor in layout.sensors:
        out += [(sensor.destination(b), sensor.name, b) for b in ports(sensor.fmu).bases("output")]
    if layout.estimator:
        out += [
            (("state_estimate", "filter_state"), "estimator", "filter_state"),
            (("state_estimate", "covariance"), "estimator", "covariance_matrix"),
        ]
    return out


def recorded(layout):
    """What a run records, as ``[(key, [component.variable, ...])]`` in column order.

    Keys are ``(group, name)`` pairs of RotorPy's results dict, e.g. ``("state", "x")``.
    """
    scripts = layout.scripts()
    return [
        (key, [f"{component}.{e}" for e in ports(scripts[component]).elements(base, layout.num_rotors)])
        for key, component, base in _records(layout)
    ]


def column_index(layout):
    """``{key: slice}`` into the recorded columns, for the keys of :func:`recorded`."""
    index, start = {}, 0
    for key, names in recorded(layout):
        index[key] = slice(start, start + len(names))
        start += len(names)
    return index


def command_sizes(n):
    """Sizes of the SE3Controller's command outputs for ``n`` rotors."""
    p = ports(SCRIPTS["controller"])
    return {b: len(p.elements(b, n)) for b in COMMANDS}


def fmu_paths(components=None, layout=None):
    """``{component: FMU path}`` for ``components`` (default all of :data:`SCRIPTS`, or of ``layout``),
    each FMU built if missing or out of date (once per process)."""
    scripts = layout.scripts() if layout is not None else SCRIPTS
    wanted = list(scripts) if components is None else list(components)
    return {component: fmu_path(scripts[component]) for component in wanted}


def structure(layout, *, sim_rate=100.0, t_final=10.0, values=None, fmus=None, unused_slots=False):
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
    unused_slots : bool
        Connect the rotor slots above the rotor count too, wherever the FMUs of ``fmus`` both
        have them (see :func:`rotorfmu.systems.wiring.connect`): for a system that leaves
        no input open in other hosts.
    """
    fmus = fmus or fmu_paths(layout.components, layout)
    scripts = layout.scripts()
    components = [ComponentDescription(c, scripts[c], dict((values or {}).get(c) or {})) for c in layout.components]
    names = [n for _, group in recorded(layout) for n in group]
    if unused_slots:
        own = {c: ports_of_fmu(fmus[c]) for c in layout.components}
        links = connect(RULES, own, _flags(layout), layout.num_rotors, [s.name for s in layout.sensors], True)
    else:
        links = connections(layout)
    return assemble(
        components,
        links,
        recorded=names,
        name="rotorfmu_environment",
        system_name="environment",
        description="rotorfmu.Environment: trajectory, SE(3) control, motors, vehicle, wind, IMU, mocap",
        experiment=(0.0, float(t_final), 1.0 / float(sim_rate)),
        fmu_source=lambda d, _: str(Path(fmus[d.name]).resolve()),
    )


_SYSTEMS = {}


def cached_system(layout, sim_rate, t_final, fmus=None):
    """The loaded :class:`~rotorfmu.cosim.system.System` of ``layout`` with the given step and stop time.

    The SSD is written once into ``<cache>/environment/<hash of its text>/system.ssd``
    and loaded once per process and layout. ``fmus`` (``{component: FMU path}``, e.g. the
    native twins of :func:`rotorfmu.native.coverage.native_fmus`) replaces the default
    FMUs of those components.
    """
    from lxml import etree

    from ..cosim.archive import cache_root
    from ..cosim.ssd import to_element
    from ..cosim.system import load_system

    # FMUs rebuilt while the process runs are not picked up: pythonfmu FMUs of one process
    # share sys.modules, so mixing FMUs built from different sources is unsafe.
    key = (layout, tuple(sorted((c, str(p)) for c, p in fmus.items()))) if fmus else layout
    system = _SYSTEMS.get(key)
    if system is None:
        paths = {**fmu_paths(layout.components, layout), **fmus} if fmus else None
        text = etree.tostring(
            to_element(structure(layout, fmus=paths)), xml_declaration=True, encoding="UTF-8", pretty_print=True
        )
        path = cache_root() / "environment" / hashlib.sha256(text).hexdigest()[:20] / "system.ssd"
        if not path.is_file():
            path.parent.mkdir(parents=True, exist_ok=True)
            partial = path.with_name(f".system.{os.getpid()}.partial")
            partial.write_bytes(text)
            partial.replace(path)
        system = _SYSTEMS[key] = load_system(path, step_size=0.01, stop_time=10.0)
    return replace(system, step_size=1.0 / float(sim_rate), stop_time=float(t_final))
