"""Toy systems on disk for the master and CLI tests, built once per test process."""

import functools
import tempfile
from pathlib import Path

from rotorfmu.cosim.ssd import (
    Component,
    Connection,
    Connector,
    DefaultExperiment,
    ParameterBinding,
    SystemStructure,
    write_ssd,
)
from rotorfmu.cosim.ssv import ParameterSet

from .toy_fmus import build_toy


@functools.cache
def toy_dir():
    """A folder holding ToyLag.fmu and ToyIntegrator.fmu."""
    folder = Path(tempfile.mkdtemp(prefix="rotorfmu_toys_"))
    for name in ("ToyLag", "ToyIntegrator"):
        build_toy(name, folder)
    return folder


def lag_component(values=None, connectors=None, source=None):
    values = values if values is not None else {"tau": 0.2, "k": 0.5, "y0": 1.0}
    p = ParameterSet("lag_values")
    for name, value in values.items():
        p.add(name, value)
    return Component(
        "lag",
        source or str(toy_dir() / "ToyLag.fmu"),
        connectors
        or [
            Connector("u", "input", "Real", "m"),
            Connector("y", "output", "Real", "m"),
            Connector("ydot", "output", "Real", "m/s"),
        ],
        [ParameterBinding(values=p)] if values else [],
    )


def integrator_component(p0=3.0, connectors=None):
    p = ParameterSet("int_values").add("p0", p0)
    return Component(
        "int",
        str(toy_dir() / "ToyIntegrator.fmu"),
        connectors
        or [
            Connector("a", "input", "Real", "m/s"),
            Connector("b", "input", "Real"),
            Connector("p", "output", "Real", "m"),
            Connector("d", "output", "Real"),
            Connector("count", "output", "Integer"),
        ],
        [ParameterBinding(values=p)],
    )


def loop_structure(stop_time=1.0, step=0.1, **lag):
    """lag.ydot -> int.a and int.p -> lag.u: a loop broken by int.p (a state)."""
    return SystemStructure(
        "loop",
        [lag_component(**lag), integrator_component()],
        [Connection("lag", "ydot", "int", "a"), Connection("int", "p", "lag", "u")],
        DefaultExperiment(0.0, stop_time, step),
    )


def write(structure, folder, name="system.ssd"):
    path = Path(folder) / name
    write_ssd(structure, path)
    return path
