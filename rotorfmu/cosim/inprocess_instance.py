"""The master's handle on an in-process component: :class:`~rotorfmu.cosim.fmu.FmuInstance`'s interface.

The master drives every component through the same precompiled calls,
``function(c, vrs, n, values) -> status``. For an FMU they are ctypes function pointers
taking addresses; here they are Python functions taking the master's numpy arrays,
which call the object's hooks (:mod:`rotorfmu.cosim.inprocess`) and turn an exception
into the status fmi2Error, so a failing hook fails the run like a failing FMU does,
naming the component, the hook and what it raised.
"""

import collections

import numpy as np

from ..errors import UserError
from .fmu import ERROR, OK, WARNING, FmuCallError

HOOKS = ("set_values", "get_values", "enter_initialization", "exit_initialization", "do_step")
_NUMERIC = ("Real", "Integer", "Boolean")


def check_component(name, obj, model_description):
    """Refuse an object that cannot stand in for the FMU of component ``name``.

    It must have the hooks of :class:`~rotorfmu.cosim.inprocess.InProcessComponent`, and
    its model description (if it carries one) must give every variable of the FMU's the
    same value reference and type.
    """
    missing = [hook for hook in HOOKS if not callable(getattr(obj, hook, None))]
    if missing:
        raise UserError(
            f"components[{name!r}]: {type(obj).__name__} has no {', '.join(missing)} "
            "(see rotorfmu.cosim.inprocess.InProcessComponent)"
        )
    own = getattr(obj, "model_description", None)
    if own is None or own is model_description:
        return
    theirs = {v.name: v for v in own.modelVariables}
    for v in model_description.modelVariables:
        other = theirs.get(v.name)
        if other is None or (other.valueReference, other.type) != (v.valueReference, v.type):
            found = "missing" if other is None else f"{other.type} with value reference {other.valueReference}"
            raise UserError(
                f"components[{name!r}]: {type(obj).__name__}'s variable {v.name!r} is {found}, "
                f"but the FMU's is {v.type} with value reference {v.valueReference}"
            )


class InProcessInstance:
    """An in-process component ``obj`` as the master's instance called ``name``.

    Parameters
    ----------
    name : str
        The component's name (in messages).
    obj : InProcessComponent or an object with its hooks
    model_description : fmpy.model_description.ModelDescription
        The description of the FMU it replaces (the wiring was checked against it).
    """

    def __init__(self, name, obj, model_description):
        check_component(name, obj, model_description)
        self.name = name
        self.obj = obj
        self.model_description = model_description
        self.messages = collections.deque(maxlen=200)
        self.component = None
        self.c = None
        self.fatal = False
        self.errored = False
        self._error = None  # (hook, exception) of the last hook that raised
        self.f = {"fmi2DoStep": self._do_step}
        for type_ in _NUMERIC:
            self.f["fmi2Get" + type_] = self._getter(type_)
            self.f["fmi2Set" + type_] = self._setter(type_)

    # -- the precompiled calls -------------------------------------------------------
    def _raised(self, hook, error):
        self._error = (hook, error)
        self.messages.append((ERROR, "exception", f"{type(error).__name__}: {error}"))
        return ERROR

    def _getter(self, type_):
        get_values = self.obj.get_values

        def get(c, vrs, n, values):
            try:
                values[:] = get_values(type_, vrs)
            except Exception as error:
                return self._raised("get_values", error)
            return OK

        return get

    def _setter(self, type_):
        set_values = self.obj.set_values
        boolean = type_ == "Boolean"

        def set_(c, vrs, n, values):
            try:
                given = values.tolist()
                set_values(type_, vrs, [bool(v) for v in given] if boolean else given)
            except Exception as error:
                return self._raised("set_values", error)
            return OK

        return set_

    def _do_step(self, c, t, h, no_set_state_prior):
        try:
            self.obj.do_step(t, h)
        except Exception as error:
            return self._raised("do_step", error)
        return OK

    @staticmethod
    def vr_argument(vrs):
        """Value references are passed to the functions of :attr:`f` as a tuple of ints."""
        return tuple(int(vr) for vr in vrs)

    @staticmethod
    def values_argument(values):
        """Values are passed as the master's array itself (a getter writes into it)."""
        return values

    # -- FmuInstance's interface -----------------------------------------------------
    def check(self, status, function, time=None):
        """Raise :class:`FmuCallError` for a hook that raised (or a status worse than warning)."""
        if status > WARNING:
            self.errored = True
            hook, error = self._error or (function, None)
            self._error = None
            text = str(error) if error is not None else self.last_message()
            raise FmuCallError(self.name, hook, status, time, text, exception=error)

    def last_message(self, min_status=WARNING):
        """The text of the last exception a hook raised, or ''."""
        for status, _, text in reversed(self.messages):
            if status >= min_status:
                return text
        return ""

    def _call(self, hook, *args, time=None):
        try:
            return getattr(self.obj, hook)(*args)
        except Exception as error:
            self.check(self._raised(hook, error), hook, time)

    def instantiate(self):
        """Nothing to load: the object exists already."""
        self.component = self.obj
        self.c = 0

    def setup_experiment(self, start_time, stop_time=None):
        """``enter_initialization(start_time)``."""
        self._call("enter_initialization", start_time, time=start_time)

    def exit_initialization_mode(self, time=None):
        """``exit_initialization()``."""
        self._call("exit_initialization", time=time)

    def set(self, type_, vrs, values, time=None):
        """``set_values(type_, vrs, values)`` with Python ints and values."""
        if type_ == "Boolean":
            values = [bool(v) for v in values]
        self._call("set_values", type_, [int(vr) for vr in vrs], list(values), time=time)

    def get(self, type_, vrs, time=None):
        """``get_values(type_, vrs)`` as an array."""
        values = self._call("get_values", type_, [int(vr) for vr in vrs], time=time)
        return np.asarray(values, dtype=np.float64 if type_ == "Real" else np.int32)

    @property
    def can_save_state(self):
        """Whether the object has ``get_state`` and ``set_state``."""
        return callable(getattr(self.obj, "get_state", None)) and callable(getattr(self.obj, "set_state", None))

    def get_state(self):
        """``get_state()``: whatever the object returns."""
        return self._call("get_state")

    def set_state(self, state):
        """``set_state(state)``."""
        self._call("set_state", state)

    def free_state(self, state):
        """Nothing to free: the state is a Python object."""

    def close(self, terminate=True):
        """``close()`` once; never raises (a failing close must not hide the run's own error)."""
        if self.component is None:
            return
        self.component = None
        close = getattr(self.obj, "close", None)
        if callable(close):
            try:
                close()
            except Exception:
                pass
