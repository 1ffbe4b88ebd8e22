"""The import graph of rotorfmu against the layer table of docs/architecture.md.

The table is parsed from the markdown (between its marker comments), so the documented
layers and the checked ones cannot drift apart. Every ``import`` and ``from ... import``
of every module, function-local ones included, is read with ``ast``.
"""

import ast
import functools
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "rotorfmu"
DOC = ROOT / "docs" / "architecture.md"
QUADROTOR_UNITS = (
    "vehicles",
    "linear",
    "frontend",
    "environment",
    "estimation",
    "trajectories",
    "wind",
    "sensors",
    "world",
)


def layer_table():
    """``[(layer, [where paths], [may-import layers] or None for everything)]`` from the markdown."""
    text = DOC.read_text()
    block = re.search(r"<!-- layers: begin.*?-->(.*?)<!-- layers: end -->", text, re.S)
    assert block, "docs/architecture.md lost its layer table markers"
    rows = []
    for line in block.group(1).strip().splitlines()[2:]:
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        layer, where, _, may = cells
        paths = re.findall(r"`([^`]+)`", where)
        allowed = None if may == "everything" else [] if may in ("—", "-", "") else [m.strip() for m in may.split(",")]
        rows.append((layer, paths, allowed))
    return rows


def _module_name(path):
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _sources():
    for path in sorted(PACKAGE.rglob("*.py")):
        relative = path.relative_to(PACKAGE)
        if relative.parts[0] in ("fmu_scripts", "ssp") or "build" in relative.parts[:-1]:
            continue  # the FMU scripts (fmus/, linked) and the shipped systems are not package code
        yield path


def _is_module(name):
    relative = Path(*name.split("."))
    return (ROOT / relative).with_suffix(".py").is_file() or (ROOT / relative / "__init__.py").is_file()


def imports(path):
    """``[(imported module, line)]`` of ``rotorfmu`` in the file at ``path``."""
    module = _module_name(path)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found += [(a.name, node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1])
                base = f"{base}.{node.module}" if node.module else base
            else:
                base = node.module or ""
            for alias in node.names:  # `from pkg import name`: a module if pkg.name is one, else pkg
                candidate = f"{base}.{alias.name}"
                found.append((candidate if _is_module(candidate) else base, node.lineno))
    return [(name, line) for name, line in found if name == "rotorfmu" or name.startswith("rotorfmu.")]


def _path_of(module):
    relative = Path(*module.split("."))
    package = ROOT / relative / "__init__.py"
    return package if package.is_file() else (ROOT / relative).with_suffix(".py")


def row_of(module, rows):
    """The layer whose ``where`` is the longest prefix of the module's file."""
    path = _path_of(module).relative_to(ROOT).as_posix()
    best = max(
        (
            (len(w), layer)
            for layer, wheres, _ in rows
            for w in wheres
            if path == w or (w.endswith("/") and path.startswith(w))
        ),
        default=None,
    )
    assert best is not None, f"{path} is in no row of the layer table"
    return best[1]


def unit_of(module):
    """The folder-level unit of a module: the top-level module or package of rotorfmu it is in."""
    return ".".join(module.split(".")[:2])


@functools.cache
def all_imports():
    """``[(importing module, imported module, file, line)]`` of every rotorfmu import in the package."""
    return [
        (_module_name(path), target, path.relative_to(ROOT).as_posix(), line)
        for path in _sources()
        for target, line in imports(path)
    ]


@functools.cache
def graph():
    """``{(unit, unit): [(file, line), ...]}`` of the imports between units, and the rows."""
    edges = {}
    for source, target, file, line in all_imports():
        a, b = unit_of(source), unit_of(target)
        if a != b:
            edges.setdefault((a, b), []).append((file, line))
    return edges, layer_table()


def cycles(edges):
    """The strongly connected components (more than one unit) of the graph, each sorted (Tarjan)."""
    succ = {}
    for a, b in edges:
        succ.setdefault(a, set()).add(b)
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(u):
        index[u] = low[u] = len(index)
        stack.append(u)
        on_stack.add(u)
        for v in sorted(succ.get(u, ())):
            if v not in index:
                visit(v)
                low[u] = min(low[u], low[v])
            elif v in on_stack:
                low[u] = min(low[u], index[v])
        if low[u] == index[u]:
            component = []
            while not component or component[-1] != u:
                component.append(stack.pop())
                on_stack.discard(component[-1])
            if len(component) > 1:
                found.append(sorted(component))

    for u in sorted(succ):
        if u not in index:
            visit(u)
    return found


def test_the_table_is_parsed_and_names_known_layers():
    rows = layer_table()
    layers = {layer for layer, _, _ in rows}
    assert {"equations", "SSP engine", "system description", "front ends"} <= layers
    for layer, _, allowed in rows:
        assert allowed is None or set(allowed) <= layers, f"row {layer!r} may import an unknown layer"


