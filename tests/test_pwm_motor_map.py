"""The PwmMotorMap FMU and the PWM-driven plant ``ssp/crazyflie_pwm.ssd`` on a real Crazyflie flight.

The FMU (pythonfmu and native, FMI 2.0 and 3.0) is held to fmpy's validator and to the
map written out by hand; the system to the SSP schemas; ``replay``'s open-loop flights
through it to the Python path it replaced (the map applied in Python, the commands set
on the Motors FMU of ``ssp/quadrotor_plant.ssd``) and to the real flight's positions.
"""

import re
from pathlib import Path

import numpy as np
import pytest

from rotorfmu.calibration import fit, logs, model, parameters, replay
from rotorfmu.cosim import schema
from rotorfmu.cosim.master import Master
from rotorfmu.cosim.system import load_system
from rotorfmu.errors import UserError
from rotorfmu.paths import systems_dir
from rotorfmu.provision import build_on_demand, resolve_native
from tests.support.cli import refused, rotorfmu

DATA = Path(__file__).parent / "data" / "nanobench"
PWM_SYSTEM = systems_dir() / "crazyflie_pwm.ssd"
FORSTER = {"omega_0": 380.8359, "k_pwm": 0.04076521 * 65535, "k_pwm_volt": 0.0}


def _fmus():
    from rotorfmu.build import build_fmu
    from rotorfmu.native import build_native_fmu

    return {
        "pythonfmu": build_fmu("PwmMotorMap"),
        "native fmi2": build_native_fmu("PwmMotorMap"),
        "native fmi3": build_native_fmu("PwmMotorMap", fmi_version=3),
    }


@pytest.fixture(scope="module")
def fmus():
    return _fmus()


@pytest.mark.parametrize("kind", ["pythonfmu", "native fmi2", "native fmi3"])
def test_fmu_validates_and_maps_pwm_and_voltage(fmus, kind):
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmus[kind])) == []
    coefficients = {"omega_0": 250.0, "k_pwm": 2000.0, "k_pwm_volt": 150.0}
    pwm = {"pwm[1]": 65535.0, "pwm[2]": 0.0, "pwm[3]": 20000.0, "pwm[4]": 41000.0, "pwm[5]": 9000.0}
    result = simulate_fmu(
        str(fmus[kind]),
        stop_time=0.02,
        output_interval=0.01,
        start_values={**coefficients, **pwm, "vbat": 3.6},
        output=[f"cmd_motor_speeds[{i}]" for i in range(1, 6)],
    )
    expected = [250.0 + (2000.0 + 150.0 * 3.6) * u / 65535 if u > 0 else 0.0 for u in list(pwm.values())[:4]]
    # slot 5 is past num_rotors = 4: unused, 0 whatever its PWM
    assert [result[-1][f"cmd_motor_speeds[{i}]"] for i in range(1, 6)] == pytest.approx(expected + [0.0], rel=1e-15)


def test_every_value_the_fit_may_return_is_one_the_fmu_takes():
    """The fit's bounds on the map (and its delay) lie within the bounds the FMU declares."""
    from rotorfmu.declarations import fmu_class

    table = fmu_class("PwmMotorMap").table()
    bounded = [p for p in model.PARAMETERS if p.name in parameters.PWM_MAP]
    assert {p.name for p in bounded} >= {"omega_0", "k_pwm", "k_pwm_volt"}
    for p in bounded:
        variable = table.variables[table.slots[p.name]]
        assert variable.unit == p.unit and variable.admits(p.lower) and variable.admits(p.upper), p.name


@pytest.mark.parametrize("resolve", [build_on_demand, resolve_native], ids=["pythonfmu", "native"])
@pytest.mark.parametrize("delay, lag", [(0.0, 0), (0.03, 3), (0.024, 2)])
def test_delay_line_holds_the_drive_round_delay_over_h_steps(resolve, delay, lag):
    """At each point the map reads the drive set round(pwm_delay / h) points before (before the first: the first)."""
    system = load_system(PWM_SYSTEM, resolve_fmu=resolve)
    drive = [(1000.0 * (j + 1), 3.0 + 0.1 * j) for j in range(8)]
    with Master(system, parameters={"esc.pwm_delay": delay, "esc.k_pwm_volt": 50.0}) as master:
        inputs = master.accessor(["esc.pwm[1]", "esc.vbat"])
        commands = []
        for values in drive:
            inputs.set(values)
            master.resolve()
            commands.append(master.get("esc.cmd_motor_speeds[1]"))
            master.step()
    read = [drive[max(j - lag, 0)] for j in range(len(drive))]
    assert commands == pytest.approx([FORSTER["omega_0"] + u / 65535 * (FORSTER["k_pwm"] + 50.0 * v) for u, v in read])


