"""The master's own FMU loading (one bound library per process) and its batched accessor."""

import numpy as np
import pytest
from fmpy import read_model_description

from rotorfmu.cosim import Master, simulate
from rotorfmu.cosim import fmu as fmu_module
from rotorfmu.cosim.fmu import FmuInstance, load_model_description
from rotorfmu.errors import UserError
from rotorfmu.native import build as native_build
from support import systems


@pytest.fixture(scope="module")
def loop_ssd(tmp_path_factory):
    return systems.write(systems.loop_structure(), tmp_path_factory.mktemp("loop"))


@pytest.fixture(scope="module")
def noisy_loop_ssd(tmp_path_factory):
    """The loop with a noisy lag (its RNG is part of the FMU state)."""
    structure = systems.loop_structure(values={"tau": 0.2, "k": 0.5, "y0": 1.0, "noise_std": 0.1, "seed": 3})
    return systems.write(structure, tmp_path_factory.mktemp("noisy"))


def _motors(name, seed, folder, md):
    """A native Motors instance with motor noise, initialised, commands near hover."""
    inst = FmuInstance(name, folder, md)
    inst.instantiate()
    v = {x.name: x for x in md.modelVariables}
    inst.set("Integer", [v["num_rotors"].valueReference, v["seed"].valueReference], [4, seed])
    inst.set("Real", [v["motor_noise_std"].valueReference], [50.0])
    inst.setup_experiment(0.0)
    inst.exit_initialization_mode(0.0)
    commands = [v[f"cmd_motor_speeds[{i}]"].valueReference for i in range(1, 5)]
    outputs = [v[f"rotor_speeds[{i}]"].valueReference for i in range(1, 5)]
    return inst, commands, outputs


def _steps(inst, commands, outputs, k0, n):
    rows = []
    for k in range(k0, k0 + n):
        inst.set("Real", commands, [1800.0 + 10 * k, 1790.0, 1810.0, 1805.0 - k])
        inst.check(inst.f["fmi2DoStep"](inst.c, 0.01 * k, 0.01, 1), "fmi2DoStep")
        rows.append(inst.get("Real", outputs))
    return np.array(rows)


def test_instances_of_one_fmu_share_one_bound_library_and_run_independently():
    folder, md = load_model_description(native_build.build_native_fmu("Motors"))
    a, commands, outputs = _motors("a", 1, folder, md)
    b, _, _ = _motors("b", 2, folder, md)
    try:
        assert a.library is b.library is fmu_module.load_library(str(fmu_module.library_path(folder, md)))
        assert a.f is not b.f and a.c != b.c
        interleaved = {"a": [], "b": []}
        for k in range(20):
            interleaved["a"].append(_steps(a, commands, outputs, k, 1)[0])
            interleaved["b"].append(_steps(b, commands, outputs, k, 1)[0])
    finally:
        a.close(), b.close()
    for name, seed in (("a", 1), ("b", 2)):
        alone, commands, outputs = _motors(name + "_alone", seed, folder, md)
        try:
            np.testing.assert_array_equal(np.array(interleaved[name]), _steps(alone, commands, outputs, 0, 20))
        finally:
            alone.close()
    assert not np.array_equal(interleaved["a"], interleaved["b"])  # the seeds do make the streams differ


def test_serialized_state_resumes_the_noise_stream():
    folder, md = load_model_description(native_build.build_native_fmu("Motors"))
    assert md.coSimulation.canSerializeFMUstate
    inst, commands, outputs = _motors("m", 7, folder, md)
    try:
        assert inst.can_serialize_state
        _steps(inst, commands, outputs, 0, 5)
        state = inst.get_state()
        data = inst.serialize_state(state)
        inst.free_state(state)
        after = _steps(inst, commands, outputs, 5, 5)
        restored = inst.deserialize_state(data)
        inst.set_state(restored)
        inst.free_state(restored)
        np.testing.assert_array_equal(_steps(inst, commands, outputs, 5, 5), after)
    finally:
        inst.close()


def test_pythonfmu_masters_alive_together_match_their_runs_alone(noisy_loop_ssd):
    """Two masters on the same pythonfmu FMUs (one libpython state) stepped alternately."""
    alone = [simulate(noisy_loop_ssd, seed=seed) for seed in (5, 6)]
    masters = [Master(noisy_loop_ssd, seed=seed) for seed in (5, 6)]
    try:
        for m in masters:
            m.initialize()
        for _ in range(10):
            for m in masters:
                m.step(1)
        for m, r in zip(masters, alone):
            np.testing.assert_array_equal(m.results().values, r.values)
    finally:
        for m in masters:
            m.close()
    assert not np.array_equal(alone[0]["lag.y"], alone[1]["lag.y"])


def test_an_fmi3_fmu_is_refused_with_its_version():
    path = native_build.build_native_fmu("Motors", fmi_version=3)
    md = read_model_description(str(path))
    with pytest.raises(UserError, match=r"component 'm'.*FMI 2.0 Co-Simulation.*FMI 3.0"):
        FmuInstance("m", path.parent, md)


def test_a_missing_binary_is_one_line(tmp_path):
    folder, md = load_model_description(native_build.build_native_fmu("Motors"))
    with pytest.raises(UserError, match=r"component 'm': cannot load the FMU's binary"):
        FmuInstance("m", tmp_path, md)


def test_accessor_gets_what_get_reads(loop_ssd):
    keys = ["lag.y", "int.p", "int.count", "lag.ydot", "int.d"]
    with Master(loop_ssd) as m:
        m.step(3)
        assert m.accessor(keys) is m.accessor(tuple(keys))
        np.testing.assert_array_equal(m.accessor(keys).get(), [m.get(k) for k in keys])


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_accessor_set_steers_the_run_as_set_does(loop_ssd, algorithm):
    """int.b (unconnected) and lag.u (connected, so also the master's held value) set every step."""
    keys = ["int.b", "lag.u"]
    runs = []
    for batched in (False, True):
        with Master(loop_ssd, algorithm=algorithm) as m:
            for k in range(10):
                values = [0.3 * k - 1.0, 2.0 - 0.1 * k]
                if batched:
                    m.accessor(keys).set(values)
                else:
                    for key, value in zip(keys, values):
                        m.set(key, value)
                m.step(1)
            runs.append(m.results().values)
    np.testing.assert_array_equal(runs[1], runs[0])
    assert not np.array_equal(runs[0], simulate(loop_ssd, algorithm=algorithm).values)


@pytest.mark.parametrize(
    "keys, values, message",
    [
        (["int.b", "lag.y"], [1.0, 2.0], r"lag.y is a output, not an input or parameter"),
        (["int.b", "lag.u"], [1.0, float("nan")], r"lag.u: nan is not a finite number"),
        (["int.b", "lag.u"], [1.0], r"accessor of 2 variables: 1 values given"),
        (["int.b"], ["x"], r"values are not numbers"),
        (["int.b", "int.b"], [1.0, 1.0], r"int.b is named twice"),
        (["int.nope"], [1.0], r"int.nope"),
        (["lag.seed"], [1.5], r"lag.seed: 1.5 is not an integer in -2147483648 .. 2147483647"),
    ],
)
def test_accessor_refuses_bad_names_and_values(loop_ssd, keys, values, message):
    with Master(loop_ssd) as m:
        with pytest.raises(UserError, match=message):
            m.accessor(keys).set(values)


def test_accessor_of_a_closed_master_is_refused(loop_ssd):
    m = Master(loop_ssd)
    access = m.accessor(["lag.y"])
    m.close()
    with pytest.raises(UserError, match=r"component 'lag' is closed"):
        access.get()
