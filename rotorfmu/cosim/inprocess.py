"""Components hosted in the master's own process, standing in for an FMU with the same ports.

A system (``.ssd``) names an FMU for every component. An :class:`InProcessComponent`
takes that component's place at run time: it has the FMU's model description (so the
wiring, the variable names, the value references, the units and the start values are
the FMU's own) and answers the calls the master makes of an FMU instance, in Python.
That is how a user-written RotorPy controller, trajectory, wind profile or estimator
runs inside a system: ``Master(system, components={"controller": obj})``.

The call sequence is the FMU's: values of parameters and start values are set, then
:meth:`~InProcessComponent.enter_initialization`, inputs set / outputs read,
:meth:`~InProcessComponent.exit_initialization`, then per communication point inputs
set / outputs read and :meth:`~InProcessComponent.do_step`. Outputs must be valid for the
inputs last set (a feedthrough output is recomputed from them, as in rotorfmu's FMUs).
An exception raised by a hook fails the run like an FMU's fmi2Error, naming the
component.
"""

import copy

TYPES = ("Real", "Integer", "Boolean", "String")


class InProcessComponent:
    """Base class of an in-process component: values keyed on value reference and type.

    Parameters
    ----------
    model_description : fmpy.model_description.ModelDescription
        The description of the FMU this component stands in for (its ports).

    Notes
    -----
    Subclasses override :meth:`compute_outputs` (outputs from the current inputs and
    state at time ``t``) and :meth:`advance` (the state from ``t`` to ``t + h``); they
    read and write values by name with :meth:`get` and :meth:`set`.
    """

    def __init__(self, model_description):
        self.model_description = model_description
        self.variables = {v.name: v for v in model_description.modelVariables}
        self._values = {}
        for v in model_description.modelVariables:
            self._values[(v.type, v.valueReference)] = _start(v)
        self.time = None
        self._dirty = True

    # -- what the master calls -------------------------------------------------------
    def set_values(self, type_, vrs, values):
        """Set the variables of type ``type_`` with value references ``vrs`` to ``values``."""
        for vr, value in zip(vrs, values):
            self._values[(type_, int(vr))] = value
        self._dirty = True

    def get_values(self, type_, vrs):
        """The values of the variables ``vrs`` of type ``type_``, outputs brought up to date."""
        if self._dirty and self.time is not None:
            self.compute_outputs(self.time)
            self._dirty = False
        return [self._values[(type_, int(vr))] for vr in vrs]

    def enter_initialization(self, start_time):
        """Start the experiment at ``start_time`` (after parameters and start values are set)."""
        self.time = start_time
        self.initialize(start_time)
        self._dirty = True

    def exit_initialization(self):
        """Leave initialisation: parameters are final from here on."""

    def do_step(self, t, h):
        """Advance from ``t`` to ``t + h`` with the inputs held."""
        self.advance(t, h)
        self.time = t + h
        self._dirty = True

    def get_state(self):
        """A deep copy of the component (values and whatever the subclass holds)."""
        return copy.deepcopy(self.__dict__)

    def set_state(self, state):
        """Restore a state from :meth:`get_state`."""
        self.__dict__.update(copy.deepcopy(state))

    def close(self):
        """Release what the component holds (nothing by default)."""

    # -- what a subclass writes --------------------------------------------------------
    def initialize(self, start_time):
        """Set up at ``start_time``; parameters can be read with :meth:`get`."""

    def compute_outputs(self, t):
        """Write the outputs for the current inputs at time ``t`` (with :meth:`set`)."""

    def advance(self, t, h):
        """Move the internal state from ``t`` to ``t + h``."""

    # -- by name ---------------------------------------------------------------------------
    def get(self, name):
        """The current value of the variable ``name`` (no output update)."""
        v = self.variables[name]
        return self._values[(v.type, v.valueReference)]

    def set(self, name, value):
        """Write the variable ``name`` (typically an output, from a hook)."""
        v = self.variables[name]
        self._values[(v.type, v.valueReference)] = value


def _start(variable):
    start = variable.start
    if variable.type == "Real":
        return float(start) if start is not None else 0.0
    if variable.type in ("Integer", "Enumeration"):
        return int(start) if start is not None else 0
    if variable.type == "Boolean":
        return start in (True, "true", "1", 1)
    return start or ""
