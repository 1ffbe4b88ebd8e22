"""A system ready to run: the SSD read, its FMUs found and described, everything checked.

:func:`load_system` turns an ``.ssd`` or ``.ssp`` into a :class:`System`, refusing bad
input before anything runs, with one :class:`~rotorfmu.errors.UserError` that names
the culprit: a missing file or FMU, a connector or connection naming something that
does not exist, a type, causality or unit mismatch, an input fed twice, an algebraic
loop that no declared output dependency breaks, a binding to an unknown name or of
the wrong type, a step that does not divide the stop time.
"""

import math
from dataclasses import dataclass, field
from pathlib import Path

from fmpy import platform as fmpy_platform
from fmpy import sharedLibraryExtension

from .. import parsing
from ..errors import UserError
from . import archive, ssv
from .fmu import check_binaries, load_model_description
from .ssd import read_ssd

TYPES = ("Real", "Integer", "Boolean", "String")
INTEGER_RANGE = (-(2**31), 2**31 - 1)  # fmi2Integer is a C int
SOURCE_CAUSALITIES = ("output", "parameter", "calculatedParameter")
SETTABLE = ("parameter", "input")
_KIND_OF = {
    "input": ("input",),
    "output": ("output",),
    "parameter": ("parameter",),
    "calculatedParameter": ("calculatedParameter",),
    "inout": ("input", "output"),
}


@dataclass
class ComponentInfo:
    """A component: its FMU, model description, variables by name and feedthrough.

    ``feedthrough[output]`` is the set of input names that output depends on;
    ``decimation`` m > 1 steps it every m base steps (libcosim's StepSizeHint),
    ``substeps`` n > 1 splits each base step into n doSteps.
    """

    name: str
    fmu: Path
    folder: Path
    model_description: object
    variables: dict
    feedthrough: dict
    values: list = field(default_factory=list)  # [(variable, value, origin)] in binding order
    decimation: int = 1
    substeps: int = 1

    def variable(self, name, where):
        """The model variable ``name``, or a UserError starting with ``where``."""
        try:
            return self.variables[name]
        except KeyError:
            raise UserError(f"{where}: {self.name!r} ({self.fmu.name}) has no variable {name!r}") from None


@dataclass
class Link:
    """A resolved connection from an output to an input."""

    source: ComponentInfo
    output: object
    target: ComponentInfo
    input: object
    factor: float = 1.0
    offset: float = 0.0

    def __str__(self):
        return f"{self.source.name}.{self.output.name} -> {self.target.name}.{self.input.name}"


@dataclass
class System:
    """Everything the master needs; :attr:`order` is the Gauss-Seidel visiting order."""

    path: Path
    structure: object
    components: list
    links: list
    start_time: float
    stop_time: float
    step_size: float
    order: list

    def component(self, name):
        """The :class:`ComponentInfo` called ``name``, or a UserError."""
        for c in self.components:
            if c.name == name:
                return c
        raise UserError(f"no component {name!r}; components: {', '.join(c.name for c in self.components)}")


def _a(word):
    return f"an {word}" if word[:1] in "aeiou" else f"a {word}"


def variable_unit(variable):
    """A variable's unit: its own, else its declared type's, else None."""
    if variable.unit:
        return variable.unit
    if variable.declaredType is not None:
        return variable.declaredType.unit
    return None


def _unit_signature(model_description, unit):
    for definition in model_description.unitDefinitions:
        if definition.name == unit and definition.baseUnit is not None:
            b = definition.baseUnit
            return (b.kg, b.m, b.s, b.A, b.K, b.mol, b.cd, b.rad, b.factor, b.offset)
    return None


def _units_agree(c1, v1, c2, v2):
    u1, u2 = variable_unit(v1), variable_unit(v2)
    if not u1 or not u2 or u1 == u2:
        return True
    s1, s2 = _unit_signature(c1.model_description, u1), _unit_signature(c2.model_description, u2)
    return s1 is not None and s1 == s2


