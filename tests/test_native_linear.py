"""The native LinearController against its pythonfmu twin: the same law bit for bit, the same parameter
messages, its FMU state, its C sources, and closed loops flown by Environment, our master and Ecos."""

import warnings
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from rotorfmu import build
from rotorfmu.cosim import Master, archive, load_system, simulate
from rotorfmu.cosim.ssd import read_ssd
from rotorfmu.linear import LinearStateFeedback, linearize, trim
from rotorfmu.native import build as native_build
from rotorfmu.native.coverage import native_fmus, unsupported
from rotorfmu.provision import build_on_demand, resolve_native
from support.fmi import Instance, Pairs
from test_ecos import ecos_binaries, run_cli  # noqa: F401 - ecos_binaries is a fixture
from test_linear_flying import _designs, _environment, _flat, _random_state
from test_native_fmus import needs_cmake, recompiled

ROOT = Path(__file__).resolve().parents[1]
LQR_SYSTEM = ROOT / "ssp" / "quadrotor_lqr.ssd"
STATE_INPUTS = ("x", "v", "q", "w", "rotor_speeds")


@pytest.fixture(scope="module")
def fmus():
    return {"native": native_build.build_native_fmu("LinearController"), "twin": build.build_fmu("LinearController")}


@pytest.fixture(scope="module")
def hover():
    op = trim("crazyflie")
    return op, linearize("crazyflie", op, inputs="wrench", wind_input=True)


@pytest.fixture
def pair(fmus):
    """``pair(**parameters)``: the native and the pythonfmu LinearController set alike, freed after the test."""
    pairs = Pairs()
    yield lambda **parameters: pairs(fmus["native"], fmus["twin"], **parameters)
    pairs.close()


def same(ours, theirs):
    """Equal to rounding: the native sums are the twin's, term by term (bit for bit on CPython 3.11; from
    3.12 on, Python's sum of floats is compensated and may differ in the last digits)."""
    np.testing.assert_allclose(ours, theirs, rtol=1e-13, atol=1e-300)


def _law(hover, kind):
    op, plant = hover
    return LinearStateFeedback("crazyflie", op, _designs(plant)[kind])


@pytest.mark.parametrize("kind", ["lqr", "lqi", "lqg"])
def test_the_law_and_its_controller_state_are_the_twins(pair, hover, rng, kind):
    law = _law(hover, kind)
    a, b = pair(**_flat(law.fmu_parameters(sample_period=0.01)))
    a.init(), b.init()
    for _ in range(30):
        state = _random_state(rng, law.op)
        for inst in (a, b):
            inst.set(**{key: state[key] for key in STATE_INPUTS})
        same(a.get("cmd_motor_speeds"), b.get("cmd_motor_speeds"))
        a.step(0.01), b.step(0.01)
        same(a.get("controller_state"), b.get("controller_state"))
    assert np.any(np.abs(a.get("controller_state")) > 0) == (kind != "lqr")


def test_a_hexarotor_gain_with_a_moving_wrapped_reference_ignores_the_unused_slots(pair, rng):
    """Six rotors on 12 states, three controller states, a yaw reference near pi moving with t: the twin reads
    only the rows and columns the sizes name, so infinities and NaNs elsewhere must not reach the commands."""
    n, m, nc, size = 6, 12, 3, 16
    K, Kc = np.full((8, size), np.inf), np.full((8, size), np.nan)
    Ad, Bd = np.full((size, size), np.inf), np.full((size, size), np.inf)
    K[:n, :m], Kc[:n, :nc] = rng.normal(size=(n, m)) * 50, rng.normal(size=(n, nc)) * 10
    Ad[:nc, :nc], Bd[:nc, :m] = 0.5 * rng.normal(size=(nc, nc)), 0.01 * rng.normal(size=(nc, m))
    s0, s0_dot = np.full(size, np.nan), np.full(size, np.nan)
    s0[:m], s0_dot[:m] = rng.normal(size=m), 0.1 * rng.normal(size=m)
    s0[8], s0_dot[8] = 3.1, 0.5  # the yaw error crosses +-pi
    parameters = dict(num_rotors=n, num_states=m, num_controller_states=nc, sample_period=0.02)
    parameters.update(K=K.ravel(), Kc=Kc.ravel(), Ad=Ad.ravel(), Bd=Bd.ravel(), s0=s0, s0_dot=s0_dot)
    a, b = pair(**parameters, u0=[1000.0 + 10 * i for i in range(8)])
    a.init(), b.init()
    for k in range(40):
        q = rng.normal(size=4)
        inputs = dict(x=rng.normal(size=3), v=rng.normal(size=3), q=q, w=rng.normal(size=3), rotor_speeds=[np.nan] * 8)
        for inst in (a, b):
            inst.set(**inputs)
        cmd = a.get("cmd_motor_speeds")
        same(cmd, b.get("cmd_motor_speeds"))
        assert np.all(np.isfinite(cmd[:n])) and cmd[n:] == [0.0, 0.0], k
        a.step(0.02), b.step(0.02)
        same(a.get("controller_state"), b.get("controller_state"))


