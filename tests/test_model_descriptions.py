"""What every FMU's modelDescription.xml tells a tool, against what the FMU does.

Truth: the default system's own DefaultExperiment (ssp/quadrotor.ssd), fmpy's
validator, and the FMUs themselves: a parameter just outside a declared min/max must be
refused at exitInitializationMode with the check's message, the declared start must not.
"""

from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException

from rotorfmu import build
from rotorfmu.cosim.ssd import read_ssd
from support.fmi import Instance, problems

ROOT = Path(__file__).resolve().parents[1]
FMI2_ERROR = 3


@pytest.fixture(scope="module")
def fmus():
    return build.build_all()  # the shared build folder, brought up to date (builds are reproducible to the byte)


def bounded(fmu):
    md = read_model_description(str(fmu))
    return [v for v in md.modelVariables if v.causality == "parameter" and (v.min is not None or v.max is not None)]


def test_every_fmu_validates_and_has_the_systems_default_experiment(fmus):
    system = read_ssd(ROOT / "ssp" / "quadrotor.ssd").default_experiment
    for name, fmu in fmus.items():
        assert problems(fmu) == [], name
        experiment = read_model_description(str(fmu)).defaultExperiment
        assert float(experiment.startTime) == system.start_time, name
        assert float(experiment.stopTime) == system.stop_time, name
        assert float(experiment.stepSize) == 0.01, name


def test_multirotor_mass_declares_its_strict_minimum(fmus):
    mass = next(v for v in bounded(fmus["Multirotor"]) if v.name == "mass")
    assert float(mass.min) == 0.0 and mass.max is None
    assert "strict bound: mass > 0" in mass.description


def test_log_categories_are_declared(fmus):
    md = read_model_description(str(fmus["Multirotor"]))
    names = {c.name for c in md.logCategories}
    assert {"logStatusError", "logStatusFatal", "logAll"} <= names


def outside(v):
    """A value just beyond the declared bound (the bound itself for a strict one)."""
    integer = v.type == "Integer"
    strict = "strict bound" in (v.description or "")
    if v.min is not None:
        low = float(v.min)
        return int(low) - 1 if integer else (low if strict else low - max(1.0, abs(low)) * 1e-3)
    high = float(v.max)
    return int(high) + 1 if integer else (high if strict else high + max(1.0, abs(high)) * 1e-3)


def test_every_declared_bound_is_what_the_fmu_refuses(fmus):
    checked = 0
    for name, fmu in fmus.items():
        for v in bounded(fmu):
            value = outside(v)
            inst = Instance(fmu, **{v.name: value})
            try:
                with pytest.raises(FMICallException) as failure:
                    inst.slave.exitInitializationMode()
                assert failure.value.status == FMI2_ERROR
                messages = " | ".join(text for _, text in inst.logs)
                assert f"{v.name} = {value!r} violates" in messages, f"{name}.{v.name}: {messages}"
            finally:
                inst.free()
            checked += 1
    assert checked >= 50, checked


def test_declared_starts_are_accepted(fmus):
    for fmu in fmus.values():
        inst = Instance(fmu)
        try:
            inst.slave.exitInitializationMode()
        finally:
            inst.free()
