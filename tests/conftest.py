import os

import numpy as np
import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)


@pytest.fixture
def instance(fmus):
    """``instance(name, **parameters)``: an FMU instance from the module's ``fmus`` fixture, freed after the test."""
    from support.fmi import Instance

    made = []

    def make(name, **parameters):
        made.append(Instance(fmus[name], **parameters))
        return made[-1]

    yield make
    for inst in made:
        inst.free()