def test_delay_line_is_the_same_in_every_build(fmus):
    """fmpy drives each build alone (its own input timing): the three give the same commands, point for point."""
    from fmpy import simulate_fmu

    signal = np.array(
        [(0.0, 10000.0, 3.0), (0.045, 10000.0, 3.0), (0.045, 40000.0, 4.0), (1.0, 40000.0, 4.0)],
        dtype=[("time", float), ("pwm[1]", float), ("vbat", float)],
    )
    runs = {}
    for kind, path in fmus.items():
        for delay in (0.0, 0.03):
            result = simulate_fmu(
                str(path),
                stop_time=0.15,
                step_size=0.01,
                output_interval=0.01,
                start_values={"pwm_delay": delay, "k_pwm_volt": 100.0},
                input=signal,
                output=["cmd_motor_speeds[1]"],
            )
            runs[kind, delay] = result["cmd_motor_speeds[1]"]
    for kind in fmus:
        for delay in (0.0, 0.03):
            assert np.array_equal(runs[kind, delay], runs["native fmi3", delay]), (kind, delay)
        # delayed, the step arrives later (how many points in fmpy's record depends on its input timing;
        # the points themselves are test_delay_line_holds_the_drive_round_delay_over_h_steps')
        arrive = [int(np.argmax(runs[kind, d] == runs[kind, d][-1])) for d in (0.0, 0.03)]
        assert arrive[1] > arrive[0]


@pytest.mark.parametrize(
    "name, value, bound",
    [("pwm[2]", 65536.0, "pwm[2] = 65536.0 violates 0 <= pwm[2] <= 65535"), ("vbat", -0.5, "0 <= vbat <= 60")],
)
def test_out_of_range_drive_fails_naming_the_bound(fmus, name, value, bound):
    """Set before the run (exitInitializationMode) and during it (doStep), in every build: one line, the bound."""
    from fmpy import simulate_fmu

    during = np.array(
        [(0.0, 30000.0 if name == "pwm[2]" else 3.7), (0.015, value)], dtype=[("time", float), (name, float)]
    )
    for kind, path in fmus.items():
        for start_values, signal in (({name: value}, None), ({}, during)):
            messages = []
            with pytest.raises(Exception, match="status 3"):
                simulate_fmu(
                    str(path),
                    stop_time=0.05,
                    output_interval=0.01,
                    start_values=start_values,
                    input=signal,
                    logger=lambda *a, into=messages: into.append(a),
                )
            errors = [m for m in messages if bound in str(m)]
            assert len(errors) == 1, (kind, start_values, messages)
    # our master refuses the value before the FMU sees it, naming the variable and its bound
    system = load_system(PWM_SYSTEM, resolve_fmu=build_on_demand)
    with Master(system) as master:
        master.step()
        with pytest.raises(UserError, match=rf"esc\.{re.escape(name)}: .* the variable's (min 0|max 65535)"):
            master.set(f"esc.{name}", value)


@pytest.mark.parametrize(
    "assignment, bound",
    [("esc.vbat=-1", "below the variable's min 0"), ("esc.pwm[3]=70000", "above the variable's max 65535")],
)
def test_out_of_range_drive_on_the_command_line_is_one_line(assignment, bound):
    result = rotorfmu("simulate", PWM_SYSTEM, "--stop-time", "0.02", "--set", assignment, "--quiet")
    refused(result, assignment.partition("=")[0], bound)


POSITION = ["vehicle.x[1]", "vehicle.x[2]", "vehicle.x[3]"]


def test_system_validates_and_flies_as_the_speed_driven_plant():
    """Its PWM held at the speeds ssp/quadrotor_plant.ssd commands: the same flight (it rolls away to -y)."""
    assert schema.validate(PWM_SYSTEM) == []
    system = load_system(PWM_SYSTEM, resolve_fmu=build_on_demand)
    assert [c.name for c in system.structure.components] == ["esc", "motors", "vehicle"]
    plant = load_system(systems_dir() / "quadrotor_plant.ssd", resolve_fmu=build_on_demand)
    with Master(system, record=POSITION) as master:
        ours = master.run(2.0)
    with Master(plant, record=POSITION) as master:
        theirs = master.run(2.0)
    flown = np.column_stack([ours[n] for n in POSITION])
    assert np.abs(flown - np.column_stack([theirs[n] for n in POSITION])).max() < 1e-9
    assert flown[-1, 1] < -0.05  # it moved


