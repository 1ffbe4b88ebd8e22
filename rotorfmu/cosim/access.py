"""Many variables of a running master read or written at once: one FMI call per component and type.

``Master.get`` and ``Master.set`` look a name up, check and convert one value and make
one foreign call each. An :class:`Accessor` does the look-up and the checks of its
names once; then each :meth:`~Accessor.get` or :meth:`~Accessor.set` makes one
``fmi2Get*``/``fmi2Set*`` call per component and variable type, with value-reference
arrays, as the master's own stepping does.
"""

import numpy as np

from ..errors import UserError
from .fmu import DTYPE, WARNING
from .system import INTEGER_RANGE, SETTABLE


class _Group:
    """The variables of one type of one component among an accessor's names."""

    def __init__(self, rt, type_, members):
        instance = rt.instance
        self.instance = instance
        self.type = type_
        self.keys = [key for _, key, _ in members]
        self.positions = np.array([i for i, _, _ in members], dtype=np.intp)
        self.vr = np.array([v.valueReference for _, _, v in members], dtype=np.uint32)
        self.values = np.zeros(len(members), dtype=DTYPE[type_])
        self.n = len(members)
        self.get_name, self.set_name = "fmi2Get" + type_, "fmi2Set" + type_
        self.get_function, self.set_function = instance.f[self.get_name], instance.f[self.set_name]
        self.c = instance.c
        self.vr_argument = instance.vr_argument(self.vr)
        self.values_argument = instance.values_argument(self.values)
        # the master's buffers of connected inputs hold what it sets at the next visit
        self.mirrors = []
        for b in rt.inputs:
            if b.type != type_:
                continue
            pairs = [(b.index[v.name], j) for j, (_, _, v) in enumerate(members) if v.name in b.index]
            if pairs:
                self.mirrors.append(
                    (b.values, np.array([d for d, _ in pairs], np.intp), np.array([j for _, j in pairs], np.intp))
                )


class Accessor:
    """``"component.variable"`` names of a :class:`~rotorfmu.cosim.master.Master`, got and set as one array.

    Made by :meth:`Master.accessor <rotorfmu.cosim.master.Master.accessor>` (which keeps
    it). Real, Integer and Boolean variables may be mixed; values are float arrays in the
    order of :attr:`keys` (Booleans as 0 and 1).

    Parameters
    ----------
    master : Master
        An initialised master.
    keys : sequence of str
        The names, each at most once.
    """

    def __init__(self, master, keys):
        self.master = master
        self.keys = tuple(keys)
        if len(set(self.keys)) != len(self.keys):
            twice = next(k for k in self.keys if self.keys.count(k) > 1)
            raise UserError(f"accessor: {twice} is named twice")
        self.n = len(self.keys)
        members, self._unsettable = {}, None
        for i, key in enumerate(self.keys):
            rt, v = master._lookup(key)
            if v.type not in DTYPE:
                raise UserError(f"{key}: {v.type} variables cannot be got or set as numbers")
            if self._unsettable is None and v.causality not in SETTABLE:
                self._unsettable = f"{key} is a {v.causality}, not an input or parameter"
            members.setdefault((rt.name, v.type), (rt, []))[1].append((i, key, v))
        self._groups = [_Group(rt, type_, group) for (_, type_), (rt, group) in members.items()]

    def _live(self, group):
        if group.instance.component is None:
            raise UserError(f"component {group.instance.name!r} is closed")

    def get(self):
        """The current values, read from the components (one call per component and type), a float array."""
        out = np.empty(self.n)
        warning = WARNING
        for g in self._groups:
            if g.instance.component is None:
                self._live(g)
            status = g.get_function(g.c, g.vr_argument, g.n, g.values_argument)
            if status > warning:
                g.instance.check(status, g.get_name, self.master.time)
            out[g.positions] = g.values
        return out

    def set(self, values):
        """Set the variables to ``values`` (in :attr:`keys` order), one call per component and type.

        Inputs and parameters only; Real values must be finite, Integer ones whole
        numbers in the C int range, Boolean ones 0 or 1. A connected input is
        overwritten at its component's next visit, as with :meth:`Master.set`.
        """
        if self._unsettable is not None:
            raise UserError(self._unsettable)
        try:
            values = np.asarray(values, dtype=np.float64)
        except (TypeError, ValueError):
            raise UserError(f"accessor of {', '.join(self.keys)}: values are not numbers") from None
        if values.shape != (self.n,):
            raise UserError(f"accessor of {self.n} variables: {values.size} values given (shape {values.shape})")
        if not np.isfinite(values).all():
            i = int(np.flatnonzero(~np.isfinite(values))[0])
            raise UserError(f"{self.keys[i]}: {float(values[i])!r} is not a finite number")
        warning = WARNING
        for g in self._groups:
            if g.instance.component is None:
                self._live(g)
            mine = values[g.positions]
            if g.type != "Real":
                self._check_whole(g, mine)
            g.values[:] = mine
            for dst, dsel, ssel in g.mirrors:
                dst[dsel] = g.values[ssel]
            status = g.set_function(g.c, g.vr_argument, g.n, g.values_argument)
            if status > warning:
                g.instance.check(status, g.set_name, self.master.time)

    @staticmethod
    def _check_whole(group, values):
        low, high = (0, 1) if group.type == "Boolean" else INTEGER_RANGE
        bad = (values != np.round(values)) | (values < low) | (values > high)
        if bad.any():
            j = int(np.flatnonzero(bad)[0])
            what = "a Boolean (0 or 1)" if group.type == "Boolean" else f"an integer in {low} .. {high}"
            raise UserError(f"{group.keys[j]}: {float(values[j])!r} is not {what}")
