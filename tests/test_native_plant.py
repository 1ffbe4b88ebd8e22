"""The native MultirotorPlant (Multirotor + Motors in one FMU, Co-Simulation and Model Exchange) and the
ground contact as a Model Exchange event.

Truth: the pythonfmu Multirotor and Motors pair stepped as a master steps them, the native pair with
its noise, fmpy's validator and CVode, the twins' model descriptions, and the Co-Simulation ground
contact in the limit of small steps.
"""

import subprocess
import zipfile
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from rotorfmu import build
from rotorfmu.native import build as native_build
from support.fmi import Instance

HOVER = 1788.5505426121624
FACTORS = (1.02, 1.0, 0.99, 1.0)  # one rotor 2 % up, one 1 % down: the vehicle tumbles away
COMMANDS = {f"cmd_motor_speeds[{i}]": HOVER * f for i, f in zip((1, 2, 3, 4), FACTORS)}
POSITION = ["x[1]", "x[2]", "x[3]"]


@pytest.fixture(scope="module")
def plant():
    return {v: native_build.build_native_fmu("MultirotorPlant", fmi_version=v) for v in (2, 3)}


def _simulate(fmu, fmi_type, stop_time=1.0, interval=0.01, **kwargs):
    options = {"solver": "CVode", "relative_tolerance": 1e-10} if fmi_type == "ModelExchange" else {}
    return fmpy.simulate_fmu(
        str(fmu), fmi_type=fmi_type, stop_time=stop_time, output_interval=interval, **options, **kwargs
    )


@pytest.mark.parametrize("version", [2, 3])
def test_archives_validate_link_libc_and_libm_only_and_carry_their_sources(plant, version, tmp_path):
    fmu, platform = plant[version], native_build.PLATFORM[version]
    assert validate_fmu(str(fmu)) == []
    with zipfile.ZipFile(fmu) as z:
        z.extract(f"binaries/{platform}/MultirotorPlant.so", tmp_path)
        members = z.namelist()
    assert {"sources/MultirotorPlant_equations.c", "sources/multirotor_plant_model.c", "sources/rf_ground.h"} <= set(
        members
    )
    library = tmp_path / "binaries" / platform / "MultirotorPlant.so"
    needed = subprocess.run(["ldd", str(library)], capture_output=True, text=True, check=True).stdout
    assert {line.split()[0].split(".so")[0] for line in needed.splitlines() if line.strip()} <= {
        "linux-vdso",
        "libm",
        "libc",
        "/lib64/ld-linux-x86-64",
    }
    symbols = subprocess.run(["nm", "-D", str(library)], capture_output=True, text=True, check=True).stdout
    assert "python" not in symbols.lower() and "Py_" not in symbols
    md = read_model_description(str(fmu))
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.numberOfContinuousStates == 21 and md.numberOfEventIndicators == 1


def test_variables_are_the_twins_under_the_same_names(plant):
    """Every plant variable is the Multirotor's or the Motors' (name, type, causality, unit, start, description)."""
    ours = {v.name: v for v in read_model_description(str(plant[2])).modelVariables}
    key = ("type", "causality", "variability", "unit", "start", "description")
    twins = [
        {
            v.name: [getattr(v, k) for k in key]
            for v in read_model_description(str(build.build_fmu(name))).modelVariables
        }
        for name in ("Multirotor", "Motors")
    ]
    table = [n for n in ours if not n.startswith("der(") and n not in ("landed", "ground_indicator")]
    assert {"cmd_motor_speeds[1]", "wind[3]", "rotor_speeds[8]", "rotor_speeds_dot[1]", "v_dot[3]"} <= set(table)
    assert "rotor_coupling" not in ours and "rotor_speeds0[8]" in ours
    for name in table:
        assert [getattr(ours[name], k) for k in key] in [twin.get(name) for twin in twins], name


def _pythonfmu_pair(steps, h=0.01, substeps=4):
    """The pythonfmu Motors and Multirotor stepped as a master does (Jacobi): the vehicle's positions."""
    body = Instance(build.build_fmu("Multirotor"), substeps=substeps).init()
    motors = Instance(build.build_fmu("Motors")).init()
    positions = [body.get("x", 3)]
    for _ in range(steps):
        motors.set(cmd_motor_speeds=[HOVER * f for f in FACTORS])
        body.set(rotor_speeds=motors.get("rotor_speeds", 4), rotor_speeds_dot=motors.get("rotor_speeds_dot", 4))
        body.step(h), motors.step(h)
        positions.append(body.get("x", 3))
    body.free(), motors.free()
    return np.array(positions)


