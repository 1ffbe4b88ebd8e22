"""User-written RotorPy components, hosted in the master's process in place of rotorfmu's FMUs.

RotorPy's templates invite users to write their own controller, trajectory and wind
profile. Any object with the template's method runs in an :class:`~rotorfmu.Environment`
unchanged, as the component of the same name, with the ports of the FMU it replaces
(so the wiring, the recorded variables and the exported SSD stay the same):

==============  ==========================================  ==========================
component       the object's method                         replaces the FMU
==============  ==========================================  ==========================
``trajectory``  ``update(t)`` -> flat outputs dict          Trajectory
``controller``  ``update(t, state, flat_output)`` -> dict   SE3Controller
``wind``        ``update(t, position)`` -> (3,) world wind  Wind
==============  ==========================================  ==========================

Calls follow RotorPy's loop: at each communication point t_k the trajectory is asked
for ``update(t_k)``, the controller for ``update(t_k, state_k, flat_k)`` (the command at
t_k sees the state at t_k) and held over the step; the wind is asked once per step, as
``update(t_k + lead_time, x_k)`` (RotorPy's timing is ``lead_time`` = 1/sim_rate, after
a first call ``update(0, x_0)`` as RotorPy makes). Each object is called once per point,
and not in the master's initialisation mode (where the other components' outputs are not
yet those of t_0; the outputs keep their start values there): a stateful object (an
integrator, a filter, a gust generator) sees RotorPy's sequence of calls. A RotorPy-style
estimator (``step(...)``) runs in-process too, before the controller at each point
(:mod:`rotorfmu.estimators.online`). A controller's command dict may hold only the keys the vehicle's control
abstraction needs; the others read 0.

The adapters are :class:`rotorfmu.cosim.inprocess.InProcessComponent` subclasses; build
one with :func:`adapter`.
"""

import math

import numpy as np

from ..cosim.inprocess import InProcessComponent
from ..errors import UserError

FLAT_VECTORS = ("x", "x_dot", "x_ddot", "x_dddot", "x_ddddot")
FLAT_SCALARS = ("yaw", "yaw_dot", "yaw_ddot")
STATE = (("x", 3), ("v", 3), ("q", 4), ("w", 3))
COMMANDS = (
    ("cmd_motor_speeds", None),
    ("cmd_motor_thrusts", None),
    ("cmd_thrust", 1),
    ("cmd_moment", 3),
    ("cmd_q", 4),
    ("cmd_w", 3),
    ("cmd_v", 3),
    ("cmd_acc", 3),
)
TEMPLATES = {"trajectory": "update(t)", "controller": "update(t, state, flat_output)", "wind": "update(t, position)"}


def _name(obj):
    return f"{type(obj).__module__}.{type(obj).__name__}"


class _Adapter(InProcessComponent):
    """Common part: the user's object, vectors by name, one call per distinct input."""

    component = ""

    def __init__(self, model_description, obj):
        super().__init__(model_description)
        self.obj = obj
        self._key = None
        self._cached = None

    def enter_initialization(self, start_time):
        super().enter_initialization(start_time)
        self._initializing = True

    def exit_initialization(self):
        self._initializing = False
        self._dirty = True

    def get_values(self, type_, vrs):
        """The outputs; in initialisation mode their start values: RotorPy first calls its objects at t_0,
        once, with every input of t_0 (the master reads all outputs again after initialisation)."""
        if getattr(self, "_initializing", False):
            return [self._values[(type_, int(vr))] for vr in vrs]
        return super().get_values(type_, vrs)

    def vector(self, name, n):
        """Inputs or outputs ``name[1] .. name[n]`` as an array."""
        return np.array([self.get(f"{name}[{i}]") for i in range(1, n + 1)], dtype=float)

    def write(self, name, value, n):
        """Write ``value`` (n numbers, or one for n = 1) to the outputs ``name[1..n]`` (``name`` for n = 1)."""
        flat = np.ravel(np.asarray(value, dtype=float))
        if flat.size != n:
            raise UserError(
                f"{self.component} {_name(self.obj)}: {name!r} has {flat.size} values, "
                f"the {self.component} port takes {n}"
            )
        if name in self.variables:
            self.set(name, float(flat[0]))
            return
        for i in range(n):
            self.set(f"{name}[{i + 1}]", float(flat[i]))

    def once(self, key, call):
        """``call()`` the first time for ``key`` (time and inputs), its cached result after."""
        if key != self._key:
            self._cached, self._key = call(), key
        return self._cached

    def returned(self, value, what):
        if not isinstance(value, dict):
            raise UserError(
                f"{self.component} {_name(self.obj)}: {what} returned {type(value).__name__}, expected a dict"
            )
        return value


