"""Native FMUs (rotorfmu.native): C generated from the equations, checked against their pythonfmu twins."""

import shutil
import subprocess
import zipfile
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from rotorfmu import build
from rotorfmu.cosim import Master, load_system, simulate
from rotorfmu.native import build as native_build
from rotorfmu.provision import build_on_demand, resolve_native
from support.fmi import Instance, Pairs

ROOT = Path(__file__).resolve().parents[1]
PLANT = ROOT / "ssp" / "quadrotor_plant.ssd"
HOVER = 1788.5505426121624
PLANT_FMUS = ("Multirotor", "Motors")
ALL = tuple(native_build.MODELS)


@pytest.fixture(scope="module")
def native():
    return {name: native_build.build_native_fmu(name) for name in ALL}


@pytest.fixture(scope="module")
def twins():
    return {name: build.build_fmu(name) for name in ALL}


@pytest.fixture
def pair(native, twins):
    """``pair(name, **parameters)``: a native and a pythonfmu instance set alike, freed after the test."""
    pairs = Pairs()
    yield lambda name, **parameters: pairs(native[name], twins[name], **parameters)
    pairs.close()


@pytest.mark.parametrize("name", ALL)
def test_binary_links_libc_and_libm_only(native, name, tmp_path):
    with zipfile.ZipFile(native[name]) as z:
        z.extract(f"binaries/linux64/{name}.so", tmp_path)
        members = z.namelist()
    library = tmp_path / "binaries" / "linux64" / f"{name}.so"
    needed = subprocess.run(["ldd", str(library)], capture_output=True, text=True, check=True).stdout
    libraries = {line.split()[0] for line in needed.splitlines() if line.strip()}
    assert {lib.split(".so")[0] for lib in libraries} <= {"linux-vdso", "libm", "libc", "/lib64/ld-linux-x86-64"}
    symbols = subprocess.run(["nm", "-D", str(library)], capture_output=True, text=True, check=True).stdout
    assert "python" not in symbols.lower() and "Py_" not in symbols
    exported = [line.split()[-1] for line in symbols.splitlines() if " T " in line]
    assert exported and all(s.startswith("fmi2") for s in exported)
    assert f"sources/{name}_equations.c" in members and "sources/rf_fmi2.c" in members
    assert validate_fmu(str(native[name])) == []


@pytest.mark.parametrize("name", ALL)
def test_variables_are_the_twins(native, twins, name):
    a = fmpy.read_model_description(str(native[name]))
    b = fmpy.read_model_description(str(twins[name]))
    key = [
        (v.name, v.valueReference, v.type, v.causality, v.variability, v.unit, v.start, v.description)
        for v in b.modelVariables
    ]
    assert [
        (v.name, v.valueReference, v.type, v.causality, v.variability, v.unit, v.start, v.description)
        for v in a.modelVariables
    ][: len(key)] == key
    assert a.coSimulation.canGetAndSetFMUstate and not a.coSimulation.needsExecutionTool


def test_plant_system_on_native_fmus_equals_pythonfmu(native):
    python = load_system(PLANT, stop_time=1.0, resolve_fmu=build_on_demand)
    c = load_system(PLANT, stop_time=1.0, resolve_fmu=resolve_native)
    assert [x.fmu.parent.name for x in c.components] == ["native", "native"]
    parameters = {
        "motors.cmd_motor_speeds[3]": 2100.0,
        "motors.cmd_motor_speeds[1]": 1700.0,
        "vehicle.substeps": 3,
        "vehicle.c_Dx": 1e-3,
        "vehicle.k_flap": 1e-9,
        "vehicle.Ixy": 1e-7,
    }
    a, b = simulate(python, parameters=parameters), simulate(c, parameters=parameters)
    assert abs(a["vehicle.x[2]"][-1]) > 0.1  # the vehicle moves
    for name in (
        "vehicle.x[1]",
        "vehicle.x[2]",
        "vehicle.x[3]",
        "vehicle.q[1]",
        "vehicle.w[3]",
        "vehicle.v_dot[3]",
        "motors.rotor_speeds[3]",
        "motors.rotor_speeds_dot[1]",
    ):
        np.testing.assert_allclose(b[name], a[name], rtol=0, atol=1e-12, err_msg=name)


def _run(inst, steps, **inputs):
    inst.init()
    for _ in range(steps):
        inst.set(**inputs)
        inst.step(0.01)
    return inst


