"""The native WindUKF against its pythonfmu twin: in the loop of a 10 s hover in Dryden wind, on random
measurements with held and step-averaged rotor speeds, through its repairs and rejections, its FMU state
and its parameter messages."""

import fmpy
import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from rotorfmu import Environment, Multirotor, SE3Control, build, vehicles
from rotorfmu.cosim import simulate
from rotorfmu.cosim.archive import pack
from rotorfmu.estimators import WindUKF
from rotorfmu.native import build as native_build
from rotorfmu.native.coverage import native_fmus
from rotorfmu.trajectories import HoverTraj
from rotorfmu.wind import DrydenGust
from support.fmi import Instance, Pairs
from test_native_fmus import needs_cmake, recompiled

DRAG = dict(c_Dx=5e-3, c_Dy=5e-3, c_Dz=1e-2, k_d=1e-5, k_z=1e-5, k_h=1e-4)
OUTPUTS = ("filter_state", "covariance_matrix")


@pytest.fixture(scope="module")
def fmus():
    return {"native": native_build.build_native_fmu("WindUKF"), "twin": build.build_fmu("WindUKF")}


@pytest.fixture
def pair(fmus):
    pairs = Pairs()
    yield lambda **parameters: pairs(fmus["native"], fmus["twin"], **parameters)
    pairs.close()


def _measurements(rng, n=4, accel=None):
    q = np.array([0.0, 0.0, 0.0, 1.0]) + 0.05 * rng.normal(size=4)
    return dict(
        q=q / np.linalg.norm(q),
        w=0.1 * rng.normal(size=3),
        v=0.3 * rng.normal(size=3),
        accel=accel if accel is not None else [0.1 * rng.normal(), 0.1 * rng.normal(), 9.81 + 0.1 * rng.normal()],
        rotor_speeds=list(1788.0 + 20.0 * rng.normal(size=n)) + [np.nan] * (8 - n),
        rotor_speeds_dot=list(500.0 * rng.normal(size=n)) + [np.nan] * (8 - n),
    )


def _outputs(inst):
    return np.concatenate([inst.get(name) for name in OUTPUTS])


def test_in_the_loop_of_a_hover_in_dryden_wind_it_estimates_as_the_twin(fmus, tmp_path):
    """10 s of the hummingbird hovering in Dryden gusts: one packed system, the estimator swapped."""
    quad_params = vehicles.get("hummingbird")
    env = Environment(
        vehicle=Multirotor(quad_params),
        controller=SE3Control(quad_params),
        trajectory=HoverTraj(),
        wind_profile=DrydenGust(dt=0.01, avg_wind=[1.0, -0.5, 0.0], sig_wind=[1.0, 1.0, 0.5], altitude=2.0),
        estimator=WindUKF(quad_params),
    )
    structure = env.system_structure(t_final=10, seed=4)
    names = [f"estimator.wind_estimate[{i}]" for i in (1, 2, 3)] + [f"wind.wind[{i}]" for i in (1, 2, 3)]
    names += [f"estimator.covariance[{i}]" for i in (1, 4)]
    twin = simulate(pack(structure, tmp_path / "twin.ssp"), record=names)
    native = simulate(pack(structure, tmp_path / "native.ssp", fmus={"estimator": fmus["native"]}), record=names)
    assert len(twin.time) == len(native.time) == 1001
    for i in (1, 2, 3):
        estimate, wind = np.asarray(twin[f"estimator.wind_estimate[{i}]"]), np.asarray(twin[f"wind.wind[{i}]"])
        assert np.ptp(wind) > 0.5 and np.sqrt(np.mean((estimate[200:] - wind[200:]) ** 2)) < 0.5 * np.std(wind)
    for name in names:
        np.testing.assert_allclose(native[name], twin[name], rtol=0, atol=1e-12, err_msg=name)  # measured: 0


@pytest.mark.parametrize("tau_m, n", [(0.0, 4), (0.03, 4), (0.05, 6)], ids=["held", "averaged", "hexarotor"])
def test_random_measurements_give_the_twins_estimates(pair, rng, tau_m, n):
    hexa = dict(
        num_rotors=6,
        rotor_directions=[1, -1, 1, -1, 1, -1],
        rotor_pos=[c for k in range(6) for c in (0.1 * np.cos(k * np.pi / 3), 0.1 * np.sin(k * np.pi / 3), 0.0)],
    )
    a, b = pair(tau_m=tau_m, **DRAG, **(hexa if n == 6 else {}))
    a.init(), b.init()
    for k in range(150):
        inputs = _measurements(rng, n)
        for inst in (a, b):
            inst.set(**inputs)
        # bit for bit on CPython 3.11 (from 3.12 on Python's sum of floats is compensated)
        np.testing.assert_allclose(_outputs(a), _outputs(b), rtol=1e-11, atol=1e-15, err_msg=str(k))
        a.step(0.01), b.step(0.01)
    assert not a.logs and not b.logs
    assert np.max(np.abs(a.get("wind_estimate"))) > 0.01


