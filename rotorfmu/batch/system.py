"""One vehicle of a batch as an FMU system: SE(3) control, [control abstraction], motors, vehicle.

::

    reference --> controller (SE3Controller) -> [abstraction (ControlAbstraction)] -> motors -> vehicle
                      ^ x, v, q, w  <------------------------------------------------------ vehicle
    wind ------------------------------------------------------------------------------> vehicle

The quadrotor's wiring rules (:data:`rotorfmu.systems.quadrotor.RULES`) over these
components. The controller's flat-output inputs (``flat_x[1]`` ...) and the vehicle's
``wind`` are not connected: the batch computes them for every vehicle at once (the
trajectory's and the wind's ``update``) and the fleet sets them before each step
(:class:`rotorfmu.cosim.fleet.Fleet`). Without a controller (:func:`plant_system`) the
command goes straight into the abstraction or the motors.
"""

import hashlib
import os
from dataclasses import replace

from lxml import etree

from ..cosim.archive import cache_root
from ..cosim.ssd import to_element
from ..cosim.system import load_system
from ..models.trajectories import FLAT_LAYOUT
from ..systems.assembly import assemble
from ..systems.components import ComponentDescription
from ..systems.quadrotor import SCRIPTS, fmu_paths, system_connections

FLAT = tuple((name, n) for name, n, _ in FLAT_LAYOUT)  # the controller's flat-output inputs, in order
STATE = (("x", 3), ("v", 3), ("q", 4), ("w", 3))
COMMANDS = ("cmd_motor_speeds", "cmd_motor_thrusts", "cmd_thrust", "cmd_moment", "cmd_q", "cmd_w", "cmd_v", "cmd_acc")
COMMAND_SIZES = {"cmd_thrust": 1, "cmd_moment": 3, "cmd_q": 4, "cmd_w": 3, "cmd_v": 3, "cmd_acc": 3}


SCALARS = {name for name, n in FLAT if n == 1} | {"cmd_thrust"}


def elements(name, n):
    """``[name[1], ..., name[n]]``, or ``[name]`` for a scalar (n = 1 and not a vector by nature)."""
    return [name] if n == 1 and name in SCALARS else [f"{name}[{i}]" for i in range(1, n + 1)]


def command_size(name, num_rotors):
    """How many values command ``name`` has for ``num_rotors``."""
    return COMMAND_SIZES.get(name, num_rotors)


def flat_inputs():
    """The controller's flat-output inputs, in the fleet's input order."""
    return [f"controller.flat_{e}" for name, n in FLAT for e in elements(name, n)]


def wind_inputs():
    """The vehicle's wind inputs."""
    return [f"vehicle.wind[{i}]" for i in (1, 2, 3)]


def state_outputs():
    """x, v, q, w of the vehicle, then its v_dot and w_dot (for the IMU)."""
    names = [f"vehicle.{e}" for name, n in STATE for e in elements(name, n)]
    return names + [f"vehicle.{name}[{i}]" for name in ("v_dot", "w_dot") for i in (1, 2, 3)]


def rotor_outputs(num_rotors):
    """The motors' rotor speeds."""
    return [f"motors.rotor_speeds[{i}]" for i in range(1, num_rotors + 1)]


def command_outputs(num_rotors):
    """Every command of the SE3Controller, in :data:`COMMANDS` order."""
    return [f"controller.{e}" for name in COMMANDS for e in elements(name, command_size(name, num_rotors))]


def command_inputs(command, num_rotors, abstraction=True):
    """The inputs of command ``command`` (``cmd_thrust``, ``cmd_w``, ...): the abstraction's, or the motors'."""
    target = "abstraction" if abstraction else "motors"
    return [f"{target}.{e}" for e in elements(command, command_size(command, num_rotors))]


def _components(controller, abstraction):
    names = (["controller"] if controller else []) + (["abstraction"] if abstraction else [])
    return names + ["motors", "vehicle"]


def cached_system(kind, components, num_rotors, flags, recorded, description, native):
    """The loaded :class:`~rotorfmu.cosim.system.System` of quadrotor ``components`` (SSD written once, cached).

    The components (:data:`rotorfmu.systems.quadrotor.SCRIPTS` names) are wired by the
    quadrotor's rules (:func:`rotorfmu.systems.quadrotor.system_connections` with ``flags``);
    the SSD goes to ``<cache>/<kind>/<hash>/system.ssd``. Shared by the batch and the learning
    environment (:mod:`rotorfmu.learning.system`).

    Parameters
    ----------
    kind : str
        The system's name (``"batch"``, ``"learning"``) and cache folder.
    components : sequence of str
    num_rotors : int
    flags : set of str
        Wiring flags (e.g. ``carried_command``: the abstraction's command is carried to the
        motors by the caller).
    recorded : list of str
        ``component.variable`` outputs the master records.
    description : str
    native : bool
        The native C FMUs (:mod:`rotorfmu.native`, built on demand), else the pythonfmu ones.
    """
    scripts = {c: SCRIPTS[c] for c in components}
    fmus = fmu_paths(list(components))
    if native:
        from ..native.coverage import native_fmus

        fmus.update(native_fmus(scripts, {}))
    structure = assemble(
        [ComponentDescription(c, s) for c, s in scripts.items()],
        system_connections(scripts, set(flags), num_rotors),
        recorded=recorded,
        name=f"rotorfmu_{kind}",
        system_name=kind,
        description=description,
        experiment=(0.0, 10.0, 0.01),
        fmu_source=lambda d, _: str(fmus[d.name].resolve()),
    )
    text = etree.tostring(to_element(structure), xml_declaration=True, encoding="UTF-8", pretty_print=True)
    path = cache_root() / kind / hashlib.sha256(text).hexdigest()[:20] / "system.ssd"
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.with_name(f".system.{os.getpid()}.partial")
        partial.write_bytes(text)
        partial.replace(path)
    return load_system(path, step_size=0.01, stop_time=10.0)


_SYSTEMS = {}


def batch_system(num_rotors, abstraction, t_step, controller=True, native=True):
    """The loaded :class:`~rotorfmu.cosim.system.System` of one batch vehicle (SSD written once into the cache).

    Parameters
    ----------
    num_rotors : int
    abstraction : bool
        Whether the command goes through the ControlAbstraction FMU (anything but motor speeds).
    t_step : float
        The communication step, s.
    controller : bool
        With the SE3Controller (``simulate_batch``); without, the command is an input
        (the vectorised environment).
    native : bool
        The native C FMUs (:mod:`rotorfmu.native`, built on demand), else the pythonfmu ones.
    """
    key = (num_rotors, bool(abstraction), bool(controller), bool(native))
    system = _SYSTEMS.get(key)
    if system is None:
        exposed = state_outputs() + rotor_outputs(num_rotors)
        if controller:
            exposed += command_outputs(num_rotors)
        # without a controller the command is set from outside, the abstraction's carried to the motors
        flags = set() if controller else {"carried_command"}
        description = "rotorfmu.simulate.simulate_batch: one vehicle of a batch"
        components = _components(controller, abstraction)
        system = _SYSTEMS[key] = cached_system("batch", components, num_rotors, flags, exposed, description, native)
    return replace(system, step_size=float(t_step), stop_time=1e9)