@pytest.mark.parametrize("coupling, aero", [(0, True), (1, False), (2, True)])
def test_couplings_and_six_rotors_equal_the_twin(pair, coupling, aero):
    hexa = dict(
        num_rotors=6,
        rotor_directions=[1, -1, 1, -1, 1, -1],
        rotor_pos=[
            0.1,
            0.0,
            0.0,
            0.05,
            0.0866,
            0.0,
            -0.05,
            0.0866,
            0.0,
            -0.1,
            0.0,
            0.0,
            -0.05,
            -0.0866,
            0.0,
            0.05,
            -0.0866,
            0.0,
        ],
    )
    inputs = dict(
        rotor_speeds=[1500.0, 1510.0, 1490.0, 1500.0, 1520.0, 1480.0],
        rotor_speeds_dot=[100.0 * (i - 2) for i in range(6)],
        wind=[1.0, -0.5, 0.2],
    )
    a, b = pair("Multirotor", rotor_coupling=coupling, substeps=2, aero=aero, k_h=1e-4, **hexa)
    _run(a, 30, **inputs), _run(b, 30, **inputs)
    for name in ("x", "v", "q", "w", "v_dot", "w_dot"):
        np.testing.assert_allclose(a.get(name), b.get(name), rtol=1e-13, atol=1e-14, err_msg=name)


BAD = [
    ("Multirotor", {"mass": -1.0}),
    ("Multirotor", {"tau_m": 0.0}),
    ("Multirotor", {"num_rotors": 9}),
    ("Multirotor", {"num_rotors": 6}),
    ("Multirotor", {"rotor_directions": [1, 0]}),
    ("Multirotor", {"Ixy": 1e-4}),
    ("Multirotor", {"k_d": -1e-7}),
    ("Multirotor", {"rotor_speed_max": -3.0}),
    ("Multirotor", {"substeps": 0}),
    ("Multirotor", {"rotor_coupling": 3}),
    ("Multirotor", {"q0": [0.0, 0.0, 0.0, 0.0]}),
    ("Multirotor", {"x0": [0.0, float("nan")]}),
    ("Multirotor", {"ground_friction_beta": 1.5}),
    ("Multirotor", {"enable_ground": True, "ground_friction_beta": -0.5}),
    ("Multirotor", {"rotor_pos": [0.1, 0.1, 0.0, 0.1, 0.1, 0.0, -0.1, -0.1, 0.0, -0.1, -0.1, 0.0]}),
    ("Motors", {"num_rotors": 2}),
    ("Motors", {"motor_noise_std": -1.0}),
    ("Motors", {"rotor_speed_min": 3000.0}),
    ("Motors", {"rotor_speeds0": [0.0, float("inf")]}),
    ("SE3Controller", {"kp_att": -1.0}),
    ("SE3Controller", {"kd_pos": [4.0, float("nan")]}),
    ("SE3Controller", {"k_eta": 0.0}),
    ("Trajectory", {"kind": 7}),
    ("Trajectory", {"kind": 1, "radius": [1.0, float("inf")]}),
    ("Trajectory", {"yaw_mode": 5}),
    ("IMU", {"sampling_rate": 0.0}),
    ("IMU", {"gyro_random_walk": [0.0, -1.0]}),
    ("IMU", {"R_BS": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0]}),
    ("IMU", {"R_BS": [1.0, 0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]}),
    ("Mocap", {"vel_artifact_prob": 2.0}),
    ("Mocap", {"att_noise_density": [-1.0]}),
    ("Wind", {"kind": 6}),
    ("Wind", {"kind": 2, "phase": [float("nan")]}),
    ("Wind", {"kind": 3, "max": [1.0, -2.0]}),
    ("Wind", {"kind": 3, "duration": [1.0, 0.0]}),
    ("Wind", {"kind": 3, "nsteps": [5, 0]}),
    ("Wind", {"kind": 4, "airspeed": 0.0}),
    ("Wind", {"kind": 4, "sigma": [1.0, -1.0]}),
    ("Wind", {"kind": 5, "direction": [0.0, 0.0, 0.0]}),
    ("Wind", {"kind": 5, "radius": -1.0}),
]


@pytest.mark.parametrize("name, bad", BAD, ids=[f"{n}-{next(iter(b))}" for n, b in BAD])
def test_parameter_errors_are_the_twins(pair, name, bad):
    a, b = pair(name, **bad)
    for inst in (a, b):
        with pytest.raises(FMICallException):
            inst.init()
    assert a.errors() == b.errors() and len(a.errors()) == 1