def test_model_exchange_co_simulation_and_the_pythonfmu_pair_agree(plant):
    """1 s of asymmetric commands: CVode (rtol 1e-10) on the plant's ME, its CS (RK4, 4 sub-steps), the pair."""
    out = [*POSITION, "rotor_speeds[1]", "rotor_speeds[3]"]
    me = _simulate(plant[2], "ModelExchange", start_values=COMMANDS, output=out)
    cs = _simulate(plant[2], "CoSimulation", start_values={**COMMANDS, "substeps": 4}, output=out)
    pair = _pythonfmu_pair(100)
    assert len(me) == len(cs) == 101 and abs(cs["x[2]"][-1]) > 1.0  # it tumbles away
    positions = {name: np.column_stack([r[n] for n in POSITION]) for name, r in (("me", me), ("cs", cs))}
    assert np.max(np.abs(positions["me"] - positions["cs"])) < 1e-6  # measured 1.3e-9 m
    assert np.max(np.abs(positions["cs"] - pair)) < 1e-12  # measured 2e-15 m: the pair's own steps
    assert np.max(np.abs(positions["me"] - pair)) < 1e-6
    np.testing.assert_allclose(me["rotor_speeds[3]"], cs["rotor_speeds[3]"], rtol=1e-9)


def test_co_simulation_noise_is_the_native_pairs_stream_and_model_exchange_refuses_it(plant):
    parameters = {"motor_noise_std": 20.0, "seed": 5}
    ours = Instance(plant[2], **parameters).init()
    motors = Instance(native_build.build_native_fmu("Motors"), **parameters).init()
    body = Instance(native_build.build_native_fmu("Multirotor")).init()
    for _ in range(50):
        body.set(rotor_speeds=motors.get("rotor_speeds", 4), rotor_speeds_dot=motors.get("rotor_speeds_dot", 4))
        body.step(), motors.step(), ours.step()
    np.testing.assert_allclose(ours.get("rotor_speeds", 4), motors.get("rotor_speeds", 4), rtol=0, atol=1e-9)
    np.testing.assert_allclose(ours.get("x", 3), body.get("x", 3), rtol=0, atol=1e-12)
    assert ours.get("rotor_speeds", 4) != [HOVER] * 4
    for inst in (ours, motors, body):
        inst.free()
    with pytest.raises(FMICallException):
        _simulate(plant[2], "ModelExchange", stop_time=0.1, start_values={"motor_noise_std": 1.0})


def test_fmi3_co_simulation_and_model_exchange_run_in_fmpy(plant):
    out = [*POSITION, "q[4]", "rotor_speeds[1]"]
    cs2 = _simulate(plant[2], "CoSimulation", start_values=COMMANDS, output=out)
    cs3 = _simulate(plant[3], "CoSimulation", start_values=COMMANDS, output=out)
    me3 = _simulate(plant[3], "ModelExchange", start_values=COMMANDS, output=out)
    for k in out:
        assert np.array_equal(cs2[k], cs3[k]), k  # one source, two interfaces
    for k in POSITION:
        assert np.max(np.abs(me3[k] - cs3[k])) < 1e-6, k


def test_fmu_state_round_trip_replays_the_noise_and_the_contact(plant):
    inst = Instance(plant[2], motor_noise_std=10.0, enable_ground=True, **{"x0": [0.0, 0.0, 0.05]}).init()
    inst.set(cmd_motor_speeds=[0.9 * HOVER] * 4)
    inst.step(0.01, 20)
    state = inst.slave.getFMUstate()
    blob = inst.slave.serializeFMUstate(state)
    first = [inst.step(0.01).get("x", 3) + inst.get("rotor_speeds", 4) for _ in range(30)]
    assert first[-1][2] == 0.0  # it came down
    copy = inst.slave.deSerializeFMUstate(blob)
    for saved in (state, copy):
        inst.slave.setFMUstate(saved)
        inst.k -= 30
        assert [inst.step(0.01).get("x", 3) + inst.get("rotor_speeds", 4) for _ in range(30)] == first
        inst.slave.freeFMUstate(saved)
    inst.free()


