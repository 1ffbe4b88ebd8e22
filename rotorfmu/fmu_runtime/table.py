"""The declarative variable table of an FMU.

An FMU lists its variables once, in order; the position in the list is the value
reference. Vectors and matrices are scalarised with structured names (``x[1]`` ..
``x[3]``, ``rotor_pos[i,j]`` row by row) and stay contiguous, so a model reads a whole
vector as one slice of the value list::

    VARIABLES = [
        real("mass", PARAMETER, "vehicle mass", "kg", start=0.03),
        *vector(real, "rotor_speeds", 8, INPUT, "rotor speed", "rad/s"),
        *vector(real, "v_dot", 3, OUTPUT, "acceleration", "m/s2", depends=("rotor_speeds",)),
    ]

``depends`` names the inputs an output depends on directly (feedthrough), either by
base name (every element) or element by element. Outputs without it depend on the
state only.

Parameters and inputs may declare bounds: ``min``/``max`` (inclusive) or ``above``/``below``
(strict), e.g. ``real("mass", ..., above=0.0)``. The runtime enforces them at
exitInitializationMode with the message of :mod:`rotorfmu.models.checks`
(``mass = -1.0 violates mass > 0``), and the model description declares them as
``min``/``max`` (a strict bound is said in the variable's description), so what tools
are told and what the FMU refuses are one declaration.
"""

import re

PARAMETER = "parameter"
INPUT = "input"
OUTPUT = "output"
LOCAL = "local"

REAL = "Real"
INTEGER = "Integer"
BOOLEAN = "Boolean"

_CAUSALITIES = (PARAMETER, INPUT, OUTPUT, LOCAL)
_NAME = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(\[[1-9][0-9]*(,[1-9][0-9]*)*\])?$")


class Variable:
    """One scalar FMI variable.

    Parameters
    ----------
    name : str
        Structured FMI name, e.g. ``mass``, ``x[1]`` or ``rotor_pos[2,3]``.
    type : {"Real", "Integer", "Boolean"}
    causality : {"parameter", "input", "output", "local"}
    description : str
    unit : str or None
        Only for Real variables (FMI 2 has no units on Integer or Boolean).
    start : float, int or bool
        Start value; for calculated outputs only the value held before initialisation.
    depends : tuple of str
        Inputs this output depends on directly (base names or element names).
    variability : str, optional
        Default: ``fixed`` for parameters, ``continuous`` for other Reals, ``discrete``
        for other Integers and Booleans.
    min, max : float or int, optional
        Inclusive bounds of a parameter or an input (Real or Integer); an input's start
        value is checked with the parameters, its later values by the model.
    above, below : float or int, optional
        Strict bounds, in place of ``min`` / ``max``.

    Attributes
    ----------
    min, max : float, int or None
        The bounds as FMI declares them; ``min_strict`` / ``max_strict`` say whether
        the bound itself is excluded.
    """

    __slots__ = (
        "name",
        "base",
        "type",
        "causality",
        "variability",
        "initial",
        "unit",
        "description",
        "start",
        "depends",
        "min",
        "max",
        "min_strict",
        "max_strict",
    )

    def __init__(
        self,
        name,
        type,
        causality,
        description,
        unit=None,
        start=None,
        depends=(),
        variability=None,
        min=None,
        max=None,
        above=None,
        below=None,
    ):
        match = _NAME.match(name)
        if match is None:
            raise ValueError(f"variable name {name!r} is not a structured FMI name like x or x[1]")
        if type not in (REAL, INTEGER, BOOLEAN):
            raise ValueError(f"variable {name}: type {type!r} is not Real, Integer or Boolean")
        if causality not in _CAUSALITIES:
            raise ValueError(f"variable {name}: causality {causality!r} is not one of {_CAUSALITIES}")
        if depends and causality != OUTPUT:
            raise ValueError(f"variable {name}: only outputs have dependencies")
        if unit is not None and type != REAL:
            raise ValueError(f"variable {name}: only Real variables have a unit")
        self.name = name
        self.base = match.group(1)
        self.type = type
        self.causality = causality
        self.variability = variability or _default_variability(type, causality)
        self.initial = {PARAMETER: "exact", INPUT: None}.get(causality, "calculated")
        self.unit = unit
        self.description = description
        self.start = _default_start(type) if start is None else _coerce(type, start, name)
        self.depends = tuple(depends)
        self.min, self.min_strict = _bound(name, type, causality, "min", min, "above", above)
        self.max, self.max_strict = _bound(name, type, causality, "max", max, "below", below)
        if self.min is not None and self.max is not None and self.max < self.min:
            raise ValueError(f"variable {name}: max {self.max!r} < min {self.min!r}")
        if (self.min is not None or self.max is not None) and not self.admits(self.start):
            raise ValueError(f"variable {name}: start {self.start!r} violates {self.bound_text()}")

    def admits(self, value):
        """True if ``value`` is within the declared bounds (NaN never is)."""
        if self.min is not None and not (value > self.min if self.min_strict else value >= self.min):
            return False
        if self.max is not None and not (value < self.max if self.max_strict else value <= self.max):
            return False
        return True

    def bound_text(self):
        """The declared bounds as a condition, ``mass > 0`` or ``0 <= beta <= 1``; None without bounds."""
        low = f"{_number(self.min)} {'<' if self.min_strict else '<='} " if self.min is not None else ""
        high = f" {'<' if self.max_strict else '<='} {_number(self.max)}" if self.max is not None else ""
        if not low and not high:
            return None
        if low and not high:
            return f"{self.name} {'>' if self.min_strict else '>='} {_number(self.min)}"
        return f"{low}{self.name}{high}"

    def __repr__(self):
        return f"Variable({self.name!r}, {self.type}, {self.causality}, start={self.start!r})"