def test_take_off_and_landing_on_the_ground_equal_the_twin(pair):
    """Starting on the ground below hover thrust, then lifting off, then falling back (ground contact)."""
    a, b = pair(
        "Multirotor",
        enable_ground=True,
        ground_friction_beta=0.3,
        v0=[0.5, -0.2, 0.0],
        q0=[0.0, 0.0, 0.38268343, 0.92387953],
    )
    a.init(), b.init()
    for k in range(150):
        speeds = [HOVER * (0.8 if k < 30 else 1.1 if k < 80 else 0.5)] * 4
        speeds[0] *= 1.01
        for inst in (a, b):
            inst.set(rotor_speeds=speeds)
            inst.step(0.01)
        for name in ("x", "v", "q", "w", "v_dot", "w_dot"):
            np.testing.assert_allclose(a.get(name), b.get(name), rtol=1e-10, atol=1e-12, err_msg=f"{name} {k}")
    assert b.get("x")[2] == 0.0  # back on the ground


def test_setting_a_parameter_after_initialisation_is_an_error(native):
    inst = Instance(native["Motors"]).init()
    with pytest.raises(FMICallException):
        inst.set(tau_m=0.1)
    assert "tau_m" in inst.errors()[0] and "after initialisation" in inst.errors()[0]
    inst.free()


def test_motor_noise_mean_and_variance(native):
    """With tau_m << h each step's speed is the command plus one fresh draw: their sample moments."""
    std, steps = 7.0, 2500
    inst = Instance(native["Motors"], tau_m=1e-6, motor_noise_std=std, seed=11).init()
    draws = []
    for _ in range(steps):
        inst.step(0.01)
        draws += [s - HOVER for s in inst.get("rotor_speeds", 4)]
    draws = np.array(draws)
    n = draws.size
    assert abs(draws.mean()) < 4 * std / np.sqrt(n)
    assert abs(draws.var() / std**2 - 1) < 4 * np.sqrt(2 / n)
    lag1 = np.corrcoef(draws[:-4], draws[4:])[0, 1]  # the same rotor one step later
    assert abs(lag1) < 4 / np.sqrt(n)
    inst.free()


def test_seeds_and_state_restore_the_generator(native):
    def run(seed, restore=False):
        inst = Instance(native["Motors"], motor_noise_std=5.0, seed=seed).init()
        inst.step(0.01, 7)
        if restore:
            state = inst.slave.getFMUstate()
            first = [inst.step(0.01).get("rotor_speeds", 4) for _ in range(5)]
            inst.slave.setFMUstate(state)
            inst.k -= 5
            second = [inst.step(0.01).get("rotor_speeds", 4) for _ in range(5)]
            inst.slave.freeFMUstate(state)
            inst.free()
            return first, second
        out = [inst.step(0.01).get("rotor_speeds", 4) for _ in range(5)]
        inst.free()
        return out

    assert run(1) == run(1) and run(1) != run(2)
    first, second = run(3, restore=True)
    assert first == second


def test_model_exchange_agrees_with_co_simulation_under_asymmetric_thrust(native):
    """CVode (rtol 1e-10) on the ME interface against the CS doStep's RK4, 1 s, one rotor 2 % up, one 1 % down."""
    speeds = {f"rotor_speeds[{i}]": HOVER * f for i, f in zip((1, 2, 3, 4), (1.02, 1.0, 0.99, 1.0))}
    out = ["x[1]", "x[2]", "x[3]"]
    me = fmpy.simulate_fmu(
        str(native["Multirotor"]),
        fmi_type="ModelExchange",
        solver="CVode",
        relative_tolerance=1e-10,
        stop_time=1.0,
        output_interval=0.01,
        start_values=speeds,
        output=out,
    )
    cs = fmpy.simulate_fmu(
        str(native["Multirotor"]),
        fmi_type="CoSimulation",
        stop_time=1.0,
        output_interval=0.01,
        start_values={**speeds, "substeps": 4},
        output=out,
    )
    assert len(me) == len(cs) == 101
    assert abs(cs["x[2]"][-1]) > 1.0  # it tumbles away
    assert max(np.max(np.abs(me[k] - cs[k])) for k in out) < 1e-6


needs_cmake = pytest.mark.skipif(shutil.which("cmake") is None, reason="fmpy's build_platform_binary needs CMake")


def recompiled(fmu, tmp_path, folder, binary):
    """``fmu`` unzipped into ``tmp_path / folder``, its ``binary`` deleted and rebuilt from sources/ by fmpy."""
    from fmpy.build import build_platform_binary

    unzipped = tmp_path / folder
    with zipfile.ZipFile(fmu) as z:
        z.extractall(unzipped)
    (unzipped / binary).unlink()
    (tmp_path / "cmake").mkdir()
    build_platform_binary(unzipped, build_dir=tmp_path / "cmake")
    return unzipped