def test_fmu_state_holds_the_controller_state_and_the_reference_time(fmus, hover, rng):
    parameters = _flat(_law(hover, "lqi").fmu_parameters(sample_period=0.01))
    parameters["s0_dot"] = [0.5] + [0.0] * 15  # a moving reference: the time is part of the state
    inst = Instance(fmus["native"], **parameters).init()
    states = [_random_state(rng, trim("crazyflie")) for _ in range(6)]

    def replay():
        out = []
        for state in states:
            inst.set(**{key: state[key] for key in STATE_INPUTS})
            out.append(inst.get("cmd_motor_speeds", 4) + inst.get("controller_state", 4))
            inst.step(0.01)
        return out

    inst.step(0.01, 7)
    saved = inst.slave.getFMUstate()
    blob = inst.slave.serializeFMUstate(saved)
    first = replay()
    inst.slave.setFMUstate(saved)
    inst.k -= len(states)
    assert replay() == first
    other = Instance(fmus["native"], **parameters).init()
    restored = other.slave.deSerializeFMUstate(blob)
    other.slave.setFMUstate(restored)
    other.k, inst = inst.k - len(states), other
    assert replay() == first and np.any(np.abs(np.array(first)[:, 4:]) > 0)
    other.slave.freeFMUstate(restored)
    other.free()


BAD = [
    dict(num_states=13),
    dict(num_rotors=5, num_states=17),
    dict(num_controller_states=17),
    dict(num_controller_states=-1),
    dict(K=[0.0] * 3 + [np.nan]),
    dict(num_controller_states=2, Ad=[0.0] * 17 + [np.inf]),
    dict(num_controller_states=2, Bd=[0.0] * 21 + [np.nan]),
    dict(num_controller_states=1, Kc=[0.0] * 48 + [-np.inf]),
    dict(s0=[0.0] * 11 + [np.nan]),
    dict(s0_dot=[np.inf]),
    dict(u0=[0.0] * 3 + [np.nan]),
    dict(sample_period=-0.01),
    dict(sample_period=np.nan),
    dict(num_rotors=9),
]


@pytest.mark.parametrize("bad", BAD, ids=lambda bad: "-".join(bad))
def test_bad_parameters_get_the_twins_message(pair, bad):
    a, b = pair(**bad)
    for inst in (a, b):
        with pytest.raises(FMICallException):
            inst.init()
    assert a.errors() == b.errors() and len(a.errors()) == 1
    assert " violates " in a.errors()[0]


def test_a_step_the_controller_state_was_not_designed_for_is_the_twins_error(pair, hover):
    a, b = pair(**_flat(_law(hover, "lqi").fmu_parameters(sample_period=0.01)))
    for inst in (a, b):
        inst.init().step(0.01)
        with pytest.raises(FMICallException):
            inst.slave.doStep(currentCommunicationPoint=0.01, communicationStepSize=0.02)
    assert (
        a.errors()
        == b.errors()
        == [
            "doStep at t = 0.01: ValueError: the controller state is designed for steps of sample_period = 0.01 s, "
            "not 0.02 s"
        ]
    )


def test_a_front_end_linear_controller_runs_its_native_twin(fmus):
    assert unsupported("LinearController", {"num_controller_states": 4}) is None
    chosen = native_fmus({"controller": "linear_controller"}, {"controller": {"num_controller_states": 4}})
    assert chosen == {"controller": fmus["native"]}