def _bound(name, type, causality, inclusive_key, inclusive, strict_key, strict):
    if inclusive is not None and strict is not None:
        raise ValueError(f"variable {name}: give {inclusive_key} or {strict_key}, not both")
    value = inclusive if strict is None else strict
    if value is None:
        return None, False
    if causality not in (PARAMETER, INPUT) or type not in (REAL, INTEGER):
        raise ValueError(f"variable {name}: only Real and Integer parameters and inputs have bounds")
    return _coerce(type, value, name), strict is not None


def _number(value):
    """``0`` for 0.0, ``2500`` for 2500.0, ``0.5`` for 0.5: bounds as checks.py writes them."""
    return repr(int(value)) if float(value).is_integer() else repr(value)


def _default_variability(type, causality):
    if causality == PARAMETER:
        return "fixed"
    return "continuous" if type == REAL else "discrete"


def _default_start(type):
    return {REAL: 0.0, INTEGER: 0, BOOLEAN: False}[type]


def _coerce(type, value, name):
    if type == REAL:
        return float(value)
    if type == INTEGER:
        if isinstance(value, bool) or int(value) != value:
            raise ValueError(f"variable {name}: start {value!r} is not an integer")
        return int(value)
    return bool(value)


def real(name, causality, description, unit, start=None, depends=(), variability=None, **bounds):
    """A Real variable; see :class:`Variable` (``bounds``: min, max, above, below)."""
    return Variable(name, REAL, causality, description, unit, start, depends, variability, **bounds)


def integer(name, causality, description, start=None, depends=(), variability=None, **bounds):
    """An Integer variable; see :class:`Variable` (``bounds``: min, max, above, below)."""
    return Variable(name, INTEGER, causality, description, None, start, depends, variability, **bounds)


def boolean(name, causality, description, start=None, depends=(), variability=None):
    """A Boolean variable; see :class:`Variable`."""
    return Variable(name, BOOLEAN, causality, description, None, start, depends, variability)


def _starts(start, n, name):
    if isinstance(start, (list, tuple)):
        if len(start) != n:
            raise ValueError(f"variable {name}: {len(start)} start values for {n} elements")
        return list(start)
    return [start] * n