def coerce(variable, value, where):
    """``value`` (a Python value or text) converted to ``variable``'s type, or a UserError."""
    t = variable.type
    if t == "Real":
        if isinstance(value, bool):
            raise UserError(f"{where}: {value!r} is not a number")
        try:
            number = parsing.real(value)
        except (TypeError, ValueError):
            raise UserError(f"{where}: {value!r} is not a number") from None
        if not math.isfinite(number):
            raise UserError(f"{where}: {value!r} is not a finite number")
        return _within_bounds(variable, number, value, where)
    if t == "Integer":
        if isinstance(value, bool):
            raise UserError(f"{where}: {value!r} is not an integer")
        if isinstance(value, float) and value.is_integer():
            number = int(value)
        else:
            try:
                number = parsing.integer(value if isinstance(value, (int, str)) else str(value))
            except ValueError:
                raise UserError(f"{where}: {value!r} is not an integer") from None
        low, high = INTEGER_RANGE
        if not low <= number <= high:
            raise UserError(f"{where}: {value!r} is outside the Integer range {low} .. {high}")
        return _within_bounds(variable, number, value, where)
    if t == "Boolean":
        if isinstance(value, bool):
            return value
        text = str(value).strip().lower()
        if text in ("true", "1"):
            return True
        if text in ("false", "0"):
            return False
        raise UserError(f"{where}: {value!r} is not a Boolean (true or false)")
    if t == "String":
        return str(value)
    raise UserError(f"{where}: variables of type {t} cannot be set")


def _within_bounds(variable, number, given, where):
    """``number`` if it lies within the variable's declared ``min`` and ``max``, else a UserError."""
    for bound, word, outside in (("min", "below", lambda b: number < b), ("max", "above", lambda b: number > b)):
        text = getattr(variable, bound, None)
        if text is None:
            continue
        try:
            limit = float(text)
        except (TypeError, ValueError):
            continue
        if outside(limit):
            raise UserError(f"{where}: {given!r} is {word} the variable's {bound} {limit:g}")
    return number


def check_settable(component, variable, where):
    """Refuse a value for anything but a parameter or an input (and never a constant)."""
    if variable.causality not in SETTABLE or variable.variability == "constant":
        raise UserError(
            f"{where}: {component.name}.{variable.name} is {_a(variable.variability)} "
            f"{variable.causality}, not a parameter or input that can be set"
        )


def _binding_values(structure, component, info, where):
    for binding in component.bindings:
        if binding.source is not None:
            ssv_path = structure.resolve(binding.source)
            parameter_set = ssv.read_ssv(ssv_path)
            origin = f"{where}: component {component.name!r}: {ssv_path.name}"
        else:
            parameter_set = binding.values
            origin = f"{where}: component {component.name!r}: inline parameter set {parameter_set.name!r}"
        for p in parameter_set.parameters:
            name = p.name
            if binding.prefix:
                if not name.startswith(binding.prefix):
                    continue
                name = name[len(binding.prefix) :]
            variable = info.variable(name, f"{origin}: parameter {p.name!r}")
            check_settable(info, variable, f"{origin}: parameter {p.name!r}")
            if p.type != variable.type:
                raise UserError(f"{origin}: parameter {p.name!r} is {p.type} but {info.name}.{name} is {variable.type}")
            info.values.append((variable, coerce(variable, p.value, f"{origin}: parameter {p.name!r}"), origin))


def _feedthrough(md):
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    result = {}
    for unknown in md.outputs:
        if unknown.dependencies is None:  # FMI 2: no attribute means "depends on everything"
            result[unknown.variable.name] = set(inputs)
        else:
            result[unknown.variable.name] = {d.name for d in unknown.dependencies if d.name in inputs}
    for v in md.modelVariables:
        if v.causality == "output" and v.name not in result:
            result[v.name] = set(inputs)
    return result


def _step_ratio(component, step, base, where):
    if not (isinstance(step, (int, float)) and math.isfinite(step) and step > 0):
        raise UserError(f"{where}: component {component!r}: step size {step!r} must be a positive number")
    ratio = step / base
    for kind, value in (("decimation", ratio), ("substeps", 1.0 / ratio)):
        n = round(value)
        if n >= 1 and abs(value - n) <= 1e-9 * max(1.0, value):
            return (n, 1) if kind == "decimation" else (1, n)
    raise UserError(
        f"{where}: component {component!r}: step size {step:g} s is neither an integer multiple "
        f"nor an integer fraction of the base step {base:g} s"
    )