def test_libcosim_flies_the_packed_system_as_our_jacobi_master(tmp_path):
    """An engine we did not write: the packed system in libcosim, our Jacobi master's vehicle within 1e-6 m."""
    import json
    import subprocess
    import sys

    from rotorfmu.cosim import archive
    from rotorfmu.cosim.ssd import read_ssd

    structure = read_ssd(PWM_SYSTEM)
    fmus = {c.name: build_on_demand(structure.resolve(c.source)) for c in structure.components}
    ssp = archive.pack(structure, tmp_path / "crazyflie_pwm.ssp", fmus)
    done = subprocess.run(
        [sys.executable, "-m", "support.libcosim_run", str(ssp), "200", *POSITION],
        cwd=Path(__file__).parent,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    theirs = json.loads(done.stdout)
    with Master(ssp, algorithm="jacobi", record=POSITION, instance_prefix="rotorfmu_") as master:
        ours = master.run(2.0)
    for name in POSITION:
        assert len(theirs[name][2]) == 201
        assert np.max(np.abs(np.array(theirs[name][2]) - ours[name])) < 1e-6, name
    assert abs(ours["vehicle.x[2]"][-1]) > 0.05


def test_resolve_carries_an_input_set_at_a_point_through_the_connections():
    system = load_system(PWM_SYSTEM, resolve_fmu=build_on_demand)
    with Master(system) as master:
        master.step()
        before = master.get("motors.cmd_motor_speeds[1]")
        master.set("esc.pwm[1]", 50000.0)
        assert master.get("motors.cmd_motor_speeds[1]") == before  # carried at the next point's visits only
        master.resolve()
        assert master.get("motors.cmd_motor_speeds[1]") == master.get("esc.cmd_motor_speeds[1]") != before
        assert master.get("vehicle.rotor_speeds_dot[1]") == master.get("motors.rotor_speeds_dot[1]")
    with Master(system, algorithm="jacobi") as master, pytest.raises(UserError, match="Jacobi"):
        master.resolve()


# Fitted by rotorfmu.calibration.fit on the circle and the figure-eight (every 6th flying row, 40
# evaluations, as tests/test_calibration.py does), rounded: the oval below is a flight it never saw.
FITTED = {
    "omega_0": 990.058,
    "k_pwm": 349.282,
    "k_pwm_volt": 116.206,
    "tau_m": 0.0243597,
    "k_d": 1.84881e-06,
    "k_z": 0.0,
    "c_Dxy": 0.0,
    "c_Dz": 0.0,
    "accel_bias_x": 0.0312134,
    "accel_bias_y": 0.0422797,
    "accel_bias_z": 1.64117,
    "com_x": -6.10308e-05,
    "com_y": 0.000564708,
    "Ixx": 9.99941e-05,
    "Iyy": 1e-4,
    "k_m": 1.51143e-12,
}


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    values = {**model.as_dict(model.start_vector()), **FITTED}
    result = fit.Fit(model.crazyflie(), values, {}, [], [], 0, np.zeros(3))
    return result, parameters.write_parameter_sets(result, tmp_path_factory.mktemp("fit") / "fitted.ssv")


@pytest.fixture(scope="module")
def oval():
    return logs.read_log(DATA / "B7_oval_fast_rep2.csv.gz")


def test_fitted_set_binds_to_the_system(fitted, tmp_path):
    """``fitted.ssv``'s names are the system's: bound by prefix in an .ssd, each lands on its component."""
    from rotorfmu.cosim.ssd import write_ssd
    from rotorfmu.cosim.ssv import read_ssv
    from rotorfmu.systems.pwm import pwm_plant

    result, files = fitted
    names = read_ssv(files["system"]).as_dict()
    assert {name.partition(".")[0] for name in names} == {"esc", "motors", "vehicle"}
    assert names["esc.k_pwm_volt"] == result.values["k_pwm_volt"] and names["motors.tau_m"] == result.values["tau_m"]
    path = tmp_path / "fitted.ssd"
    (tmp_path / "vehicles").symlink_to(systems_dir() / "vehicles")
    write_ssd(pwm_plant(fmu_dir=str(systems_dir() / "../fmus/build"), fitted=str(files["system"])), path)
    assert schema.validate(path) == []
    system = load_system(path, resolve_fmu=build_on_demand)
    with Master(system) as master:
        master.initialize()
        for name, value in names.items():
            assert master.get(name) == pytest.approx(value, rel=1e-15), name


def _python_path(result, files, log, rows, steps, h=0.01):
    """What replay did before the PwmMotorMap FMU: the map by hand, its commands set on ssp/quadrotor_plant.ssd's
    Motors; the vehicle's rotor acceleration input set with them (the connection carries it only at the next point);
    a delay as the FMU's sampled line."""
    from rotorfmu.cosim.ssv import read_ssv

    plant = load_system(systems_dir() / "quadrotor_plant.ssd", resolve_fmu=build_on_demand)
    base = {f"{c}.{k}": v for c in ("vehicle", "motors") for k, v in read_ssv(files[c]).as_dict().items()}
    v = result.values
    _, _, speeds = model.predict(result.vehicle, v, log)
    lag = round(v.get("pwm_delay", 0.0) / h)
    out = []
    for k in rows:
        with Master(plant, parameters={**base, **replay.start_values(log, k, speeds[k])}) as master:
            held = replay.held_rows(log, k, steps, h)
            for j in range(steps):
                row = held[max(j - lag, 0)]  # the drive lag points before, the first before there are so many
                volts = log.battery_voltage[row]
                for i, u in enumerate(log.pwm[row], start=1):
                    command = v["omega_0"] + u * (v["k_pwm"] + v["k_pwm_volt"] * volts) if u > 0 else 0.0
                    master.set(f"motors.cmd_motor_speeds[{i}]", command)
                    master.set(f"vehicle.rotor_speeds_dot[{i}]", master.get(f"motors.rotor_speeds_dot[{i}]"))
                master.step()
            out.append([master.get(f"vehicle.x[{i}]") for i in (1, 2, 3)])
    return np.array(out)


def test_replay_flies_the_pwm_fmus_as_the_python_path_and_the_real_flight(fitted, oval):
    result, files = fitted
    flying = np.flatnonzero(oval.flying)
    rows = flying[(flying > 1000) & (flying < 2600)][::160]  # 16 s of the held-out oval, 10 starts
    fmus = replay.open_loop(result, files, oval, 0.5, rows)
    python = _python_path(result, files, oval, rows, 50)
    assert np.abs(fmus - python).max() < 1e-9
    # physically right: 0.5 s ahead the vehicle is 0.5 m (RMS) on; the open-loop plant lands within 0.25 m
    # (the README's 0.5 s position RMSE on this flight is 0.18 m, fitted on three flights), half that of standing still
    ahead = np.searchsorted(oval.time, oval.time[rows] + 0.5 - 1e-6)
    truth = oval.position[ahead]
    rmse = np.sqrt(np.mean(np.sum((fmus - truth) ** 2, axis=1)))
    moved = np.sqrt(np.mean(np.sum((oval.position[rows] - truth) ** 2, axis=1)))
    assert moved > 0.4 and rmse < 0.25 and rmse < 0.5 * moved, (rmse, moved)


def test_replay_with_a_pwm_delay_flies_the_delay_line(fitted, oval, tmp_path):
    result, _ = fitted
    delayed = fit.Fit(result.vehicle, {**result.values, "pwm_delay": 0.03}, {}, [], [], 0, np.zeros(3))
    files = parameters.write_parameter_sets(delayed, tmp_path / "delayed.ssv")
    rows = np.flatnonzero(oval.flying)[1200:2400:400]
    fmus = replay.open_loop(delayed, files, oval, 0.3, rows)
    assert np.abs(fmus - _python_path(delayed, files, oval, rows, 30)).max() < 1e-9
    undelayed = replay.open_loop(result, parameters.write_parameter_sets(result, tmp_path / "u.ssv"), oval, 0.3, rows)
    assert np.abs(fmus - undelayed).max() > 1e-4  # the delay acts


def test_replay_flies_the_centre_of_mass_of_the_fit_it_is_given(fitted, oval, tmp_path):
    """A fit trimmed on the flight (another centre of mass) flies its own rotor positions over the set's."""
    result, files = fitted
    trimmed = fit.Fit(result.vehicle, {**result.values, "com_x": 0.004}, {}, [], [], 0, np.zeros(3))
    rows = np.flatnonzero(oval.flying)[1200:2400:600]
    over_the_set = replay.open_loop(trimmed, files, oval, 0.3, rows)
    own_set = replay.open_loop(trimmed, parameters.write_parameter_sets(trimmed, tmp_path / "t.ssv"), oval, 0.3, rows)
    assert np.array_equal(over_the_set, own_set)
    assert np.abs(over_the_set - replay.open_loop(result, files, oval, 0.3, rows)).max() > 1e-3


def test_replay_on_the_command_line_flies_the_fitted_system(fitted, tmp_path):
    _, files = fitted
    out = tmp_path / "pred.csv"
    flight = DATA / "B7_oval_fast_rep2.csv.gz"
    result = rotorfmu(
        "replay", flight, "--parameters", files["system"], "--horizon", "0.5", "--every", "600", "--out", out
    )
    assert result.returncode == 0, result.stderr
    assert "0.5 s open-loop position RMSE" in result.stdout
    table = np.genfromtxt(out, delimiter=",", names=True)
    done = np.isfinite(table["x_pred3"])
    assert 4 <= done.sum() <= 8
    miss = np.sqrt((table["x_pred1"] - table["x_measured1"]) ** 2 + (table["x_pred3"] - table["x_measured3"]) ** 2)
    assert np.all(miss[done] < 0.5)
    # a set that is not the system's: one line naming it
    refused(rotorfmu("replay", flight, "--parameters", files["vehicle"], "--out", out), "fitted_vehicle.ssv")
