"""The variable tables of ``fmus/README.md`` and ``docs/architecture.md``, generated from the FMUs.

Each table sits between two marker comments and is rewritten from the built FMU's
``modelDescription.xml`` (which the runtime writes from the script's variable table), so
the documentation cannot drift from the FMUs; ``tests/test_docs.py`` fails when it does.
Run after changing an FMU's variables (or merging someone who did)::

    python -m rotorfmu.systems.docs          # rewrite the tables in place
    python -m rotorfmu.systems.docs --check  # exit 1 and name the stale files

``fmus/README.md`` holds the full table of each FMU (value reference, name, causality,
type, unit, start, range, description) between ``<!-- fmu-variables <Id>: begin -->``
and ``<!-- fmu-variables <Id>: end -->``; ``docs/architecture.md`` a summary by
causality between ``<!-- fmu-summary <Id>: begin -->`` and ``... end -->``, and the
quadrotor's wiring rules between ``<!-- wiring quadrotor: begin -->`` and ``... end -->``. An FMU of
``fmus/*_fmu.py`` with no table yet gets a new section in ``fmus/README.md`` before the
line ``<!-- fmu-variables: new FMUs go above -->``.
"""

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "fmus" / "README.md"
ARCHITECTURE = ROOT / "docs" / "architecture.md"
NEW_MARKER = "<!-- fmu-variables: new FMUs go above -->"
_ELEMENT = re.compile(r", (element \d+|row \d+, column \d+)$")
_INDEX = re.compile(r"\[(\d+(?:,\d+)*)\]$")


def _number(text):
    value = float(text)
    return str(int(value)) if value.is_integer() and abs(value) < 1e15 else f"{value:.6g}"


def _value(variable, text):
    if text is None:
        return ""
    if variable.type == "Boolean":
        return "true" if str(text).lower() in ("true", "1") else "false"
    return _number(text)


def _groups(model_description):
    """Contiguous variables of one base name: ``[(base, [variables])]`` in value-reference order."""
    groups = []
    for v in sorted(model_description.modelVariables, key=lambda v: v.valueReference):
        base = v.name.partition("[")[0]
        if groups and groups[-1][0] == base:
            groups[-1][1].append(v)
        else:
            groups.append((base, [v]))
    return groups


def _shape(variables):
    """``""`` for a scalar, else ``[n]`` or ``[r,c]`` from the last element's index."""
    match = _INDEX.search(variables[-1].name)
    return f"[{match.group(1)}]" if match else ""


def _name(base, variables):
    if len(variables) == 1 and variables[0].name == base:
        return f"`{base}`"
    match = _INDEX.search(variables[-1].name)
    return f"`{base}[{','.join('1..' + i for i in match.group(1).split(','))}]`"


def _vrs(variables):
    first, last = variables[0].valueReference, variables[-1].valueReference
    return str(first) if first == last else f"{first}-{last}"


def _starts(variables):
    if variables[0].causality == "output" or variables[0].start is None:
        return "calculated" if variables[0].causality == "output" else ""
    values = [_value(v, v.start) for v in variables]
    if len(set(values)) == 1:
        return values[0]
    return ", ".join(values) if len(values) <= 8 else ", ".join(values[:4]) + f", ... ({len(values)} values)"


def _range(variable):
    low, high = _value(variable, variable.min), _value(variable, variable.max)
    if low and high:
        return f"{low} .. {high}"
    return f">= {low}" if low else f"<= {high}" if high else ""


def _unit(variable):
    if variable.unit:
        return variable.unit
    return variable.declaredType.unit if variable.declaredType is not None and variable.declaredType.unit else ""


def _depends(model_description):
    out = {}
    for unknown in model_description.outputs:
        bases = []
        for d in unknown.dependencies or ():
            base = d.name.partition("[")[0]
            if base not in bases:
                bases.append(base)
        out[unknown.variable.name] = bases
    return out


def variable_table(model_description):
    """The full markdown table of an FMU's variables, one row per base name."""
    depends = _depends(model_description)
    rows = [
        "| vr | name | causality | type | unit | start | range | description |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for base, variables in _groups(model_description):
        v = variables[0]
        description = _ELEMENT.sub("", v.description or "")
        bases = sorted(
            {b for e in variables for b in depends.get(e.name, ())},
            key=lambda b: [g for g, _ in _groups(model_description)].index(b),
        )
        if bases:
            description += f"; depends on {', '.join(bases)}"
        cells = [
            _vrs(variables),
            _name(base, variables),
            v.causality,
            v.type,
            _unit(v),
            _starts(variables),
            _range(v),
            description.replace("|", "\\|"),
        ]
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows)