def check_grid(start, stop, step, where):
    """The number of base steps from start to stop, or a UserError if the step does not divide it."""
    if not step > 0 or not math.isfinite(step):
        raise UserError(f"{where}: step size {step!r} must be a positive number")
    for name, value in (("start", start), ("stop", stop)):
        if not math.isfinite(value):
            raise UserError(f"{where}: {name} time {value!r} is not a finite number")
    if not stop >= start:
        raise UserError(f"{where}: stop time {stop!r} is before the start time {start!r}")
    n = round((stop - start) / step)
    if abs(n * step - (stop - start)) > 1e-9 * max(1.0, abs(stop - start)):
        raise UserError(f"{where}: step size {step:g} s does not divide the simulated time {stop - start:g} s")
    return n


def _order(system_name, components, links):
    """Topological order of the components over connections from feedthrough outputs."""
    # Variable-level graph first: a cycle there is an algebraic loop.
    graph = {}
    for link in links:
        graph.setdefault((link.source.name, link.output.name), set()).add((link.target.name, link.input.name))
    for c in components:
        for output, inputs in c.feedthrough.items():
            for i in inputs:
                graph.setdefault((c.name, i), set()).add((c.name, output))
    cycle = _find_cycle(graph)
    if cycle:
        chain = " -> ".join(f"{c}.{v}" for c, v in cycle)
        raise UserError(f"{system_name}: algebraic loop, no declared output dependency breaks it: {chain}")
    before = {c.name: set() for c in components}
    for link in links:
        if link.source is not link.target and link.source.feedthrough.get(link.output.name):
            before[link.target.name].add(link.source.name)
    order, done, visiting = [], set(), []

    def visit(name):
        if name in done:
            return
        if name in visiting:
            loop = visiting[visiting.index(name) :] + [name]
            raise UserError(
                f"{system_name}: components {' -> '.join(loop)} feed each other through outputs with "
                "direct feedthrough; the master orders whole components, so this loop cannot be resolved"
            )
        visiting.append(name)
        for other in sorted(before[name]):
            visit(other)
        visiting.pop()
        done.add(name)
        order.append(name)

    for c in components:
        visit(c.name)
    return order


def _find_cycle(graph):
    state, stack = {}, []

    def dfs(node):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt) :] + [nxt]
            if state.get(nxt) is None:
                found = dfs(nxt)
                if found:
                    return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if state.get(node) is None:
            found = dfs(node)
            if found:
                return found
    return None


