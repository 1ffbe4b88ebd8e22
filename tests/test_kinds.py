"""The kind registries (rotorfmu.models.kinds) against the Trajectory and Wind FMUs' tables.

Each kind must read only parameters the FMU declares, and the FMU's ``kind`` parameter
must list exactly the registry's kinds; the defaults of every kind must pass its check.
"""

import random
import re

import pytest
from fmpy import read_model_description

from rotorfmu import build
from rotorfmu.models import kinds


@pytest.fixture(scope="module")
def tables():
    return {name: read_model_description(str(build.build_fmu(name))) for name in ("Trajectory", "Wind")}


def reader(md, read):
    """``value(name)`` over the FMU's start values, recording the base names read."""
    starts = {}
    for v in md.modelVariables:
        if v.causality != "parameter":
            continue
        base = re.sub(r"\[.*\]$", "", v.name)
        cast = {"Real": float, "Integer": int, "Boolean": lambda s: s == "true"}[v.type]
        starts.setdefault(base, []).append(cast(v.start))
    scalars = {v.name for v in md.modelVariables}

    def value(name):
        read.add(name)
        return starts[name][0] if name in scalars else list(starts[name])

    return value


@pytest.mark.parametrize("name, registry", [("Trajectory", kinds.TRAJECTORIES), ("Wind", kinds.WINDS)])
def test_every_kind_reads_only_declared_parameters(tables, name, registry):
    md = tables[name]
    kind = next(v for v in md.modelVariables if v.name == "kind")
    assert int(kind.max) == len(registry) - 1 and kind.description == kinds.numbered(registry)
    declared = {re.sub(r"\[.*\]$", "", v.name) for v in md.modelVariables if v.causality == "parameter"}
    for entry in registry:
        read = set()
        value = reader(md, read)
        entry.check(value)
        model = entry.make(value, random.Random(0)) if registry is kinds.WINDS else entry.make(value)
        assert model is not None
        assert read <= declared, f"{name} kind {entry.name!r} reads undeclared {sorted(read - declared)}"
