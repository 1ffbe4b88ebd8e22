"""The Multirotor and Motors FMUs, built by rotorfmu.build, against independent truth.

Truth here is fmpy's validator, RotorPy 3.0.0, the closed-form motor response, the
equations in rotorfmu.models, a C importer of our own in a bare Python environment,
and the FMI state functions themselves.
"""

import json
import math
import os
import random
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from rotorpy.vehicles.multirotor import Multirotor as RotorPyMultirotor

from rotorfmu import build, vehicles
from rotorfmu.models.multirotor import MultirotorParams, rigid_body_derivative
from support.fmi import problems

HERE = Path(__file__).resolve().parent
NAMES = ("Multirotor", "Motors")
H = 0.01
FMI2_ERROR = 3


# --- fixtures and helpers --------------------------------------------------------------


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("fmus")


@pytest.fixture(scope="session")
def fmus(fmu_dir):
    return {name: build.build_fmu(name, out_dir=fmu_dir) for name in NAMES}


@pytest.fixture(scope="session")
def unzipped(fmus, tmp_path_factory):
    root = tmp_path_factory.mktemp("unzipped")
    return {name: extract(str(path), unzipdir=str(root / name)) for name, path in fmus.items()}


# --- (a) validation and the build ------------------------------------------------------


@pytest.mark.parametrize("name", NAMES)
def test_fmu_passes_fmpy_validation_with_zero_problems(fmus, name):
    assert problems(fmus[name]) == []


@pytest.mark.parametrize("name", NAMES)
def test_model_structure_lists_feedthrough_dependencies(fmus, name):
    md = read_model_description(str(fmus[name]))
    deps = {u.variable.name: sorted(v.name for v in u.dependencies) for u in md.outputs}
    if name == "Multirotor":
        inputs = sorted([f"rotor_speeds[{i}]" for i in range(1, 9)] + [f"wind[{i}]" for i in (1, 2, 3)])
        assert deps["v_dot[1]"] == inputs and deps["w_dot[3]"] == inputs
        assert deps["x[1]"] == [] and deps["q[4]"] == []
    else:
        assert deps["rotor_speeds_dot[3]"] == ["cmd_motor_speeds[3]"]
        assert deps["rotor_speeds[3]"] == []
    assert {u.variable.name for u in md.initialUnknowns} == set(deps)
    assert md.defaultExperiment.stepSize == "0.01"
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert not md.coSimulation.needsExecutionTool


def test_defaults_are_the_hovering_crazyflie(fmus):
    cf = vehicles.crazyflie
    md = read_model_description(str(fmus["Multirotor"]))
    start = {v.name: v.start for v in md.modelVariables}
    for key in (
        "mass",
        "Ixx",
        "Iyy",
        "Izz",
        "Ixy",
        "Ixz",
        "Iyz",
        "c_Dx",
        "c_Dy",
        "c_Dz",
        "k_eta",
        "k_m",
        "k_d",
        "k_z",
        "k_h",
        "k_flap",
        "tau_m",
        "rotor_speed_min",
        "rotor_speed_max",
    ):
        assert float(start[key]) == float(cf[key]), key
    for i, r in enumerate(cf["rotor_pos"].values(), start=1):
        assert [float(start[f"rotor_pos[{i},{j}]"]) for j in (1, 2, 3)] == list(r)
        assert int(start[f"rotor_directions[{i}]"]) == cf["rotor_directions"][i - 1]
    for i in range(5, 9):
        assert int(start[f"rotor_directions[{i}]"]) == 0
    hover = math.sqrt(cf["mass"] * 9.81 / (4 * cf["k_eta"]))
    assert [float(start[f"rotor_speeds[{i}]"]) for i in range(1, 9)] == [hover] * 4 + [0.0] * 4
    assert (start["num_rotors"], start["substeps"], start["rotor_coupling"], start["aero"]) == ("4", "1", "2", "true")
    motors = {v.name: v.start for v in read_model_description(str(fmus["Motors"])).modelVariables}
    assert [float(motors[f"rotor_speeds0[{i}]"]) for i in range(1, 9)] == [hover] * 4 + [0.0] * 4
    assert float(motors["tau_m"]) == cf["tau_m"] and float(motors["rotor_speed_max"]) == cf["rotor_speed_max"]


def test_second_build_is_up_to_date_and_leaves_files_alone(fmus, fmu_dir):
    before = {name: (path.stat().st_mtime_ns, path.read_bytes()) for name, path in fmus.items()}
    assert all(build.is_up_to_date(name, fmu_dir) for name in fmus)
    again = {name: build.build_fmu(name, out_dir=fmu_dir) for name in fmus}
    assert again == fmus
    assert {name: (path.stat().st_mtime_ns, path.read_bytes()) for name, path in fmus.items()} == before