@needs_cmake
def test_source_fmu_compiles_with_fmpy(native, tmp_path):
    """fmpy's build_platform_binary (CMake) compiles sources/ into a binary that runs like ours."""
    unzipped = recompiled(native["Motors"], tmp_path, "motors", "binaries/linux64/Motors.so")
    assert (unzipped / "binaries" / "linux64" / "Motors.so").is_file()
    result = fmpy.simulate_fmu(
        str(unzipped),
        stop_time=0.1,
        output_interval=0.01,
        start_values={"cmd_motor_speeds[2]": 2000.0},
        output=["rotor_speeds[2]"],
    )
    expected = 2000.0 + (HOVER - 2000.0) * np.exp(-result["time"] / 0.072)
    np.testing.assert_allclose(result["rotor_speeds[2]"], expected, rtol=1e-12)


def test_master_saves_and_restores_native_plant_state(native):
    plant = load_system(PLANT, stop_time=0.5, resolve_fmu=resolve_native)
    with Master(plant, parameters={"motors.motor_noise_std": 5.0}, seed=3) as m:
        m.step(20)
        s = m.save_state()
        first = m.run().values.copy()
        m.restore_state(s)
        second = m.run().values.copy()
    assert np.array_equal(first, second)


def test_cli_builds_native_fmus(native, capsys):
    from rotorfmu.cli import main

    assert main(["build", "--native"]) in (0, None)
    lines = capsys.readouterr().out.splitlines()
    assert {line.split()[0] for line in lines} >= set(PLANT_FMUS)
    assert all("up to date" in line for line in lines if line.split()[0] in PLANT_FMUS)


def test_a_system_naming_native_fmus_builds_them_on_demand(native):
    path = native["Motors"]
    assert build_on_demand(path) == path


NATIVE_SYSTEM = ROOT / "ssp" / "quadrotor_native.ssd"


def test_native_system_is_the_default_system_on_native_fmus():
    from rotorfmu.native.systems import native_text

    assert NATIVE_SYSTEM.read_text() == native_text((ROOT / "ssp" / "quadrotor.ssd").read_text())


def test_native_system_flies_the_circle_as_the_pythonfmu_system(native, twins):
    ours = load_system(NATIVE_SYSTEM)
    assert {c.name: c.fmu.parent.name for c in ours.components} == {
        "vehicle": "native",
        "motors": "native",
        "controller": "native",
        "trajectory": "native",
        "wind": "native",
        "imu": "native",
        "mocap": "native",
    }
    a, b = simulate(ROOT / "ssp" / "quadrotor.ssd"), simulate(ours)
    assert a.time[-1] == b.time[-1] == 10.0
    xa = np.column_stack([a[f"vehicle.x[{i}]"] for i in (1, 2, 3)])
    xb = np.column_stack([b[f"vehicle.x[{i}]"] for i in (1, 2, 3)])
    assert np.max(np.linalg.norm(xa[:, :2], axis=1)) > 1.4  # it flew the circle
    assert np.max(np.linalg.norm(xa - xb, axis=1)) < 1e-9


def test_controller_equals_the_twin_at_random_states(pair, rng):
    a, b = pair("SE3Controller")
    a.init(), b.init()
    for _ in range(20):
        q = rng.normal(size=4)
        inputs = dict(
            x=rng.normal(size=3),
            v=rng.normal(size=3),
            q=q / np.linalg.norm(q),
            w=rng.normal(size=3),
            flat_x=rng.normal(size=3),
            flat_x_dot=rng.normal(size=3),
            flat_x_ddot=rng.normal(size=3),
            flat_yaw=rng.uniform(-3, 3),
            flat_yaw_dot=rng.normal(),
        )
        for inst in (a, b):
            inst.set(**inputs)
        for name in ("cmd_motor_speeds", "cmd_motor_thrusts", "cmd_moment", "cmd_w", "cmd_v", "cmd_acc"):
            np.testing.assert_allclose(a.get(name), b.get(name), rtol=1e-11, atol=1e-12, err_msg=name)
        qa, qb = np.array(a.get("cmd_q")), np.array(b.get("cmd_q"))
        assert min(np.max(np.abs(qa - qb)), np.max(np.abs(qa + qb))) < 1e-12


