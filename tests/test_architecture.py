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


def unit_of(module, rows):
    """A top-level module or package of rotorfmu, or a module a row names on its own."""
    path = _path_of(module).relative_to(ROOT).as_posix()
    for _, wheres, _ in rows:
        if path in wheres and path.count("/") > 1:
            return module
    parts = module.split(".")
    return ".".join(parts[:2])


@functools.cache
def graph():
    """``{(unit, unit): [(file, line), ...]}`` of the imports between units, and the rows."""
    rows = layer_table()
    edges = {}
    for path in _sources():
        source = _module_name(path)
        for target, line in imports(path):
            a, b = unit_of(source, rows), unit_of(target, rows)
            if a != b:
                edges.setdefault((a, b), []).append((path.relative_to(ROOT).as_posix(), line))
    return edges, rows


def _cycle(edges):
    succ = {}
    for a, b in edges:
        succ.setdefault(a, set()).add(b)
    state, stack = {}, []

    def visit(u):
        state[u] = 1
        stack.append(u)
        for v in sorted(succ.get(u, ())):
            if state.get(v) == 1:
                return stack[stack.index(v) :] + [v]
            if v not in state:
                found = visit(v)
                if found:
                    return found
        stack.pop()
        state[u] = 2
        return None

    for u in sorted(succ):
        if u not in state:
            found = visit(u)
            if found:
                return found
    return None


def test_the_table_is_parsed_and_names_known_layers():
    rows = layer_table()
    layers = {layer for layer, _, _ in rows}
    assert {"equations", "SSP engine", "system description", "front ends"} <= layers
    for layer, _, allowed in rows:
        assert allowed is None or set(allowed) <= layers, f"row {layer!r} may import an unknown layer"


def test_no_import_cycle_between_units():
    edges, _ = graph()
    cycle = _cycle(edges)
    assert cycle is None, (
        "import cycle: "
        + " -> ".join(cycle)
        + "; e.g. "
        + "; ".join(f"{a} -> {b} at {edges[a, b][0][0]}:{edges[a, b][0][1]}" for a, b in zip(cycle, cycle[1:]))
    )


def test_every_import_follows_the_layer_table():
    edges, rows = graph()
    allowed = {layer: may for layer, _, may in rows}
    wrong = []
    for (a, b), sites in sorted(edges.items()):
        ra, rb = row_of(a, rows), row_of(b, rows)
        if ra != rb and allowed[ra] is not None and rb not in allowed[ra]:
            wrong += [f"{file}:{line}: {a} ({ra}) imports {b} ({rb})" for file, line in sites]
    assert not wrong, "imports against docs/architecture.md's layer table:\n" + "\n".join(wrong)


def test_models_import_nothing_else_of_rotorfmu():
    edges, _ = graph()
    assert [(b, s) for (a, b), s in edges.items() if a == "rotorfmu.models"] == []


@pytest.mark.parametrize("unit", QUADROTOR_UNITS)
def test_cosim_imports_nothing_quadrotor_specific(unit):
    edges, _ = graph()
    assert ("rotorfmu.cosim", f"rotorfmu.{unit}") not in edges, edges.get(("rotorfmu.cosim", f"rotorfmu.{unit}"))


def test_function_local_imports_are_seen(tmp_path):
    """The parser finds an import inside a function (the hiding place of the old cycles)."""
    found = dict(imports(PACKAGE / "cosim" / "provision.py"))
    assert "rotorfmu.build" in found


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