def summary_table(model_description):
    """A short markdown table of an FMU's variables by causality (names with shape and unit)."""
    rows = ["| causality | variables |", "|---|---|"]
    by_causality = {}
    for base, variables in _groups(model_description):
        unit = _unit(variables[0])
        by_causality.setdefault(variables[0].causality, []).append(
            f"`{base}{_shape(variables)}`" + (f" {unit}" if unit and unit != "1" else "")
        )
    for causality in ("parameter", "input", "output", "local"):
        if causality in by_causality:
            rows.append(f"| {causality} | {', '.join(by_causality[causality])} |")
    return "\n".join(rows)


def wiring_table(rules=None):
    """The wiring rules (default :data:`rotorfmu.systems.quadrotor.RULES`) as a markdown table."""
    from .quadrotor import RULES
    from .wiring import SENSORS

    rows = ["| from | to | ports | when |", "|---|---|---|---|"]
    for rule in RULES if rules is None else rules:
        pairs = []
        for base in rule.group:
            out, into = rule.source_name.format(base), rule.target_name.format(base)
            pairs.append(f"`{out}`" if out == into else f"`{out}` -> `{into}`")
        when = [f"{flag}" for flag in rule.when] + [f"not {flag}" for flag in rule.unless]
        if rule.optional or rule.target == SENSORS:
            when.append("the ports both FMUs have")
        target = "each sensor" if rule.target == SENSORS else rule.target
        rows.append(f"| {rule.source} | {target} | {', '.join(pairs)} | {'; '.join(when)} |")
    return "\n".join(rows)


def _markers(kind, identifier):
    return (
        f"<!-- {kind} {identifier}: begin (python -m rotorfmu.systems.docs writes this table) -->",
        f"<!-- {kind} {identifier}: end -->",
    )


def replace_tables(text, kind, tables):
    """``text`` with the table between each ``kind`` marker pair replaced; ``(text, identifiers not found)``."""
    missing = []
    for identifier, table in tables.items():
        begin, end = _markers(kind, identifier)
        pattern = re.compile(re.escape(begin.split(" (")[0]) + r".*?-->.*?" + re.escape(end), re.S)
        if not pattern.search(text):
            missing.append(identifier)
            continue
        text = pattern.sub(lambda _, block=f"{begin}\n{table}\n{end}": block, text, count=1)
    return text, missing


def model_descriptions():
    """``{model identifier: (script name, model description)}`` of every ``fmus/*_fmu.py``, built if needed."""
    from .. import build
    from ..cosim.fmu import load_model_description
    from .ports import fmu_path

    out = {}
    for identifier, script in build.fmu_scripts().items():
        name = Path(script).name[: -len(build.SCRIPT_SUFFIX)]
        out[identifier] = (name, load_model_description(fmu_path(name))[1])
    return out


def render():
    """``{path: new text}`` for ``fmus/README.md`` and ``docs/architecture.md``."""
    mds = model_descriptions()
    readme, missing = replace_tables(
        README.read_text(), "fmu-variables", {i: variable_table(md) for i, (_, md) in mds.items()}
    )
    for identifier in missing:  # a new FMU: a section of its own
        begin, end = _markers("fmu-variables", identifier)
        script, md = mds[identifier]
        section = (
            f"## {identifier}\n\n`{script}_fmu.py`: {md.description or ''}\n\n### Variables\n\n"
            f"{begin}\n{variable_table(md)}\n{end}\n\n"
        )
        if NEW_MARKER in readme:
            readme = readme.replace(NEW_MARKER, section + NEW_MARKER)
        else:
            readme = readme.rstrip("\n") + "\n\n" + section
    architecture, _ = replace_tables(
        ARCHITECTURE.read_text(), "fmu-summary", {i: summary_table(md) for i, (_, md) in mds.items()}
    )
    architecture, _ = replace_tables(architecture, "wiring", {"quadrotor": wiring_table()})
    return {README: readme, ARCHITECTURE: architecture}


def main(argv=None):
    """Rewrite the tables (or, with ``--check``, name the stale files and return 1)."""
    argv = sys.argv[1:] if argv is None else argv
    stale = [path for path, text in render().items() if path.read_text() != text]
    if "--check" in argv:
        for path in stale:
            print(f"{path.relative_to(ROOT)} is stale: run python -m rotorfmu.systems.docs", file=sys.stderr)
        return 1 if stale else 0
    for path, text in render().items():
        if path in stale:
            path.write_text(text)
            print(path.relative_to(ROOT))
    return 0


if __name__ == "__main__":
    sys.exit(main())