@pytest.mark.parametrize(
    "parameters",
    [
        dict(kind=1, yaw_bool=True, radius=[1.5, 0.5, 0.2], freq=[0.2, 0.3, 0.1], center=[0.1, 0.2, 1.0]),
        dict(kind=2, yaw_bool=True, A=2.0, B=0.5, a=0.7, b=1.3, delta=0.3, height=1.0),
        dict(kind=0, x0=[1.0, 2.0, 3.0]),
    ],
    ids=["circle", "lissajous", "hover"],
)
def test_trajectory_equals_the_twin(native, twins, parameters):
    a = Instance(native["Trajectory"], start_time=0.5, **parameters).init()
    b = Instance(twins["Trajectory"], start_time=0.5, **parameters).init()
    names = ("x", "x_dot", "x_ddot", "x_dddot", "x_ddddot", "yaw", "yaw_dot", "yaw_ddot")
    for _ in range(50):
        for name in names:
            np.testing.assert_allclose(a.get(name), b.get(name), rtol=1e-14, atol=1e-14, err_msg=name)
        a.step(0.037), b.step(0.037)
    a.free(), b.free()


def test_sensors_without_noise_equal_the_twins(pair, rng):
    quiet_imu = dict(
        accel_noise_density=[0.0] * 3,
        gyro_noise_density=[0.0] * 3,
        p_BS=[0.01, -0.02, 0.005],
        accel_bias0=[0.1, 0.0, -0.1],
        sampling_rate=50.0,
        R_BS=[0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0],
    )
    quiet_mocap = dict(
        pos_noise_density=[0.0] * 3,
        vel_noise_density=[0.0] * 3,
        att_noise_density=[0.0] * 3,
        rate_noise_density=[0.0] * 3,
        sampling_rate=50.0,
    )
    imu, mocap = pair("IMU", **quiet_imu), pair("Mocap", **quiet_mocap)
    for inst in (*imu, *mocap):
        inst.init()
    for k in range(12):
        q = rng.normal(size=4)
        state = dict(q=q / np.linalg.norm(q), w=rng.normal(size=3))
        for inst in imu:
            inst.set(**state, v_dot=[0.1 * k, 0.0, 0.2], w_dot=[1.0, -2.0, 0.5])
        for inst in mocap:
            inst.set(**state, x=[k, 1.0, 2.0], v=[0.5, 0.0, -k])
        for name in ("accel", "gyro", "accel_true", "gyro_true"):
            np.testing.assert_allclose(imu[0].get(name), imu[1].get(name), rtol=1e-13, atol=1e-14, err_msg=name)
        for name in ("x_measured", "v_measured", "q_measured", "w_measured"):
            np.testing.assert_allclose(mocap[0].get(name), mocap[1].get(name), rtol=1e-13, atol=1e-14, err_msg=name)
        for inst in (*imu, *mocap):
            inst.step(0.01)  # at 50 Hz every other point takes a sample: the outputs hold in between


def test_imu_noise_mean_and_variance(native):
    """Hovering level: accel = (0, 0, g) + sigma n with sigma = density sqrt(f_s / 2)."""
    density, rate, samples = 0.002, 100.0, 3000
    inst = Instance(
        native["IMU"], accel_noise_density=[density] * 3, gyro_noise_density=[0.0] * 3, sampling_rate=rate, seed=5
    ).init()
    errors = []
    for _ in range(samples):
        errors.append(np.array(inst.get("accel")) - [0.0, 0.0, 9.81])
        inst.step(0.01)
    errors = np.array(errors)
    sigma = density * np.sqrt(rate / 2)
    n = len(errors)
    assert np.all(np.abs(errors.mean(axis=0)) < 4 * sigma / np.sqrt(n))
    assert np.all(np.abs(errors.var(axis=0) / sigma**2 - 1) < 4 * np.sqrt(2 / n))
    assert abs(np.corrcoef(errors[:, 0], errors[:, 1])[0, 1]) < 4 / np.sqrt(n)
    inst.free()


def test_mocap_streams_differ_from_the_imus_for_one_seed(native):
    """Each FMU seeds its generator with its own stream name: one --seed, independent noise."""
    imu = Instance(native["IMU"], accel_noise_density=[1.0] * 3, seed=1).init()
    mocap = Instance(native["Mocap"], pos_noise_density=[1.0] * 3, seed=1).init()
    a = np.array(imu.get("accel")) - [0.0, 0.0, 9.81]
    b = np.array(mocap.get("x_measured"))
    assert not np.allclose(a / np.sqrt(50.0), b / np.sqrt(50.0))
    imu.free(), mocap.free()