@pytest.mark.parametrize("kind, wind", [("lqr", (0.0, 0.0, 0.0)), ("lqi", (0.0, 1.0, 0.0))])
def test_closed_loop_step_on_native_fmus_equals_pythonfmu(hover, kind, wind):
    """From 0.2 m off the hover point (LQI in a 1 m/s crosswind), 3 s: Environment on native FMUs, the
    LinearController among them, and on the pythonfmu FMUs."""
    op, plant = hover
    start = op.rotorpy_state()
    start["x"] = op.x + np.array([0.2, -0.1, 0.1])

    def fly(**options):
        env = _environment(op, _law(hover, kind), wind=wind)
        env.vehicle.initial_state = start
        for key, value in options.items():
            setattr(env, key, value)
        return env.run(t_final=3)["state"]["x"]

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        native = fly(fmus="native")
    assert not [w for w in caught if "pythonfmu FMU" in str(w.message)]
    python = fly()
    assert len(native) == len(python) > 300
    assert np.linalg.norm(python[0] - op.x) > 0.2 and np.linalg.norm(python[-1] - op.x) < 0.05
    assert np.max(np.abs(native - python)) < 1e-9


def test_lqr_system_on_native_fmus_equals_pythonfmu():
    names = ("vehicle.x[1]", "vehicle.x[3]", "vehicle.q[2]", "controller.cmd_motor_speeds[1]")
    python = simulate(load_system(LQR_SYSTEM, stop_time=2.0, resolve_fmu=build_on_demand))
    native = load_system(LQR_SYSTEM, stop_time=2.0, resolve_fmu=resolve_native)
    assert {c.fmu.parent.name for c in native.components} == {"native"}
    native = simulate(native)
    assert abs(python["vehicle.x[1]"][0] - python["vehicle.x[1]"][-1]) > 0.3  # the 0.5 m step is flown
    for name in names:
        np.testing.assert_allclose(native[name], python[name], rtol=0, atol=1e-9, err_msg=name)


def compare(ours, times, positions):
    """The largest position difference between our run and a host's, at the host's samples."""
    ours_t, ours_x = ours
    index = np.searchsorted(ours_t, times - 1e-9)
    np.testing.assert_allclose(ours_t[index], times, atol=1e-9)
    return float(np.max(np.abs(ours_x[index] - positions)))


def test_lqr_system_on_native_fmus_in_ecos(ecos_binaries, tmp_path):  # noqa: F811
    structure = read_ssd(LQR_SYSTEM)
    fmus = {c.name: resolve_native(structure.resolve(c.source)) for c in structure.components}
    assert {p.parent.name for p in fmus.values()} == {"native"}
    packed = archive.pack(structure, tmp_path / "lqr_native.ssp", fmus)
    names = [f"vehicle.x[{i}]" for i in (1, 2, 3)]
    with Master(packed, algorithm="jacobi", record=names, instance_prefix="rotorfmu_") as master:
        results = master.run(2.0)
    ours = results.time, np.column_stack([results[n] for n in names])
    times, positions = run_cli(ecos_binaries, packed, tmp_path / "cli")
    assert np.max(np.abs(positions - positions[0])) > 0.3
    assert compare(ours, times, positions) < 1e-6  # the CSV holds 6 decimals


@needs_cmake
def test_source_fmu_compiles_with_fmpy_and_runs_the_law(fmus, tmp_path):
    unzipped = recompiled(fmus["native"], tmp_path, "linear_controller", "binaries/linux64/LinearController.so")
    result = fmpy.simulate_fmu(
        str(unzipped),
        stop_time=0.1,
        output_interval=0.01,
        start_values={"K[2,3]": 100.0, "K[2,9]": 10.0, "s0[3]": 1.0, "s0[9]": 3.0, "u0[2]": 2000.0},
        output=["cmd_motor_speeds[2]"],
    )
    # u = u0 - K e: e_z = -1 m, e_yaw = 0 - 3 wrapped = -3
    np.testing.assert_allclose(result["cmd_motor_speeds[2]"], 2000.0 + 100.0 + 30.0, rtol=1e-15)


def test_fmi3_linear_controller_runs_the_law_in_fmpy():
    fmu = native_build.build_native_fmu("LinearController", fmi_version=3)
    result = fmpy.simulate_fmu(
        str(fmu),
        stop_time=0.1,
        output_interval=0.01,
        start_values={"num_rotors": 6, "K[5,1]": -20.0, "K[5,12]": 2.0, "s0[1]": 0.5, "u0[5]": 1500.0},
        output=["cmd_motor_speeds[5]"],
    )
    # u = u0 - K e: e_x = -0.5 m, e_wz = 0
    np.testing.assert_allclose(result["cmd_motor_speeds[5]"], 1500.0 - 10.0, rtol=1e-15)
