"""The learning environment's FMU system: the vehicle, its motors, the control abstraction and the wind.

::

    abstraction (ControlAbstraction)  . . .  motors (Motors) -> vehicle (Multirotor) <-> wind (Wind)
          ^ x, v, q, w  <--------------------------------------- vehicle

The abstraction's command inputs (``cmd_thrust``, ``cmd_w[1]``, ...) are the action;
its output ``motor_speeds_command`` is not connected to the motors: the environment
carries it across after setting the action (dotted), so that an action taken at t_k
acts over [t_k, t_k+1], as in RotorPy, rather than one step later.
"""

from dataclasses import replace

from ..batch.system import cached_system
from ..models.checks import MAX_ROTORS
from ..systems.quadrotor import SCRIPTS, system_connections

COMPONENTS = ("abstraction", "motors", "vehicle", "wind")
COMMANDS = {
    "cmd_motor_speeds": None,
    "cmd_motor_thrusts": None,
    "cmd_thrust": 1,
    "cmd_moment": 3,
    "cmd_q": 4,
    "cmd_w": 3,
    "cmd_v": 3,
    "cmd_acc": 3,
}


def _vec(name, n):
    return [f"{name}[{i}]" for i in range(1, n + 1)]


def command_inputs(name, n):
    """The abstraction's input names of command ``name`` for ``n`` rotors."""
    size = COMMANDS[name] or n
    return [name] if size == 1 and name == "cmd_thrust" else _vec(name, size)


def connections(n):
    """The links ``(source, output, target, input)`` of the system for ``n`` rotors.

    The quadrotor's wiring rules (:data:`rotorfmu.systems.quadrotor.RULES`) over these
    components, with the motor command carried by the environment (flag ``carried_command``).
    """
    return system_connections(_scripts(), {"carried_command"}, n)


def _scripts():
    return {c: SCRIPTS[c] for c in COMPONENTS}


def recorded(n):
    """The recorded outputs, in column order: x, v, q, w (the observation), wind, rotor speeds."""
    names = [f"vehicle.{v}" for name, size in (("x", 3), ("v", 3), ("q", 4), ("w", 3)) for v in _vec(name, size)]
    names += [f"wind.{v}" for v in _vec("wind", 3)]
    return names + [f"motors.{v}" for v in _vec("rotor_speeds", n)]


_SYSTEMS = {}


def learning_system(num_rotors, sim_rate, max_time, native=False):
    """The loaded :class:`~rotorfmu.cosim.system.System` for ``num_rotors`` (SSD written once into the cache).

    With ``native``, the components run on their native C twins (:mod:`rotorfmu.native`,
    built on demand) instead of the pythonfmu FMUs.
    """
    if not 1 <= num_rotors <= MAX_ROTORS:
        raise ValueError(f"num_rotors = {num_rotors} outside 1 .. {MAX_ROTORS}")
    system = _SYSTEMS.get((num_rotors, native))
    if system is None:
        exposed = recorded(num_rotors) + [
            f"abstraction.{v}" for name in COMMANDS for v in command_inputs(name, num_rotors)
        ]
        exposed += [f"abstraction.{v}" for v in _vec("motor_speeds_command", num_rotors)]
        exposed += [f"motors.{v}" for v in _vec("cmd_motor_speeds", num_rotors)]
        description = "rotorfmu.learning.QuadrotorEnv: control abstraction, motors, vehicle, wind"
        flags = {"carried_command"}
        system = cached_system("learning", COMPONENTS, num_rotors, flags, exposed, description, native)
        _SYSTEMS[(num_rotors, native)] = system
    return replace(system, step_size=1.0 / float(sim_rate), stop_time=float(max_time))