def test_no_import_cycle_between_units():
    """Between rotorfmu's top-level packages and modules (folders), function-local imports included."""
    edges, _ = graph()
    found = cycles(edges)
    assert not found, "import cycles between folders:\n" + "\n".join(
        " <-> ".join(c)
        + ": "
        + "; ".join(f"{a} -> {b} at {f}:{n}" for (a, b), ((f, n), *_) in sorted(edges.items()) if a in c and b in c)
        for c in found
    )


def test_the_cycle_check_finds_a_cycle():
    """The check fails on a cycle: the graph with one back edge added, as the one this layout removed."""
    edges, _ = graph()
    assert ("rotorfmu.provision", "rotorfmu.native") in edges
    back = ("rotorfmu.native", "rotorfmu.provision")  # as native/provision.py and cosim/provision.py were
    assert cycles({**edges, back: []}) == [["rotorfmu.native", "rotorfmu.provision"]]


def test_a_folder_is_one_layer():
    """Every module of a top-level package is in the same row of the table."""
    rows = layer_table()
    layers = {}
    for path in _sources():
        module = _module_name(path)
        layers.setdefault(unit_of(module), set()).add(row_of(module, rows))
    mixed = {unit: sorted(found) for unit, found in layers.items() if len(found) > 1}
    assert not mixed, f"folders holding more than one layer: {mixed}"


def test_rotorpy_vehicles_only_re_exports_and_nothing_imports_it():
    """``rotorfmu/vehicles/`` keeps RotorPy's import paths as re-exports of lower modules, used by no module."""
    users = [
        f"{file}:{line}"
        for source, target, file, line in all_imports()
        if unit_of(target) == "rotorfmu.vehicles" != unit_of(source)
    ]
    assert users == [], users
    for path in sorted((PACKAGE / "vehicles").glob("*.py")):
        body = ast.parse(path.read_text()).body
        kinds = {type(node).__name__ for node in body[1:]}
        assert isinstance(body[0], ast.Expr) and kinds <= {"ImportFrom", "Assign"}, path.name
        assert all(n.targets[0].id == "__all__" for n in body if isinstance(n, ast.Assign)), path.name


def test_every_import_follows_the_layer_table():
    rows = layer_table()
    allowed = {layer: may for layer, _, may in rows}
    wrong = []
    for source, target, file, line in all_imports():
        ra, rb = row_of(source, rows), row_of(target, rows)
        if ra != rb and allowed[ra] is not None and rb not in allowed[ra]:
            wrong.append(f"{file}:{line}: {source} ({ra}) imports {target} ({rb})")
    assert not wrong, "imports against docs/architecture.md's layer table:\n" + "\n".join(wrong)


def test_models_import_nothing_else_of_rotorfmu():
    edges, _ = graph()
    assert [(b, s) for (a, b), s in edges.items() if a == "rotorfmu.models"] == []


@pytest.mark.parametrize("unit", QUADROTOR_UNITS)
def test_cosim_imports_nothing_quadrotor_specific(unit):
    edges, _ = graph()
    assert ("rotorfmu.cosim", f"rotorfmu.{unit}") not in edges, edges.get(("rotorfmu.cosim", f"rotorfmu.{unit}"))


def test_function_local_imports_are_seen():
    """The parser finds an import inside a function (the hiding place of the old cycles)."""
    found = dict(imports(PACKAGE / "systems" / "repository.py"))
    assert "rotorfmu.linear.export" in found


def test_the_ssp_engine_names_no_builder():
    """The SSP engine takes a resolver (``load_system(resolve_fmu=...)``); rotorfmu's builders are above it."""
    edges, _ = graph()
    assert not {b for a, b in edges if a == "rotorfmu.cosim"} & {"rotorfmu.native", "rotorfmu.provision"}
    assert [s for s, t, _, _ in all_imports() if s.startswith("rotorfmu.cosim") and t.startswith("rotorfmu.build")] == [
        "rotorfmu.cosim.start_values"
    ]


def test_fmu_scripts_import_only_the_vendored_packages():
    """fmus/*_fmu.py run inside an FMU without rotorfmu installed: no import of rotorfmu itself."""
    wrong = []
    for path in sorted((ROOT / "fmus").glob("*_fmu.py")):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            names = (
                [a.name for a in node.names]
                if isinstance(node, ast.Import)
                else [node.module or ""]
                if isinstance(node, ast.ImportFrom) and not node.level
                else []
            )
            wrong += [f"{path.name}:{node.lineno}: {n}" for n in names if n == "rotorfmu" or n.startswith("rotorfmu.")]
    assert not wrong, wrong
