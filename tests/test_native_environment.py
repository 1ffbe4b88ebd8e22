"""Environment(fmus="native"): the front end on native FMUs, against RotorPy 3.0.0 and the pythonfmu run."""

import numpy as np
import pytest

from rotorfmu.errors import UserError
from test_environment_fidelity import TOLERANCE, rotorfmu_namespace, rotorpy_namespace, scenario

NATIVE = {"fmus": "native"}


def positions(result):
    return np.asarray(result["state"]["x"])


@pytest.mark.parametrize(
    "case, options",
    [
        (dict(vehicle="hummingbird", trajectory="lissajous with yaw", t_final=3.0), {}),
        (dict(trajectory="circle with yaw", wind="sinusoid", t_final=3.0), {"wind_sampling": "end"}),
        (
            dict(
                vehicle="hummingbird",
                control_abstraction="cmd_ctbr",
                trajectory="hover",
                x0=[0, 0, 0.3],
                v0=[0, 0, 0],
                t_final=3.0,
            ),
            {},
        ),
    ],
    ids=["hummingbird lissajous with yaw", "circle with yaw in sinusoid wind", "cmd_ctbr hummingbird"],
)
def test_native_environment_agrees_with_rotorpy(case, options):
    ours = positions(scenario(rotorfmu_namespace(), environment_options={**NATIVE, **options}, **case))
    theirs = positions(scenario(rotorpy_namespace(), **case))
    n = min(len(ours), len(theirs))
    assert n > 250
    assert np.max(np.linalg.norm(ours[:n] - theirs[:n], axis=1)) < TOLERANCE


def test_native_environment_equals_the_pythonfmu_one():
    case = dict(x0=[1.5, 0, 0], v0=[0, 2.5, 0], t_final=2.0, wind=(1.0, -0.5, 0.0))
    a = scenario(rotorfmu_namespace(), **case)
    b = scenario(rotorfmu_namespace(), environment_options=NATIVE, **case)
    assert np.max(np.abs(positions(a) - positions(b))) < 1e-9
    np.testing.assert_allclose(b["imu_gt"]["accel"], a["imu_gt"]["accel"], rtol=0, atol=1e-8)


def test_what_no_native_fmu_models_runs_on_pythonfmu_with_a_warning():
    from rotorfmu import Environment, Multirotor, SE3Control
    from rotorfmu.sensors.altimeter import Altimeter
    from rotorfmu.trajectories import MinSnap
    from rotorfmu.vehicles import crazyflie

    def run(**options):
        trajectory = MinSnap(np.array([[0, 0, 0], [1, 0, 0.5], [1, 1, 1]]), verbose=False)
        env = Environment(Multirotor(crazyflie), SE3Control(crazyflie), trajectory, sensors=[Altimeter(4.0)], **options)
        return env.run(t_final=1.0)

    with pytest.warns(UserWarning, match="'altimeter' runs its pythonfmu FMU .no native twin") as caught:
        b = run(**NATIVE)
    assert len(caught) == 1  # the minimum-snap trajectory runs natively
    a = run()
    assert np.max(np.abs(positions(a) - positions(b))) < 1e-9
    np.testing.assert_allclose(b["altimeter"]["range"], a["altimeter"]["range"], rtol=0, atol=1e-9)


def test_bad_fmus_choice_is_one_line_naming_it():
    with pytest.raises(UserError, match="fmus"):
        scenario(rotorfmu_namespace(), environment_options={"fmus": "fortran"}, t_final=0.1)