class TrajectoryAdapter(_Adapter):
    """A trajectory object (``update(t)`` -> RotorPy's flat output dict) as the ``trajectory`` component."""

    component = "trajectory"

    def compute_outputs(self, t):
        flat = self.once(t, lambda: self.returned(self.obj.update(t), "update(t)"))
        for key in FLAT_VECTORS:
            self.write(key, flat.get(key, np.zeros(3)), 3)
        for key in FLAT_SCALARS:
            self.write(key, flat.get(key, 0.0), 1)


class ControllerAdapter(_Adapter):
    """A controller object (``update(t, state, flat_output)`` -> command dict) as the ``controller`` component.

    Attributes
    ----------
    keys : set
        The keys the controller's commands carried (RotorPy's ``results['control']`` keys).
    """

    component = "controller"

    def __init__(self, model_description, obj, num_rotors):
        super().__init__(model_description, obj)
        self.num_rotors = int(num_rotors)
        self.keys = set()

    def compute_outputs(self, t):
        state = {name: self.vector(name, n) for name, n in STATE}
        flat = {key: self.vector(f"flat_{key}", 3) for key in FLAT_VECTORS if f"flat_{key}[1]" in self.variables}
        flat.update({key: self.get(f"flat_{key}") for key in FLAT_SCALARS if f"flat_{key}" in self.variables})
        key = (
            t,
            tuple(np.concatenate(list(state.values()))),
            tuple(np.concatenate([np.ravel(v) for v in flat.values()])),
        )
        command = self.once(
            key, lambda: self.returned(self.obj.update(t, state, flat), "update(t, state, flat_output)")
        )
        self.keys.update(k for k, _ in COMMANDS if k in command)
        for name, size in COMMANDS:
            n = self.num_rotors if size is None else size
            self.write(name, command.get(name, np.zeros(n)), n)
            if size is None and n < 8:  # unused rotor slots of the FMU's ports
                for i in range(n + 1, 9):
                    if f"{name}[{i}]" in self.variables:
                        self.set(f"{name}[{i}]", 0.0)


class WindAdapter(_Adapter):
    """A wind object (``update(t, position)`` -> world wind (3,)) as the ``wind`` component.

    The ``lead_time`` parameter (s) is the Wind FMU's: the profile is asked for
    ``update(t_k + lead_time, x_k)``. With a lead time (RotorPy's timing) the first point
    also makes RotorPy's initial call ``update(0, x_0)``, whose value RotorPy overwrites.
    """

    component = "wind"

    def initialize(self, start_time):
        self._first = True

    def compute_outputs(self, t):
        x = self.vector("x", 3)
        lead = float(self.get("lead_time")) if "lead_time" in self.variables else 0.0

        def call():
            if self._first and lead > 0:
                self.obj.update(t, x.copy())
            self._first = False
            return self.obj.update(t + lead, x.copy())

        wind = self.once((t, tuple(x)), call)
        wind = np.ravel(np.asarray(wind, dtype=float))
        if wind.size != 3 or not all(math.isfinite(w) for w in wind):
            raise UserError(f"wind {_name(self.obj)}: update(t, position) returned {wind!r}, expected 3 finite numbers")
        self.write("wind", wind, 3)


def is_user_component(obj, component):
    """True if ``obj`` is a user-written ``component`` (it has the template's ``update`` and is not
    one of rotorfmu's FMU descriptions)."""
    if getattr(obj, "component", None) == component and hasattr(obj, "fmu_parameters"):
        return False
    return callable(getattr(obj, "update", None))


def adapter(component, model_description, obj, num_rotors=4):
    """The in-process component hosting ``obj`` as ``component`` (``trajectory``, ``controller`` or ``wind``).

    Parameters
    ----------
    component : str
    model_description : fmpy.model_description.ModelDescription
        The description of the FMU the object replaces (its ports).
    obj : object
        Has the template's ``update`` method (see the module text).
    num_rotors : int
        The vehicle's rotor count (the controller's motor commands).

    Raises
    ------
    UserError
        If ``component`` is not one of them or ``obj`` lacks ``update``.
    """
    if component not in TEMPLATES:
        raise UserError(f"user-written component {component!r}: expected one of {', '.join(TEMPLATES)}")
    if not callable(getattr(obj, "update", None)):
        raise UserError(f"{component} {_name(obj)}: has no method {TEMPLATES[component]}")
    if component == "controller":
        return ControllerAdapter(model_description, obj, num_rotors)
    return {"trajectory": TrajectoryAdapter, "wind": WindAdapter}[component](model_description, obj)


__all__ = ["TrajectoryAdapter", "ControllerAdapter", "WindAdapter", "adapter", "is_user_component"]