def test_fmu_path_and_names(fmus, fmu_dir):
    assert build.fmu_path("Multirotor", fmu_dir) == fmus["Multirotor"]
    assert build.fmu_path("multirotor", fmu_dir) == fmus["Multirotor"]
    with pytest.raises(build.BuildError, match="unknown FMU 'Nope'"):
        build.fmu_path("Nope")


# --- (b) bad parameters ----------------------------------------------------------------

BAD_PARAMETERS = [
    ("Multirotor", {"mass": -1.0}, "mass = -1.0 violates mass > 0"),
    ("Multirotor", {"k_d": float("nan")}, "k_d = nan violates k_d is a finite number"),
    ("Multirotor", {"Ixy": 2e-5}, "violates inertia is positive definite"),
    (
        "Multirotor",
        {"rotor_speed_min": 100.0, "rotor_speed_max": 50.0},
        "rotor_speed_max = 50.0 violates rotor_speed_max > rotor_speed_min = 100.0",
    ),
    ("Multirotor", {"num_rotors": 6}, "num_rotors = 6 violates num_rotors matches the rotor geometry"),
    ("Multirotor", {"num_rotors": 3}, "num_rotors = 3 violates num_rotors matches the rotor geometry"),
    ("Multirotor", {"num_rotors": 9}, "num_rotors = 9 violates 3 <= num_rotors <= 8"),
    ("Multirotor", {"substeps": 0}, "substeps = 0 violates 1 <= substeps"),
    ("Motors", {"tau_m": 0.0}, "tau_m = 0.0 violates tau_m > 0"),
    (
        "Motors",
        {"rotor_speed_min": 100.0, "rotor_speed_max": 50.0},
        "rotor_speed_max = 50.0 violates rotor_speed_max > rotor_speed_min = 100.0",
    ),
    ("Motors", {"motor_noise_std": -1.0}, "motor_noise_std = -1.0 violates motor_noise_std >= 0"),
]


@pytest.mark.parametrize("name, parameters, message", BAD_PARAMETERS)
def test_bad_parameter_is_fmi2error_naming_the_variable(instance, name, parameters, message):
    inst = instance(name, **parameters)
    with pytest.raises(FMICallException) as failure:
        inst.init()
    assert failure.value.status == FMI2_ERROR
    assert any(status == FMI2_ERROR and message in text for status, text in inst.logs), inst.logs
    with pytest.raises(FMICallException) as failure:
        inst.slave.doStep(0.0, H)
    assert failure.value.status == FMI2_ERROR


def test_rotor_count_matching_the_geometry_is_accepted(instance):
    hexa = vehicles.hexarotor
    positions = [list(r) for r in hexa["rotor_pos"].values()] + [[0.0, 0.0, 0.0]] * 2
    inst = instance(
        "Multirotor",
        num_rotors=6,
        rotor_pos=[c for r in positions for c in r],
        rotor_directions=list(hexa["rotor_directions"]) + [0, 0],
        mass=hexa["mass"],
        Ixx=hexa["Ixx"],
        Iyy=hexa["Iyy"],
        Izz=hexa["Izz"],
        k_eta=hexa["k_eta"],
    )
    inst.init()
    hover = math.sqrt(hexa["mass"] * 9.81 / (6 * hexa["k_eta"]))
    inst.set(rotor_speeds=[hover] * 6 + [0.0, 0.0])
    assert max(map(abs, inst.get("v_dot", 3))) < 1e-12


def test_unknown_value_reference_is_an_error_not_a_crash(instance):
    inst = instance("Motors").init()
    with pytest.raises(FMICallException) as failure:
        inst.slave.getReal([9999])
    assert failure.value.status == FMI2_ERROR
    with pytest.raises(FMICallException):
        inst.set(tau_m=1.0)  # a fixed parameter after initialisation
    assert any("cannot set Real" in text for _, text in inst.logs)


# --- (c) a C importer in a bare Python --------------------------------------------------


def run_c(c_importer, directory, name, *args):
    exe, env = c_importer
    return subprocess.run([str(exe), directory, name, *args], env=env, capture_output=True, text=True, timeout=60)