def vector(kind, name, n, causality, description, *args, start=None, **kwargs):
    """Elements ``name[1]`` .. ``name[n]`` made by ``kind`` (:func:`real`, :func:`integer`, ...).

    ``start`` is one value for all elements or a sequence of n values. In ``depends``,
    ``{i}`` stands for the element's index (``depends=("u[{i}]",)``: element i depends on
    u[i] only). Further arguments go to ``kind``.
    """
    starts = _starts(start, n, name)
    depends = tuple(kwargs.pop("depends", ()))
    return [
        kind(
            f"{name}[{i}]",
            causality,
            f"{description}, element {i}",
            *args,
            start=s,
            **({"depends": tuple(d.replace("{i}", str(i)) for d in depends)} if depends else {}),
            **kwargs,
        )
        for i, s in zip(range(1, n + 1), starts)
    ]


def matrix(kind, name, rows, cols, causality, description, *args, start=None, **kwargs):
    """Elements ``name[i,j]``, row by row; ``start`` is one value or rows x cols values (flat or nested)."""
    if isinstance(start, (list, tuple)) and start and isinstance(start[0], (list, tuple)):
        start = [value for row in start for value in row]
    starts = _starts(start, rows * cols, name)
    return [
        kind(
            f"{name}[{i},{j}]",
            causality,
            f"{description}, row {i}, column {j}",
            *args,
            start=starts[(i - 1) * cols + (j - 1)],
            **kwargs,
        )
        for i in range(1, rows + 1)
        for j in range(1, cols + 1)
    ]


class Table:
    """The variables of one FMU, indexed; value reference = position in the list.

    Attributes
    ----------
    variables : tuple of Variable
    index : dict
        Name -> value reference.
    slots : dict
        Base name -> ``slice`` of the value list (vectors, matrices) or ``int`` (scalars).
    dependencies : dict
        Output value reference -> sorted tuple of the input value references it depends on.
    feedthrough : frozenset
        Value references of the outputs that depend on an input.
    readable, writable : dict
        FMI type -> frozenset of value references that may be got / set.
    """

    def __init__(self, variables):
        self.variables = tuple(variables)
        self.index = {}
        positions = {}
        for vr, v in enumerate(self.variables):
            if v.name in self.index:
                raise ValueError(f"variable name {v.name!r} appears twice in the table")
            self.index[v.name] = vr
            positions.setdefault(v.base, []).append(vr)
        self.slots = {}
        for base, vrs in positions.items():
            if vrs != list(range(vrs[0], vrs[-1] + 1)):
                raise ValueError(f"the elements of {base!r} are not contiguous in the table")
            scalar = len(vrs) == 1 and self.variables[vrs[0]].name == base
            self.slots[base] = vrs[0] if scalar else slice(vrs[0], vrs[-1] + 1)
        self.dependencies = {vr: self._resolve(v) for vr, v in enumerate(self.variables) if v.causality == OUTPUT}
        self.feedthrough = frozenset(vr for vr, deps in self.dependencies.items() if deps)
        self.readable = {
            t: frozenset(vr for vr, v in enumerate(self.variables) if v.type == t) for t in (REAL, INTEGER, BOOLEAN)
        }
        self.writable = {
            t: frozenset(vr for vr, v in enumerate(self.variables) if v.type == t and v.causality in (PARAMETER, INPUT))
            for t in (REAL, INTEGER, BOOLEAN)
        }

    def _resolve(self, output):
        vrs = set()
        for name in output.depends:
            if name in self.index:
                found = [self.index[name]]
            elif name in self.slots and isinstance(self.slots[name], slice):
                found = list(range(self.slots[name].start, self.slots[name].stop))
            else:
                raise ValueError(f"output {output.name} depends on {name!r}, which is not in the table")
            for vr in found:
                if self.variables[vr].causality != INPUT:
                    raise ValueError(f"output {output.name} depends on {self.variables[vr].name}, not an input")
            vrs.update(found)
        return tuple(sorted(vrs))

    def starts(self):
        """A fresh list of the start values, indexed by value reference."""
        return [v.start for v in self.variables]

    def names(self, base):
        """The element names of ``base`` in order (one name for a scalar)."""
        slot = self.slots[base]
        if isinstance(slot, int):
            return [self.variables[slot].name]
        return [v.name for v in self.variables[slot]]