def test_wind_sinusoid_equals_the_twin(pair):
    a, b = pair(
        "Wind",
        kind=2,
        mean=[1.0, 0.0, -0.5],
        amplitudes=[1.0, 2.0, 0.5],
        frequencies=[0.5, 0.2, 1.0],
        phase=[0.0, 0.3, 0.1],
        lead_time=0.01,
    )
    a.init(), b.init()
    for _ in range(40):
        np.testing.assert_allclose(a.get("wind"), b.get("wind"), rtol=1e-14, atol=1e-15)
        a.step(0.01), b.step(0.01)


@pytest.fixture(scope="module")
def native3():
    return {name: native_build.build_native_fmu(name, fmi_version=3) for name in ALL}


@pytest.mark.parametrize("name", ALL)
def test_fmi3_archives_validate_and_carry_a_build_description(native3, name):
    assert validate_fmu(str(native3[name])) == []
    with zipfile.ZipFile(native3[name]) as z:
        members = z.namelist()
    assert f"binaries/x86_64-linux/{name}.so" in members and "sources/buildDescription.xml" in members
    md = fmpy.read_model_description(str(native3[name]))
    assert md.fmiVersion == "3.0" and md.coSimulation is not None
    assert (md.modelExchange is not None) == bool(getattr(native_build.model_module(name), "STATE_VARIABLES", ()))


def test_fmi3_co_simulation_and_model_exchange_run_in_fmpy(native, native3):
    speeds = {f"rotor_speeds[{i}]": HOVER * f for i, f in zip((1, 2, 3, 4), (1.02, 1.0, 0.99, 1.0))}
    out = ["x[1]", "x[2]", "x[3]", "q[4]"]
    cs2 = fmpy.simulate_fmu(
        str(native["Multirotor"]), stop_time=1.0, output_interval=0.01, start_values=speeds, output=out
    )
    cs3 = fmpy.simulate_fmu(
        str(native3["Multirotor"]), stop_time=1.0, output_interval=0.01, start_values=speeds, output=out
    )
    me3 = fmpy.simulate_fmu(
        str(native3["Multirotor"]),
        fmi_type="ModelExchange",
        solver="CVode",
        relative_tolerance=1e-10,
        stop_time=1.0,
        output_interval=0.01,
        start_values=speeds,
        output=out,
    )
    for k in out:
        assert np.array_equal(cs2[k], cs3[k])  # one source, two interfaces
        assert np.max(np.abs(me3[k] - cs3[k])) < 1e-6


def test_fmi3_closed_loop_components_run_in_fmpy(native3):
    r = fmpy.simulate_fmu(
        str(native3["Trajectory"]),
        stop_time=2.0,
        output_interval=0.1,
        start_values={"kind": 1, "radius[1]": 1.5},
        output=["x[1]", "time"],
    )
    np.testing.assert_allclose(r["x[1]"], 1.5 * np.cos(2 * np.pi * 0.2 * r["time"]), rtol=0, atol=1e-14)


@needs_cmake
def test_fmi3_source_fmu_compiles_with_fmpy(native3, tmp_path):
    unzipped = recompiled(native3["Motors"], tmp_path, "motors3", "binaries/x86_64-linux/Motors.so")
    result = fmpy.simulate_fmu(
        str(unzipped),
        stop_time=0.1,
        output_interval=0.01,
        start_values={"cmd_motor_speeds[2]": 2000.0},
        output=["rotor_speeds[2]"],
    )
    expected = 2000.0 + (HOVER - 2000.0) * np.exp(-result["time"] / 0.072)
    np.testing.assert_allclose(result["rotor_speeds[2]"], expected, rtol=1e-12)


def _just_outside(v):
    """A value just outside the first declared bound of a twin's variable."""
    step = 1 if v.type == "Integer" else 1e-3 * max(1.0, abs(v.min if v.min is not None else v.max))
    if v.min is not None:
        return v.min if v.min_strict else v.min - step
    return v.max if v.max_strict else v.max + step


@pytest.mark.parametrize("name", ALL)
def test_declared_bounds_come_from_the_twins_table_with_its_messages(native, twins, name):
    from rotorfmu.native.twins import twin

    bounded = [v for v in twin(name).table().variables if v.min is not None or v.max is not None]
    for v in bounded:
        a, b = Instance(native[name], **{v.name: _just_outside(v)}), Instance(twins[name], **{v.name: _just_outside(v)})
        for inst in (a, b):
            with pytest.raises(FMICallException):
                inst.init()
        assert a.errors() == b.errors() and len(a.errors()) == 1, v.name
        a.free(), b.free()