@pytest.mark.parametrize("name", NAMES)
def test_c_importer_runs_100_steps_with_only_the_standard_library(c_importer, unzipped, fmus, name):
    md = read_model_description(str(fmus[name]))
    probe = {"Multirotor": "x[3]", "Motors": "rotor_speeds[1]"}[name]
    vr = next(v.valueReference for v in md.modelVariables if v.name == probe)
    result = run_c(c_importer, unzipped[name], name, "100", "-p", str(vr))
    assert result.returncode == 0, result.stderr
    value = float(result.stdout.split()[1])
    expected = 0.0 if name == "Multirotor" else math.sqrt(0.03 * 9.81 / (4 * 2.3e-08))
    assert value == pytest.approx(expected, abs=1e-9)


@pytest.mark.parametrize("name, vr_name", [("Multirotor", "mass"), ("Motors", "tau_m")])
def test_c_importer_sees_fmi2error_for_a_bad_parameter(c_importer, unzipped, fmus, name, vr_name):
    md = read_model_description(str(fmus[name]))
    vr = next(v.valueReference for v in md.modelVariables if v.name == vr_name)
    result = run_c(c_importer, unzipped[name], name, "0", "-s", f"{vr}=-1", "-e")
    assert result.returncode == 0, result.stderr
    assert f"{vr_name} = -1.0 violates {vr_name} > 0" in result.stderr


# --- (d) the FMUs against the equations and RotorPy ------------------------------------


def couple(motors, body):
    """Hand the motors' outputs to the body (Gauss-Seidel at a communication point)."""
    speeds, speeds_dot = motors.get("rotor_speeds", 8), motors.get("rotor_speeds_dot", 8)
    body.set(rotor_speeds=speeds, rotor_speeds_dot=speeds_dot)


def test_coupled_crazyflie_hovers(instance):
    motors, body = instance("Motors").init(), instance("Multirotor", x0=[0.5, -1.0, 2.0]).init()
    for k in range(300):
        couple(motors, body)
        body.slave.doStep(k * H, H)
        motors.slave.doStep(k * H, H)
    x = body.get("x", 3)
    assert np.allclose(x, [0.5, -1.0, 2.0], atol=1e-9, rtol=0)
    assert max(map(abs, body.get("w", 3))) < 1e-9


def test_motor_step_is_the_exact_exponential(instance):
    tau, low, high = 0.05, 100.0, 2000.0
    w0 = [500.0, 1500.0, 1000.0, 900.0, 300.0]
    cmd = [1800.0, 50.0, 2600.0, 900.0, 1000.0]
    motors = instance(
        "Motors", num_rotors=5, tau_m=tau, rotor_speed_min=low, rotor_speed_max=high, rotor_speeds0=w0 + [0.0] * 3
    ).init()
    motors.set(cmd_motor_speeds=cmd + [0.0] * 3)
    target = [min(max(c, low), high) for c in cmd]
    # feedthrough, read after setReal and before doStep
    assert motors.get("rotor_speeds_dot", 8) == pytest.approx(
        [(c - w) / tau for c, w in zip(target, w0)] + [0.0] * 3, rel=1e-15
    )
    speeds = w0
    for k in range(7):
        motors.slave.doStep(k * H, H)
        speeds = [c + (w - c) * math.exp(-H / tau) for w, c in zip(speeds, target)]
        assert motors.get("rotor_speeds", 8) == pytest.approx(speeds + [0.0] * 3, rel=1e-14, abs=1e-12)


def random_flight_state(rng):
    q = rng.normal(size=4)
    return {
        "x": rng.normal(size=3),
        "v": rng.normal(scale=3.0, size=3),
        "q": q / np.linalg.norm(q),
        "w": rng.normal(scale=5.0, size=3),
        "wind": rng.normal(scale=3.0, size=3),
        "rotor_speeds": rng.uniform(500.0, 2500.0, size=4),
    }