def load_system(path, *, step_size=None, stop_time=None, start_time=None, fmus=None, resolve_fmu=None):
    """Read and check the system at ``path`` (``.ssd`` or ``.ssp``).

    Parameters
    ----------
    path : path-like
        The system structure, or an SSP archive holding one.
    step_size, stop_time, start_time : float, optional
        Override the DefaultExperiment (base step from its OSP annotation).
    fmus : dict, optional
        ``{component name: FMU path}`` overriding the components' sources.
    resolve_fmu : callable, optional
        ``resolve_fmu(path) -> path`` called for each component's FMU before it is
        opened, e.g. to build it on demand; it may return the path unchanged.

    Returns
    -------
    System

    Raises
    ------
    UserError
        For anything that would make the run meaningless (see the module docstring).
    """
    path = Path(path)
    if path.is_dir():
        raise UserError(f"{path}: is a folder, not a system file (.ssd or .ssp)")
    if not path.is_file():
        raise UserError(f"{path}: no such system file")
    if path.suffix.lower() == ".ssp":
        structure = archive.open_ssp(path)
    elif path.suffix.lower() == ".ssd":
        structure = read_ssd(path)
    else:
        raise UserError(f"{path}: a system is an .ssd or .ssp file")
    where = str(path)
    fmus = fmus or {}
    de = structure.default_experiment
    start = de.start_time if start_time is None else float(start_time)
    stop = stop_time if stop_time is not None else de.stop_time
    step = step_size if step_size is not None else de.step_size
    if stop is None:
        raise UserError(f"{where}: no stop time (DefaultExperiment stopTime or --stop-time)")
    if step is None:
        raise UserError(f"{where}: no step size (OSP FixedStepAlgorithm baseStepSize or --step)")
    n_steps = check_grid(start, float(stop), float(step), where)

    if not structure.components:
        raise UserError(f"{where}: the system has no components")
    components, names = [], set()
    for component in structure.components:
        if component.name in names:
            raise UserError(f"{where}: two components are called {component.name!r}")
        names.add(component.name)
        if component.type not in ("application/x-fmu-sharedlibrary", None):
            raise UserError(f"{where}: component {component.name!r} has type {component.type}; only FMUs are supported")
        fmu = Path(fmus[component.name]) if component.name in fmus else structure.resolve(component.source)
        if resolve_fmu is not None:
            fmu = Path(resolve_fmu(fmu))
        if not fmu.is_file():
            raise UserError(f"{where}: component {component.name!r}: FMU {fmu} not found")
        try:
            folder, md = load_model_description(fmu)
        except UserError:
            raise
        except Exception as error:
            raise UserError(f"{where}: component {component.name!r}: {fmu} is not a readable FMU: {error}") from None
        if md.fmiVersion != "2.0" or md.coSimulation is None:
            raise UserError(f"{where}: component {component.name!r}: {fmu.name} is not an FMI 2.0 Co-Simulation FMU")
        binary = folder / "binaries" / fmpy_platform / (md.coSimulation.modelIdentifier + sharedLibraryExtension)
        if not binary.is_file():
            raise UserError(
                f"{where}: component {component.name!r}: {fmu.name} has no binary for {fmpy_platform} "
                f"(binaries/{fmpy_platform}/{binary.name})"
            )
        check_binaries(folder, fmpy_platform, f"{where}: component {component.name!r}: {fmu.name}")
        info = ComponentInfo(component.name, fmu, folder, md, {v.name: v for v in md.modelVariables}, _feedthrough(md))
        for c in component.connectors:
            at = f"{where}: component {component.name!r} connector {c.name!r}"
            variable = info.variable(c.name, at)
            if variable.causality not in _KIND_OF.get(c.kind, ()):
                raise UserError(f"{at}: declared {c.kind} but the FMU variable is {_a(variable.causality)}")
            if c.type != variable.type:
                raise UserError(f"{at}: declared {c.type} but the FMU variable is {variable.type}")
            fmu_unit = variable_unit(variable)
            if c.unit and fmu_unit and c.unit != fmu_unit:
                raise UserError(f"{at}: unit {c.unit!r} differs from the FMU's unit {fmu_unit!r}")
        _binding_values(structure, component, info, where)
        if component.step_size is not None:
            info.decimation, info.substeps = _step_ratio(component.name, component.step_size, float(step), where)
            if n_steps % info.decimation:
                raise UserError(
                    f"{where}: component {component.name!r}: its step size {component.step_size:g} s "
                    f"does not divide the simulated time {float(stop) - start:g} s"
                )
        components.append(info)

    by_name = {c.name: c for c in components}
    links, fed = [], {}
    for connection in structure.connections:
        at = f"{where}: connection {connection}"
        ends = []
        for element, connector in (
            (connection.start_element, connection.start_connector),
            (connection.end_element, connection.end_connector),
        ):
            if element not in by_name:
                raise UserError(f"{at}: no component {element!r}")
            if structure.component(element).connector(connector) is None:
                raise UserError(f"{at}: component {element!r} has no connector {connector!r}")
            ends.append((by_name[element], by_name[element].variables[connector]))
        (source, output), (target, input_) = ends
        if output.causality not in SOURCE_CAUSALITIES:
            raise UserError(f"{at}: the start {source.name}.{output.name} is {_a(output.causality)}, not an output")
        if input_.causality != "input":
            raise UserError(f"{at}: the end {target.name}.{input_.name} is {_a(input_.causality)}, not an input")
        if output.type != input_.type:
            raise UserError(f"{at}: type mismatch, {output.type} -> {input_.type}")
        if output.type == "String":
            raise UserError(f"{at}: String connections are not supported")
        if not _units_agree(source, output, target, input_):  # no unit conversion: SI both ends
            raise UserError(f"{at}: unit mismatch, {variable_unit(output)!r} -> {variable_unit(input_)!r}")
        for what, value in (("factor", connection.factor), ("offset", connection.offset)):
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise UserError(f"{at}: LinearTransformation {what} {value!r} is not a finite number")
        key = (target.name, input_.name)
        if key in fed:
            raise UserError(f"{at}: input {target.name}.{input_.name} is already fed by {fed[key]}")
        fed[key] = f"{source.name}.{output.name}"
        links.append(Link(source, output, target, input_, connection.factor, connection.offset))
    order = _order(where, components, links)
    return System(path, structure, components, links, start, float(stop), float(step), order)