@pytest.mark.parametrize("mode", range(7))
def test_control_abstraction_equals_the_twin_in_every_mode(pair, rng, mode):
    a, b = pair("ControlAbstraction", control_abstraction=mode, k_w=2.0, kp_att=2500.0)
    a.init(), b.init()
    for _ in range(10):
        q, cmd_q = rng.normal(size=4), rng.normal(size=4)
        inputs = dict(
            v=rng.normal(size=3),
            q=q / np.linalg.norm(q),
            w=rng.normal(size=3),
            cmd_motor_speeds=rng.uniform(1000, 2000, 4),
            cmd_motor_thrusts=rng.uniform(0.01, 0.1, 4),
            cmd_thrust=rng.uniform(0.2, 0.4),
            cmd_moment=1e-4 * rng.normal(size=3),
            cmd_q=cmd_q / np.linalg.norm(cmd_q),
            cmd_w=rng.normal(size=3),
            cmd_v=rng.normal(size=3),
            cmd_acc=rng.normal(size=3) + [0, 0, 9.81],
        )
        for inst in (a, b):
            inst.set(**inputs)
        np.testing.assert_allclose(a.get("motor_speeds_command"), b.get("motor_speeds_command"), rtol=1e-11, atol=1e-9)


@pytest.mark.parametrize(
    "parameters",
    [
        dict(
            kind=3,
            min=[-1.0, 0.0, -0.5],
            max=[1.0, 2.0, 0.5],
            duration=[0.1, 0.25, 0.07],
            nsteps=[5, 3, 1],
            lead_time=0.01,
            mean=[0.5, 0.0, 0.0],
        ),
        dict(kind=5, mag=3.0, direction=[1.0, 1.0, 0.0], radius=0.5, mean=[0.0, 0.0, 0.1]),
        dict(kind=1, mean=[1.0, -2.0, 0.3]),
    ],
    ids=["ladder", "tunnel", "constant"],
)
def test_deterministic_winds_equal_the_twin(pair, parameters):
    a, b = pair("Wind", **parameters)
    a.init(), b.init()
    for k in range(80):
        x = [0.05 * k - 1.0, 0.6 - 0.03 * k, 0.2]
        a.set(x=x), b.set(x=x)
        np.testing.assert_allclose(a.get("wind"), b.get("wind"), rtol=1e-15, atol=1e-15, err_msg=str(k))
        a.step(0.01), b.step(0.01)


def test_dryden_statistics_and_spectrum_follow_the_transfer_functions(native):
    """Variance sigma^2, the longitudinal autocorrelation sigma^2 exp(-tau/T), and the Welch spectrum of the
    u and w gusts against the Dryden PSDs of rotorfmu.models.wind (their shaping filters' transfer functions)."""
    from scipy.signal import welch

    from rotorfmu.models.wind import dryden_psd, dryden_scale_lengths

    sigma, airspeed, altitude, h, steps = [1.0, 0.7, 0.5], 20.0, 2.0, 0.01, 200000
    inst = Instance(native["Wind"], kind=4, sigma=sigma, airspeed=airspeed, altitude=altitude, seed=3).init()
    vr = [inst.variables[f"wind[{i}]"].valueReference for i in (1, 2, 3)]
    series = np.empty((steps, 3))
    for k in range(steps):
        series[k] = inst.slave.getReal(vr)
        inst.slave.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
    inst.free()
    T = np.array(dryden_scale_lengths(altitude)) / airspeed
    variance = series.var(axis=0)
    np.testing.assert_allclose(variance, np.square(sigma), rtol=0.08)
    u = series[:, 0] - series[:, 0].mean()
    for lag in (5, 20, 50):
        r = np.mean(u[:-lag] * u[lag:]) / sigma[0] ** 2
        assert abs(r - np.exp(-lag * h / T[0])) < 0.06, (lag, r)
    f, P = welch(series, fs=1 / h, nperseg=4096, axis=0)
    omega = 2 * np.pi * f
    for axis, component in ((0, "u"), (1, "v"), (2, "w")):
        band = (omega > 0.6) & (omega < 30.0)
        theory = np.array([dryden_psd(component, w, sigma[axis], T[axis]) for w in omega[band]])
        measured = P[band, axis] / (2 * np.pi)  # (m/s)^2/Hz -> (m/s)^2/(rad/s)
        # averaged over bands of 0.6 to 30 rad/s, the estimate is within 12 % of the transfer function's
        edges = np.geomspace(0.6, 30.0, 7)
        for lo, hi in zip(edges[:-1], edges[1:]):
            sel = (omega[band] >= lo) & (omega[band] < hi)
            ratio = measured[sel].mean() / theory[sel].mean()
            assert abs(ratio - 1) < 0.12, (component, lo, ratio)