def test_a_rejected_update_and_a_repaired_covariance_are_the_twins(pair, rng):
    """A NaN accelerometer reading is rejected; a strongly negative centre weight (beta) makes the predicted
    covariance indefinite, which the next factorisation repairs: the same warnings, the same estimates."""
    a, b = pair(beta=-1e4, **DRAG)
    a.init(), b.init()
    for k in range(20):
        inputs = _measurements(rng, accel=[np.nan, 0.0, 9.81] if k == 5 else None)
        for inst in (a, b):
            inst.set(**inputs)
        # the repaired covariances are ill-conditioned, so rounding differences would grow: bit for bit here
        # (CPython 3.11); relative to their size for a compensated sum of floats (Python 3.12 on)
        ours, theirs = _outputs(a), _outputs(b)
        np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-6 * max(1.0, np.max(np.abs(theirs))), err_msg=str(k))
        a.step(0.01), b.step(0.01)
    assert a.logs == b.logs
    messages = {m for _, m in a.logs}
    assert "WindUKF: covariance repaired or a non-finite update rejected in the correction" in messages
    assert any(m.startswith("WindUKF: covariance repaired in the prediction at t = ") for m in messages)
    assert all(np.isfinite(_outputs(a)))


def test_fmu_state_holds_the_filter(fmus, rng):
    inst = Instance(fmus["native"], tau_m=0.03, **DRAG).init()
    inputs = [_measurements(rng) for _ in range(6)]

    def replay(instance):
        out = []
        for measured in inputs:
            instance.set(**measured)
            out.append(_outputs(instance).tolist())
            instance.step(0.01)
        return out

    for measured in inputs:
        inst.set(**measured).step(0.01)
    saved = inst.slave.getFMUstate()
    blob = inst.slave.serializeFMUstate(saved)
    first = replay(inst)
    inst.slave.setFMUstate(saved)
    inst.k -= len(inputs)
    assert replay(inst) == first
    other = Instance(fmus["native"], tau_m=0.03, **DRAG).init()
    restored = other.slave.deSerializeFMUstate(blob)
    other.slave.setFMUstate(restored)
    other.k = inst.k - len(inputs)
    assert replay(other) == first
    other.slave.freeFMUstate(restored)
    inst.slave.freeFMUstate(saved)
    other.free(), inst.free()


BAD = [
    dict(kappa=-6.0),
    dict(alpha=1e-200),
    dict(beta=np.inf),
    dict(wind0=[0.0, np.nan, 0.0]),
    dict(k_h=-1e-4),
    dict(mass=0.0),
    dict(Q_wind=0.0),
    dict(tau_m=-0.01),
    dict(num_rotors=2),
]


@pytest.mark.parametrize("bad", BAD, ids=lambda bad: "-".join(bad))
def test_bad_parameters_get_the_twins_message(pair, bad):
    a, b = pair(**bad)
    for inst in (a, b):
        with pytest.raises(FMICallException):
            inst.init()
    assert a.errors() == b.errors() and len(a.errors()) == 1
    assert " violates " in a.errors()[0]


def test_environment_runs_the_estimator_natively(fmus):
    assert native_fmus({"estimator": "wind_ukf"}, {"estimator": {"tau_m": 0.03}}) == {"estimator": fmus["native"]}


@needs_cmake
def test_source_fmu_compiles_with_fmpy(fmus, tmp_path):
    unzipped = recompiled(fmus["native"], tmp_path, "wind_ukf", "binaries/linux64/WindUKF.so")
    start = {"wind0[2]": 0.7, "P0_wind": 1e-9, "Q_wind": 1e-12}
    ours, theirs = (
        fmpy.simulate_fmu(str(fmu), stop_time=0.2, output_interval=0.01, start_values=start, output=["filter_state[5]"])
        for fmu in (unzipped, fmus["twin"])
    )
    assert abs(ours["filter_state[5]"][-1] - 0.7) < 1e-3  # a confident prior stays
    np.testing.assert_allclose(ours["filter_state[5]"], theirs["filter_state[5]"], rtol=0, atol=1e-12)


