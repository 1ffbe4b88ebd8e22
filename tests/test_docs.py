"""Generated documentation does not drift, and references point at files of this repository."""

import os
import re
import subprocess
import sys
from pathlib import Path

from rotorfmu.systems import docs

ROOT = Path(__file__).resolve().parents[1]
OUTSIDE = ("../" + "shared/", "DESIGN" + ".md")  # the session's design notes, not part of the repository
# a path a reader is told to create, not one that exists
EXAMPLES = {"fmus/gain_fmu.py": "fmus/README.md's worked example of writing another FMU"}
_PATH = re.compile(r"(?<![\w/.\-])((?:rotorfmu|fmus|docs|tests|ssp|benchmarks|notebooks|examples)/[\w./\-]*[\w/])")


def test_the_variable_tables_are_what_the_fmus_say():
    for path, text in docs.render().items():
        assert path.read_text() == text, f"{path.relative_to(ROOT)} is stale: python -m rotorfmu.systems.docs"


def test_every_fmu_has_its_table_and_every_table_its_fmu():
    identifiers = set(docs.model_descriptions())
    readme = set(re.findall(r"<!-- fmu-variables (\w+): begin", docs.README.read_text()))
    summaries = set(re.findall(r"<!-- fmu-summary (\w+): begin", docs.ARCHITECTURE.read_text()))
    assert readme == identifiers
    assert summaries <= identifiers
    assert "<!-- wiring quadrotor: begin" in docs.ARCHITECTURE.read_text()  # the rules' table


def test_a_table_row_is_the_fmus_variable():
    """One row read back: the Multirotor's v_dot, its value references and its feedthrough."""
    row = next(line for line in docs.README.read_text().splitlines() if "`v_dot[1..3]`" in line)
    assert row.startswith("| 101-103 | `v_dot[1..3]` | output | Real | m/s2 | calculated |")
    assert row.endswith("depends on rotor_speeds, wind |")


def _documents():
    yield from (ROOT / "README.md", ROOT / "fmus" / "README.md", *sorted((ROOT / "docs").glob("*.md")))
    for folder in ("rotorfmu", "fmus", "tests", "benchmarks"):
        for path in sorted((ROOT / folder).rglob("*")):
            relative = path.relative_to(ROOT).parts
            if (
                path.suffix in (".py", ".md")
                and "fmu_scripts" not in relative
                and "build" not in relative[:-1]
                and "ssp" not in relative[1:]
            ):
                yield path


def test_references_point_at_files_of_this_repository():
    missing = []
    for document in _documents():
        text = document.read_text()
        assert not any(o in text for o in OUTSIDE), f"{document} refers outside the repository"
        for match in _PATH.finditer(text):
            reference = match.group(1).rstrip(".")
            if (
                text[match.end() : match.end() + 1] in "*<{"
                or "RotorPy's" in text[max(0, match.start() - 12) : match.start()]
            ):
                continue  # a pattern (fmus/*.py, ssp/vehicles/<name>.ssv) or one of RotorPy's files
            if reference.startswith(("fmus/build", "docs/_build")):
                continue  # what rotorfmu build and sphinx-build write
            if not (ROOT / reference).exists() and reference not in EXAMPLES:
                missing.append(f"{document.relative_to(ROOT)}: {reference}")
    assert not missing, "references to files that are not in the repository:\n" + "\n".join(missing)


def test_the_learning_guide_says_how_to_install_a_cpu_only_torch():
    """stable-baselines3 and RotorPy's batched extra need torch; the guide names the CPU build's index."""
    guide = (ROOT / "rotorfmu" / "learning" / "README.md").read_text()
    commands = re.findall(r"^pip install .*$", guide, re.M)
    assert "pip install torch --index-url https://download.pytorch.org/whl/cpu" in commands
    assert any("stable-baselines3" in c and "rotorpy[batched]" in c for c in commands)


def _docs_setting(*names, **environment):
    code = f"import runpy; ns = runpy.run_path('docs/conf.py'); print(*(ns[n] for n in {names!r}))"
    env = {k: v for k, v in os.environ.items() if k != "ROTORFMU_DOCS_EXECUTE"} | environment
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return result.stdout.split()


def test_the_docs_build_executes_the_notebooks_so_their_pages_show_figures():
    """myst-nb runs them (in a scratch folder); tests/test_notebooks.py checks each then shows figures."""
    assert _docs_setting("nb_execution_mode", "nb_execution_in_temp", "nb_execution_raise_on_error") == [
        "cache",
        "True",
        "True",
    ]
    assert _docs_setting("nb_execution_mode", ROTORFMU_DOCS_EXECUTE="0") == ["off"]
