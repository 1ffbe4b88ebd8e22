"""The WindUKF FMU through fmpy: convergence, no NaN out, checks, state restore."""

import random

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from rotorfmu import build, vehicles
from rotorfmu.models.multirotor import MultirotorParams, hover_rotor_speed
from rotorfmu.models.rotation import quaternion_from_euler_zyx, rotation_matrix
from rotorfmu.models.wind_estimation import specific_force
from support.fmi import Instance


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    return build.build_fmu("WindUKF", out_dir=tmp_path_factory.mktemp("fmus"))


def test_converges_to_a_steady_wind_and_never_emits_nan(fmu):
    params = MultirotorParams.from_quad_params(vehicles.get("crazyflie"))
    omega = [hover_rotor_speed(params)] * 4
    q, w, v, wind = quaternion_from_euler_zyx(0.3, 0.04, -0.02), (0.0, 0.01, 0.0), (0.1, 0.0, 0.0), (2.0, -1.0, 0.3)
    accel = specific_force(params, rotation_matrix(q), v, wind, w, omega)
    ukf = Instance(fmu).init()
    gen = random.Random(3)
    ukf.set(q=q, w=w, rotor_speeds=omega)
    for _ in range(400):
        ukf.set(v=[c + 0.007 * gen.gauss(0, 1) for c in v], accel=[a + 0.0102 * gen.gauss(0, 1) for a in accel])
        estimate = ukf.get("wind_estimate", 3)
        assert np.all(np.isfinite(estimate)) and np.all(np.isfinite(ukf.get("covariance", 6)))
        ukf.step(0.01)
    np.testing.assert_allclose(estimate, wind, atol=0.1)
    assert np.all(np.array(ukf.get("covariance", 6)) > 0)
    ukf.set(accel=[float("nan"), 0.0, 9.81])
    assert np.all(np.isfinite(ukf.get("wind_estimate", 3)))
    ukf.free()


def test_state_restore_is_bit_identical(fmu):
    ukf = Instance(fmu).init()
    ukf.set(accel=[0.3, -0.2, 9.7], rotor_speeds=[1788.55] * 4)
    ukf.step(0.01)
    saved = ukf.slave.getFMUstate()
    runs = []
    for _ in range(2):
        ukf.slave.setFMUstate(saved)
        for k in range(1, 20):
            ukf.slave.doStep(currentCommunicationPoint=k * 0.01, communicationStepSize=0.01)
        runs.append(ukf.get("filter_state", 6) + ukf.get("covariance", 6))
    assert runs[0] == runs[1]
    ukf.free()


@pytest.mark.parametrize("name, value", [("Q_wind", -1.0), ("R_accel", 0.0), ("k_d", float("nan")), ("mass", -0.1)])
def test_bad_tuning_is_an_error_naming_it(fmu, name, value):
    ukf = Instance(fmu, **{name: value})
    with pytest.raises(FMICallException) as failure:
        ukf.init()
    assert "status 3" in str(failure.value)
    assert any(m.startswith(name) and "violates" in m for m in ukf.errors()), ukf.logs
    ukf.free()