@pytest.mark.parametrize(
    "name, parameters, output",
    [
        ("Wind", dict(kind=4, sigma=[1.0, 1.0, 1.0], airspeed=5.0), "wind"),
        ("Wind", dict(kind=3, random_flag=True, duration=[0.02, 0.03, 0.05], nsteps=[7, 7, 7]), "wind"),
        ("IMU", dict(accel_random_walk=[0.1] * 3, gyro_noise_density=[0.01] * 3), "accel"),
        ("Mocap", dict(with_artifacts=True, vel_artifact_prob=0.5), "v_measured"),
    ],
    ids=["dryden", "random ladder", "imu", "mocap"],
)
def test_a_restored_state_replays_the_noise_bit_for_bit(native, name, parameters, output):
    inst = Instance(native[name], seed=7, **parameters).init()
    inst.step(0.01, 5)
    state = inst.slave.getFMUstate()
    first = [inst.step(0.01).get(output) for _ in range(8)]
    inst.slave.setFMUstate(state)
    inst.k -= 8
    second = [inst.step(0.01).get(output) for _ in range(8)]
    inst.slave.freeFMUstate(state)
    inst.free()
    assert first == second and len({tuple(x) for x in first}) > 1


def test_the_shipped_systems_native_folder_stands_for_the_native_build_folder(tmp_path, monkeypatch):
    from rotorfmu.paths import shipped_fmu_dir

    monkeypatch.setenv("ROTORFMU_FMU_DIR", str(tmp_path))
    built = build_on_demand(shipped_fmu_dir() / "native" / "Motors.fmu")
    assert built == tmp_path / "native" / "Motors.fmu" == native_build.fmu_path("Motors") and built.is_file()
    stranger = shipped_fmu_dir() / "native" / "NotOurs.fmu"
    assert build_on_demand(stranger) == stranger


def test_in_initialization_mode_outputs_follow_the_values_set_there(native, twins, native3, tmp_path):
    """FMI 2.0 section 4.2.4, FMI 3.0 section 4.2.3: in Initialization Mode the outputs are computed from the
    parameters and inputs set so far (the Motors reported rotor_speeds_dot = 0 until exitInitializationMode).
    Parameters that fail the checks leave the start values there, and exitInitializationMode names them once."""
    from fmpy import extract, read_model_description
    from fmpy.fmi3 import FMU3Slave

    command, w0, tau = [2000.0, 1900.0, 1800.0, 1700.0], 1788.55, 0.05
    expected = [(c - w0) / tau for c in command]
    for fmu in (native["Motors"], twins["Motors"]):
        motors = Instance(fmu, tau_m=tau, rotor_speeds0=[w0] * 4)  # in Initialization Mode
        motors.set(cmd_motor_speeds=command)
        np.testing.assert_allclose(motors.get("rotor_speeds_dot", 4), expected, rtol=1e-12)
        motors.set(tau_m=2 * tau)
        np.testing.assert_allclose(motors.get("rotor_speeds_dot", 4), [e / 2 for e in expected], rtol=1e-12)
        motors.set(tau_m=-1.0)
        motors.get("rotor_speeds_dot", 4)
        assert not motors.logs  # reported by exitInitializationMode, once
        with pytest.raises(FMICallException):
            motors.init()
        assert [m for _, m in motors.logs] == ["tau_m = -1.0 violates tau_m > 0"], motors.logs
        motors.free()
    md = read_model_description(str(native3["Motors"]))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slave = FMU3Slave(
        guid=md.guid,
        unzipDirectory=extract(str(native3["Motors"]), unzipdir=str(tmp_path / "m3")),
        modelIdentifier="Motors",
    )
    slave.instantiate()
    slave.enterInitializationMode()
    slave.setFloat64([vr["tau_m"]], [tau])
    slave.setFloat64([vr[f"rotor_speeds0[{i}]"] for i in range(1, 5)], [w0] * 4)
    slave.setFloat64([vr[f"cmd_motor_speeds[{i}]"] for i in range(1, 5)], command)
    got = slave.getFloat64([vr[f"rotor_speeds_dot[{i}]"] for i in range(1, 5)])
    np.testing.assert_allclose(got, expected, rtol=1e-12)
    slave.exitInitializationMode()
    slave.terminate()
    slave.freeInstance()