def test_plant_runs_in_the_bare_c_importer(c_importer, plant, tmp_path):
    directory = extract(str(plant[2]), unzipdir=str(tmp_path / "plant"))
    vrs = {v.name: v.valueReference for v in read_model_description(directory).modelVariables}
    exe, env = c_importer
    sets = [a for name, value in COMMANDS.items() for a in ("-s", f"{vrs[name]}={value!r}")]
    prints = [a for name in POSITION for a in ("-p", str(vrs[name]))]
    result = subprocess.run(
        [str(exe), directory, "MultirotorPlant", "100", *sets, *prints],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    theirs = [float(line.split()[1]) for line in result.stdout.splitlines()]
    cs = _simulate(plant[2], "CoSimulation", start_values=COMMANDS, output=POSITION)
    np.testing.assert_allclose(theirs, [cs[n][-1] for n in POSITION], rtol=0, atol=1e-12)


# A drop from 0.5 m at 0.3 m/s sideways, yawing, the rotors at half the hover speed; lift-off at 1.5 s.
DROP = {"enable_ground": True, "x0[3]": 0.5, "v0[1]": 0.3, "q0[3]": 0.38268343, "q0[4]": 0.92387953, "w0[3]": 0.5}
BODY = ["x[1]", "x[2]", "x[3]", "v[1]", "v[2]", "v[3]", "q[1]", "q[2]", "q[3]", "q[4]", "w[1]", "w[2]", "w[3]"]


def _commands(lift_off):
    names = [f"cmd_motor_speeds[{i}]" for i in range(1, 5)]
    signal = np.zeros(4, dtype=[("time", float)] + [(n, float) for n in names])
    signal["time"] = [0.0, lift_off, lift_off, 2.5]
    for n in names:
        signal[n] = [0.5 * HOVER, 0.5 * HOVER, 1.2 * HOVER, 1.2 * HOVER]
    return signal


@pytest.mark.filterwarnings("ignore")
def test_a_drop_integrated_as_model_exchange_rests_as_the_co_simulation_does(plant):
    """ME (CVode) against CS at h = 10 ms and 1 ms: at rest the two agree to a few h, and ever closer as h shrinks.

    The CS step's contact resets after each step (v_xy damped by 1 - beta per step); its small-step
    limit stops the vehicle at touch-down, which is what the ME event does. Lift-off: ME leaves the
    ground when the net force turns upward, CS once a step rises more than 1 mm; both climb alike.
    """
    out = [*BODY, "landed"]
    signal = _commands(1.5)
    me = _simulate(plant[2], "ModelExchange", stop_time=2.5, start_values=DROP, output=out, input=signal)
    rest = np.searchsorted(me["time"], 1.49)
    assert me["landed"][rest] and not me["landed"][-1] and me["x[3]"][-1] > 1.0
    assert me["x[3]"][rest] == 0.0 and all(me[k][rest] == 0.0 for k in ("v[1]", "v[2]", "v[3]", "w[1]", "w[2]", "w[3]"))
    assert me["q[1]"][rest] == me["q[2]"][rest] == 0.0  # level
    errors = []
    for h in (0.01, 0.001):
        cs = _simulate(plant[2], "CoSimulation", stop_time=2.5, interval=h, start_values=DROP, output=out, input=signal)
        at = np.searchsorted(cs["time"], 1.49)
        assert cs["x[3]"][at] == 0.0 and cs["q[1]"][at] == 0.0
        errors.append(max(abs(me[k][rest] - cs[k][at]) for k in BODY))
        assert abs(me["v[3]"][-1] - cs["v[3]"][-1]) < 1e-4  # the climb after lift-off
    assert errors[0] < 0.02 and errors[1] < 0.002 and errors[1] < errors[0] / 5  # measured 8.0e-3, 6.8e-4 m


def test_the_multirotor_drop_as_model_exchange_rests_as_the_co_simulation_does():
    """The Multirotor's event, in FMI 2.0 and FMI 3.0 (fmi3UpdateDiscreteStates) alike."""
    fmu = native_build.build_native_fmu("Multirotor")
    start = {**DROP, **{f"rotor_speeds[{i}]": 0.5 * HOVER for i in range(1, 5)}}
    me = _simulate(fmu, "ModelExchange", start_values=start, output=[*BODY, "landed"])
    cs = _simulate(fmu, "CoSimulation", interval=0.001, start_values=start, output=BODY)
    assert me["landed"][-1] and me["x[3]"][-1] == 0.0 and me["v[1]"][-1] == 0.0
    assert max(abs(me[k][-1] - cs[k][-1]) for k in BODY) < 2e-3  # measured 8.6e-4 m
    fmu3 = native_build.build_native_fmu("Multirotor", fmi_version=3)
    me3 = _simulate(fmu3, "ModelExchange", start_values=start, output=[*BODY, "landed"])
    assert me3["landed"][-1] and max(abs(me[k][-1] - me3[k][-1]) for k in BODY) < 1e-9


def test_fmi3_arrays_run_as_the_scalars_bit_for_bit(plant, tmp_path):
    """``arrays=True``: x, v, q, w, the rotor speeds and their derivatives are Float64 arrays with Dimensions."""
    fmu = native_build.build_native_fmu("MultirotorPlant", fmi_version=3, arrays=True)
    md = read_model_description(str(fmu))
    shapes = {v.name: v.shape for v in md.modelVariables}
    assert shapes["x"] == (3,) and shapes["q"] == (4,) and shapes["der(rotor_speeds)"] == (8,)
    assert shapes["rotor_pos"] == (8, 3) and "x[1]" not in shapes and md.numberOfContinuousStates == 21
    commands = [HOVER * f for f in FACTORS] + [0.0] * 4
    for fmi_type in ("CoSimulation", "ModelExchange"):
        arrays = _simulate(fmu, fmi_type, start_values={"cmd_motor_speeds": commands}, output=["x", "rotor_speeds"])
        scalars = _simulate(plant[2], fmi_type, start_values=COMMANDS, output=[*POSITION, "rotor_speeds[3]"])
        assert np.array_equal(arrays["x"], np.column_stack([scalars[n] for n in POSITION])), fmi_type
        assert np.array_equal(arrays["rotor_speeds"][:, 2], scalars["rotor_speeds[3]"]), fmi_type
    slave = FMU3Slave(
        guid=md.guid, unzipDirectory=extract(str(fmu), unzipdir=str(tmp_path / "a")), modelIdentifier="MultirotorPlant"
    )
    messages = []
    slave.instantiate(logMessage=lambda env, status, category, message: messages.append(message.decode()))
    x = next(v.valueReference for v in md.modelVariables if v.name == "x")
    assert slave.getFloat64([x], nValues=3) == [0.0, 0.0, 0.0]
    with pytest.raises(FMICallException):
        slave.getFloat64([x + 1])
    assert f"value reference {x + 1} (x[2]) is an element of an array: address the array" in messages
    slave.freeInstance()


def test_the_plant_system_flies_the_circle_as_the_native_system():
    """``ssp/quadrotor_native_plant.ssd``: the native system with motors and vehicle one plant, 10 s of the circle."""
    from rotorfmu.cosim import load_system, schema, simulate
    from rotorfmu.native.plant_system import plant_text

    ssp = Path(__file__).resolve().parents[1] / "ssp"
    path = ssp / "quadrotor_native_plant.ssd"
    assert path.read_text() == plant_text((ssp / "quadrotor_native.ssd").read_text())
    assert schema.validate(path) == []
    ours = load_system(path)
    assert {c.name: c.fmu.name for c in ours.components}["vehicle"] == "MultirotorPlant.fmu"
    assert "motors" not in {c.name for c in ours.components}
    a, b = simulate(load_system(ssp / "quadrotor_native.ssd")), simulate(ours)
    assert abs(a["vehicle.x[2]"]).max() > 1.0
    for name in (*(f"vehicle.{n}" for n in POSITION), "vehicle.q[4]"):
        assert np.max(np.abs(a[name] - b[name])) < 1e-12, name  # measured 4.6e-16 m
    assert np.max(np.abs(a["motors.rotor_speeds[1]"] - b["vehicle.rotor_speeds[1]"])) < 1e-9
