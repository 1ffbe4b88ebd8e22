"""The WindUKF FMU through fmpy: convergence, no NaN out, checks, state restore."""

import random

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, free)

from rotorfmu import build, vehicles
from rotorfmu.models.multirotor import MultirotorParams, hover_rotor_speed
from rotorfmu.models.rotation import quaternion_from_euler_zyx, rotation_matrix
from rotorfmu.models.wind_estimation import specific_force


@pytest.fixture(scope="module")
def unzipped(tmp_path_factory):
    path = build.build_fmu("WindUKF", out_dir=tmp_path_factory.mktemp("fmus"))
    return path, extract(str(path))


class Filter:
    """One WindUKF instance in initialisation mode, its log captured; ``start()`` leaves it."""

    def __init__(self, unzipped, **parameters):
        path, folder = unzipped
        md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.logs = []
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(lambda *args: self.logs.append(args[-1].decode()))
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.slave = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier="WindUKF",
                               instanceName=f"ukf{id(self)}")
        self.slave.instantiate(callbacks=self.callbacks, loggingOn=True)
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()
        for name, value in parameters.items():
            self.slave.setReal([self.vr[name]], [value])

    def start(self):
        self.slave.exitInitializationMode()
        return self

    def set(self, name, values):
        self.slave.setReal([self.vr[f"{name}[{i}]"] for i in range(1, len(values) + 1)], list(values))

    def get(self, name, n):
        return self.slave.getReal([self.vr[f"{name}[{i}]"] for i in range(1, n + 1)])


def test_converges_to_a_steady_wind_and_never_emits_nan(unzipped):
    params = MultirotorParams.from_quad_params(vehicles.get("crazyflie"))
    omega = [hover_rotor_speed(params)] * 4
    q, w, v, wind = quaternion_from_euler_zyx(0.3, 0.04, -0.02), (0.0, 0.01, 0.0), (0.1, 0.0, 0.0), (2.0, -1.0, 0.3)
    accel = specific_force(params, rotation_matrix(q), v, wind, w, omega)
    ukf = Filter(unzipped).start()
    gen = random.Random(3)
    ukf.set("q", q)
    ukf.set("w", w)
    ukf.set("rotor_speeds", omega)
    for k in range(400):
        ukf.set("v", [c + 0.007 * gen.gauss(0, 1) for c in v])
        ukf.set("accel", [a + 0.0102 * gen.gauss(0, 1) for a in accel])
        estimate = ukf.get("wind_estimate", 3)
        assert np.all(np.isfinite(estimate)) and np.all(np.isfinite(ukf.get("covariance", 6)))
        ukf.slave.doStep(currentCommunicationPoint=k * 0.01, communicationStepSize=0.01)
    np.testing.assert_allclose(estimate, wind, atol=0.1)
    assert np.all(np.array(ukf.get("covariance", 6)) > 0)
    ukf.set("accel", [float("nan"), 0.0, 9.81])
    assert np.all(np.isfinite(ukf.get("wind_estimate", 3)))


def test_state_restore_is_bit_identical(unzipped):
    ukf = Filter(unzipped).start()
    ukf.set("accel", [0.3, -0.2, 9.7])
    ukf.set("rotor_speeds", [1788.55] * 4)
    ukf.slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    saved = ukf.slave.getFMUstate()
    runs = []
    for _ in range(2):
        ukf.slave.setFMUstate(saved)
        for k in range(1, 20):
            ukf.slave.doStep(currentCommunicationPoint=k * 0.01, communicationStepSize=0.01)
        runs.append(ukf.get("filter_state", 6) + ukf.get("covariance", 6))
    assert runs[0] == runs[1]


@pytest.mark.parametrize("name, value", [("Q_wind", -1.0), ("R_accel", 0.0), ("k_d", float("nan")), ("mass", -0.1)])
def test_bad_tuning_is_an_error_naming_it(unzipped, name, value):
    ukf = Filter(unzipped, **{name: value})
    with pytest.raises(FMICallException) as failure:
        ukf.start()
    assert "status 3" in str(failure.value)
    assert any(m.startswith(name) and "violates" in m for m in ukf.logs), ukf.logs