def test_environment_flies_the_native_estimator_as_the_pythonfmu_one():
    """A constant crosswind, a noise-free IMU and the true state: every component native, the WindUKF among
    them (noisy sensors would draw other streams natively)."""
    import warnings

    from rotorfmu.sensors import Imu
    from rotorfmu.wind import ConstantWind

    quad_params = vehicles.get("crazyflie")
    quiet = {"initial_bias": [0.0] * 3, "noise_density": [0.0] * 3, "random_walk": [0.0] * 3}

    def fly(**options):
        env = Environment(
            vehicle=Multirotor(quad_params),
            controller=SE3Control(quad_params),
            trajectory=HoverTraj(),
            wind_profile=ConstantWind(1.0, -0.5, 0.2),
            estimator=WindUKF(quad_params, use_mocap=False),
            imu=Imu(accelerometer_params=quiet, gyroscope_params=quiet),
            **options,
        )
        return env.run(t_final=3, seed=1)["state_estimate"]["filter_state"]

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        native = fly(fmus="native")
    assert not [w for w in caught if "pythonfmu FMU" in str(w.message)]
    python = fly()
    assert np.max(np.abs(python[-1, 3:6] - [1.0, -0.5, 0.2])) < 0.1  # it found the wind
    np.testing.assert_allclose(native, python, rtol=0, atol=1e-9)


def test_fmi3_wind_ukf_runs_as_the_fmi2_one_in_fmpy(fmus):
    fmu3 = native_build.build_native_fmu("WindUKF", fmi_version=3)
    start = {"wind0[1]": 0.3, "v[1]": 0.5, "c_Dx": 0.05, "c_Dy": 0.05, "c_Dz": 0.05, "tau_m": 0.03}
    ours, theirs = (
        fmpy.simulate_fmu(str(fmu), stop_time=0.5, output_interval=0.01, start_values=start, output=["filter_state[4]"])
        for fmu in (fmu3, fmus["native"])
    )
    assert len(ours) == len(theirs) == 51 and np.ptp(ours["filter_state[4]"]) > 1e-3
    np.testing.assert_array_equal(ours["filter_state[4]"], theirs["filter_state[4]"])


def test_it_samples_by_time_and_a_far_shorter_final_step_neither_samples_nor_jumps(pair, rng):
    """Both twins at 100 Hz: a host stepping 2 ms (inputs set at every point, changing every 10 ms) gets the
    estimates of a 10 ms host at the samples and holds them in between; then time accumulated by repeated
    addition (t += 0.01 a thousand times: 9.99999999999983 s) and a last step of 1.7e-13 s to 10 s, with
    the measurements of 10 s set, leave the estimate as it was (it jumped by 2.6e-2 when every point was a
    filter sample)."""
    coarse, fine = list(pair(tau_m=0.03, **DRAG)), list(pair(tau_m=0.03, **DRAG))
    for inst in coarse + fine:
        inst.init()
    for k in range(40):
        inputs = _measurements(rng)
        for inst in coarse:
            inst.set(**inputs)
        at_sample = [_outputs(inst) for inst in coarse]
        for j in range(5):
            for inst in fine:
                inst.set(**inputs)
                np.testing.assert_allclose(_outputs(inst), at_sample[fine.index(inst)], rtol=1e-12, atol=1e-15)
                inst.slave.doStep(currentCommunicationPoint=(5 * k + j) * 0.002, communicationStepSize=0.002)
        for inst in coarse:
            inst.step(0.01)
    np.testing.assert_allclose(_outputs(fine[0]), _outputs(fine[1]), rtol=1e-11, atol=1e-15)  # native = twin
    for ukf in pair(tau_m=0.03, **DRAG):
        ukf.init()
        t = 0.0
        for _ in range(1000):
            ukf.set(**_measurements(rng))
            ukf.get("filter_state")
            ukf.slave.doStep(currentCommunicationPoint=t, communicationStepSize=0.01)
            t += 0.01
        assert 0 < 10.0 - t < 1e-12  # 9.99999999999983
        ukf.set(**_measurements(rng))
        before = _outputs(ukf)
        ukf.slave.doStep(currentCommunicationPoint=t, communicationStepSize=10.0 - t)
        ukf.set(**_measurements(rng))
        assert np.array_equal(_outputs(ukf), before)
        assert not ukf.errors()