def test_feedthrough_accelerations_equal_the_equations_and_rotorpy(instance, rng):
    cf = vehicles.crazyflie
    params = MultirotorParams.from_quad_params(cf)
    oracle = RotorPyMultirotor(cf, aero=True)
    for _trial in range(5):
        s = random_flight_state(rng)
        body = instance("Multirotor", x0=s["x"], v0=s["v"], q0=s["q"], w0=s["w"]).init()
        body.set(rotor_speeds=list(s["rotor_speeds"]) + [0.0] * 4, wind=s["wind"])
        v_dot, w_dot = body.get("v_dot", 3), body.get("w_dot", 3)
        s["q"] = np.array(body.get("q", 4))  # q0 renormalised by the FMU
        _, v_eq, _, w_eq = rigid_body_derivative(params, s["v"], s["q"], s["w"], s["rotor_speeds"], s["wind"])
        assert v_dot == list(v_eq) and w_dot == list(w_eq)
        truth = oracle.statedot(s, {"cmd_motor_speeds": s["rotor_speeds"]}, H)
        np.testing.assert_allclose(v_dot, truth["vdot"], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(w_dot, truth["wdot"], rtol=1e-12, atol=1e-9)
        # the feedthrough follows a new input before any doStep
        body.set(rotor_speeds=[2000.0] * 4 + [0.0] * 4)
        _, v_eq, _, _ = rigid_body_derivative(params, s["v"], s["q"], s["w"], [2000.0] * 4, s["wind"])
        assert body.get("v_dot", 3) == list(v_eq)


def one_step_errors(instance, rng, coupling, substeps):
    """Max state error of one coupled Motors + Multirotor step against RotorPy's joint step."""
    cf = vehicles.crazyflie
    oracle = RotorPyMultirotor(cf, aero=True, integrator_kwargs={"method": "RK45", "rtol": 1e-10, "atol": 1e-12})
    s = random_flight_state(rng)
    s["rotor_speeds"] = rng.uniform(1200.0, 2000.0, size=4)
    cmd = rng.uniform(1000.0, 2400.0, size=4)
    truth = oracle.step({k: v.copy() for k, v in s.items()}, {"cmd_motor_speeds": cmd}, H)
    motors = instance("Motors", rotor_speeds0=list(s["rotor_speeds"]) + [0.0] * 4).init()
    body = instance(
        "Multirotor", x0=s["x"], v0=s["v"], q0=s["q"], w0=s["w"], substeps=substeps, rotor_coupling=coupling
    ).init()
    body.set(wind=s["wind"])
    motors.set(cmd_motor_speeds=list(cmd) + [0.0] * 4)
    couple(motors, body)
    body.slave.doStep(0.0, H)
    motors.slave.doStep(0.0, H)
    np.testing.assert_allclose(motors.get("rotor_speeds", 4), truth["rotor_speeds"], rtol=1e-10)  # RotorPy's rtol
    return {
        key: float(np.max(np.abs(np.subtract(body.get(key, n), truth[key]))))
        for key, n in (("x", 3), ("v", 3), ("q", 4), ("w", 3))
    }


def test_one_step_agrees_with_rotorpy_under_the_exact_coupling(instance, rng):
    for _ in range(3):
        errors = one_step_errors(instance, rng, coupling=2, substeps=40)
        assert max(errors.values()) < 1e-9, errors


def test_cruder_couplings_are_worse_in_order(instance):
    seed = 20261213
    exact, linear, held = (one_step_errors(instance, np.random.default_rng(seed), c, 40)["w"] for c in (2, 1, 0))
    assert exact < 1e-9 < linear < held


# --- (e) FMU state and seeds -----------------------------------------------------------


def noisy_motors(instance, seed):
    motors = instance("Motors", motor_noise_std=20.0, seed=seed).init()
    motors.set(cmd_motor_speeds=[1900.0, 1700.0, 1600.0, 2100.0] + [0.0] * 4)
    return motors


def run_steps(inst, k0, steps, base, n):
    out = []
    for k in range(k0, k0 + steps):
        inst.slave.doStep(k * H, H)
        out.append(inst.get(base, n) + ([] if base != "rotor_speeds" else inst.get("rotor_speeds_dot", 8)))
    return out


def test_state_restore_is_bit_identical_for_noisy_motors(instance):
    motors = noisy_motors(instance, seed=7)
    run_steps(motors, 0, 3, "rotor_speeds", 8)
    state = motors.slave.getFMUstate()
    first = run_steps(motors, 3, 5, "rotor_speeds", 8)
    motors.slave.setFMUstate(state)
    second = run_steps(motors, 3, 5, "rotor_speeds", 8)
    assert first == second
    serialized = motors.slave.serializeFMUstate(state)
    other = noisy_motors(instance, seed=99)
    other.slave.setFMUstate(other.slave.deSerializeFMUstate(serialized))
    assert run_steps(other, 3, 5, "rotor_speeds", 8) == first
    motors.slave.freeFMUstate(state)


def test_state_restore_is_bit_identical_for_the_body(instance, rng):
    s = random_flight_state(rng)
    body = instance("Multirotor", x0=s["x"], v0=s["v"], q0=s["q"], w0=s["w"], substeps=3).init()
    body.set(rotor_speeds=list(s["rotor_speeds"]) + [0.0] * 4, rotor_speeds_dot=[100.0] * 8, wind=s["wind"])
    state = body.slave.getFMUstate()
    first = run_steps(body, 0, 4, "x", 3), body.get("v_dot", 3), body.get("q", 4)
    body.slave.setFMUstate(state)
    second = run_steps(body, 0, 4, "x", 3), body.get("v_dot", 3), body.get("q", 4)
    assert first == second


def test_same_seed_same_noise_other_seed_other_noise(instance):
    a = run_steps(noisy_motors(instance, 3), 0, 20, "rotor_speeds", 4)
    b = run_steps(noisy_motors(instance, 3), 0, 20, "rotor_speeds", 4)
    c = run_steps(noisy_motors(instance, 4), 0, 20, "rotor_speeds", 4)
    assert a == b
    assert a != c
    # the noise has the declared spread: residuals against the noise-free response
    rng = random.Random("Motors:3")  # the FMU's own stream of seed 3 (rotorfmu.fmu_runtime.noise)
    expected_first = [0.0] * 4
    for i, (w, c) in enumerate(zip([math.sqrt(0.03 * 9.81 / (4 * 2.3e-08))] * 4, [1900.0, 1700.0, 1600.0, 2100.0])):
        expected_first[i] = c + (w - c) * math.exp(-H / 0.072) + rng.gauss(0.0, 20.0)
    assert a[0][:4] == pytest.approx(expected_first, rel=1e-14)


# --- per-step cost (printed, not asserted tightly) -------------------------------------


@pytest.mark.parametrize(
    "name, inputs, outputs",
    [
        (
            "Multirotor",
            [f"rotor_speeds[{i}]" for i in range(1, 9)]
            + [f"rotor_speeds_dot[{i}]" for i in range(1, 9)]
            + ["wind[1]", "wind[2]", "wind[3]"],
            [
                f"{b}[{i}]"
                for b, n in (("x", 3), ("v", 3), ("q", 4), ("w", 3), ("v_dot", 3), ("w_dot", 3))
                for i in range(1, n + 1)
            ],
        ),
        (
            "Motors",
            [f"cmd_motor_speeds[{i}]" for i in range(1, 9)],
            [f"rotor_speeds[{i}]" for i in range(1, 9)] + [f"rotor_speeds_dot[{i}]" for i in range(1, 9)],
        ),
    ],
)
def test_per_step_cost_through_fmpy(instance, name, inputs, outputs, capsys):
    inst = instance(name).init()
    in_vrs, out_vrs = inst.vrs(inputs), inst.vrs(outputs)
    values = inst.slave.getReal(inst.vrs(inputs)) if name == "Motors" else [0.0] * len(inputs)
    if name == "Multirotor":
        values = [math.sqrt(0.03 * 9.81 / (4 * 2.3e-08))] * 4 + [0.0] * (len(inputs) - 4)
    steps = 300
    start = time.perf_counter()
    for k in range(steps):
        inst.slave.setReal(in_vrs, values)
        inst.slave.doStep(k * H, H)
        inst.slave.getReal(out_vrs)
    per_step = (time.perf_counter() - start) / steps
    with capsys.disabled():
        print(f"\n{name}: {per_step * 1e6:.1f} us per setReal({len(inputs)}) + doStep + getReal({len(outputs)})")
    assert per_step < 5e-3


def test_an_installed_package_builds_from_its_shipped_scripts(tmp_path, fmus):
    """A copy of the package without the checkout around it, as a wheel installs it."""
    site = tmp_path / "site"
    shutil.copytree(
        Path(build.__file__).parent, site / "rotorfmu", ignore=shutil.ignore_patterns("build", "__pycache__")
    )
    assert not (site / "rotorfmu" / "fmu_scripts").is_symlink()
    code = (
        "from rotorfmu import build; import json; "
        f"paths = {{name: build.build_fmu(name) for name in {list(NAMES)!r}}}; "
        "print(json.dumps([str(build.sources_dir()), {k: str(v) for k, v in paths.items()}]))"
    )
    env = dict(os.environ, PYTHONPATH=str(site), XDG_CACHE_HOME=str(tmp_path / "cache"))
    for variable in ("ROTORFMU_FMU_DIR", "ROTORFMU_FMU_SOURCES", "ROTORFMU_CACHE"):
        env.pop(variable, None)
    result = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    sources, paths = json.loads(result.stdout)
    assert sources == str(site / "rotorfmu" / "fmu_scripts")
    for name, path in paths.items():
        assert Path(path).parent == tmp_path / "cache" / "rotorfmu" / "build"  # under the one cache root
        assert read_model_description(path).guid == read_model_description(str(fmus[name])).guid
