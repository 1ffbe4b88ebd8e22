"""``rotorfmu simulate`` and ``rotorfmu pack`` as a user runs them (subprocess).

Every bad input must be refused before the run with one line on stderr, exit code 2
and no traceback; an FMU failing mid-run exits 1 and keeps the results so far.
"""

import numpy as np
import pytest

from rotorfmu.cosim import Results
from rotorfmu.cosim.ssd import Connection, Connector, ParameterBinding
from rotorfmu.cosim.ssv import ParameterSet
from support import systems
from support.cli import REPO, refused, rotorfmu


def loop():
    return systems.loop_structure()


def without_feedback():
    s = systems.loop_structure()
    s.connections = [c for c in s.connections if c.end_connector != "u"]
    return s


def edit(change):
    s = loop() if change.__name__.startswith("loop_") else without_feedback()
    change(s)
    return s


def loop_missing_fmu(s):
    s.component("lag").source = "/nowhere/ToyLag.fmu"


def loop_unknown_element(s):
    s.connections.append(Connection("ghost", "y", "int", "b"))


def loop_unknown_connector(s):
    s.connections[0].start_connector = "yy"


def loop_connector_not_in_fmu(s):
    s.component("lag").connectors.append(Connector("zz", "output"))


def loop_connector_kind_mismatch(s):
    s.component("lag").connectors[0].kind = "output"


def loop_connector_unit_mismatch(s):
    s.component("lag").connectors[0].unit = "s"


def type_mismatch(s):
    s.connections.append(Connection("int", "count", "lag", "u"))


def causality_mismatch(s):
    s.component("int").connectors.append(Connector("a", "input"))
    s.connections.append(Connection("int", "b", "lag", "u"))


def unit_mismatch(s):
    s.connections = [Connection("lag", "y", "int", "a")]


def loop_fed_twice(s):
    s.connections.append(Connection("lag", "ydot", "int", "a"))


def algebraic_loop(s):
    s.connections = [Connection("lag", "ydot", "int", "b"), Connection("int", "d", "lag", "u")]


def loop_binding_unknown_name(s):
    s.component("int").bindings.append(ParameterBinding(values=ParameterSet("extra").add("nope", 1.0)))


def loop_binding_to_output(s):
    s.component("int").bindings.append(ParameterBinding(values=ParameterSet("extra").add("p", 1.0)))


def loop_binding_wrong_type(s):
    s.component("lag").bindings.append(ParameterBinding(values=ParameterSet("extra").add("seed", 1.5)))


def loop_binding_missing_ssv(s):
    s.component("lag").bindings.append(ParameterBinding(source="missing.ssv"))


def loop_component_step_odd(s):
    s.component("int").step_size = 0.15


def loop_component_step_not_dividing(s):
    s.component("int").step_size = 0.3


CASES = [
    (loop_missing_fmu, ["'lag'", "/nowhere/ToyLag.fmu not found"]),
    (loop_unknown_element, ["ghost.y -> int.b", "no component 'ghost'"]),
    (loop_unknown_connector, ["lag.yy -> int.a", "component 'lag' has no connector 'yy'"]),
    (loop_connector_not_in_fmu, ["connector 'zz'", "has no variable 'zz'"]),
    (loop_connector_kind_mismatch, ["connector 'u'", "declared output but the FMU variable is an input"]),
    (loop_connector_unit_mismatch, ["connector 'u'", "unit 's' differs from the FMU's unit 'm'"]),
    (type_mismatch, ["int.count -> lag.u", "type mismatch, Integer -> Real"]),
    (causality_mismatch, ["int.b -> lag.u", "int.b is an input, not an output"]),
    (unit_mismatch, ["lag.y -> int.a", "unit mismatch, 'm' -> 'm/s'"]),
    (loop_fed_twice, ["input int.a is already fed by lag.ydot"]),
    (algebraic_loop, ["algebraic loop", "lag.ydot -> int.b"]),
    (loop_binding_unknown_name, ["component 'int'", "parameter 'nope'", "has no variable 'nope'"]),
    (loop_binding_to_output, ["parameter 'p'", "int.p is a continuous output, not a parameter or input"]),
    (loop_binding_wrong_type, ["parameter 'seed' is Real but lag.seed is Integer"]),
    (loop_binding_missing_ssv, ["missing.ssv: no such file"]),
    (loop_component_step_odd, ["'int'", "step size 0.15 s is neither an integer multiple nor an integer fraction"]),
    (loop_component_step_not_dividing, ["'int'", "step size 0.3 s does not divide the simulated time 1 s"]),
]


@pytest.mark.parametrize("change, fragments", CASES, ids=[c.__name__ for c, _ in CASES])
def test_bad_system_is_refused(tmp_path, change, fragments):
    path = systems.write(edit(change), tmp_path)
    refused(rotorfmu("simulate", path, "--out", tmp_path / "r.csv"), *fragments)
    assert not (tmp_path / "r.csv").exists()


@pytest.fixture(scope="module")
def loop_ssd(tmp_path_factory):
    return systems.write(loop(), tmp_path_factory.mktemp("cli"))


@pytest.mark.parametrize(
    "args, fragments",
    [
        (["--set", "lag.nope=1"], ["--set lag.nope", "has no variable 'nope'"]),
        (["--set", "ghost.tau=1"], ["no component 'ghost'"]),
        (["--set", "lag.tau=fast"], ["--set lag.tau", "'fast' is not a number"]),
        (["--set", "lag.seed=2.5"], ["'2.5' is not an integer"]),
        (["--set", "lag.tau"], ["expected COMPONENT.VARIABLE=VALUE"]),
        (["--set", "lag.y=1"], ["lag.y is a continuous output"]),
        (["--step", "0.03"], ["step size 0.03 s does not divide the simulated time 1 s"]),
        (["--stop-time", "1.05"], ["does not divide"]),
        (["--stop-time", "soon"], ["--stop-time 'soon': not a number"]),
        (["--seed", "x"], ["--seed 'x': not an integer"]),
        (["--step", "-0.1"], ["must be a positive number"]),
        (["--algorithm", "newton"], ["unknown algorithm 'newton'", "gauss-seidel, jacobi"]),
    ],
    ids=lambda v: "_".join(v) if isinstance(v, list) and v and v[0].startswith("--") else None,
)
def test_bad_option_is_refused(loop_ssd, tmp_path, args, fragments):
    refused(rotorfmu("simulate", loop_ssd, *args, "--out", tmp_path / "r.csv"), *fragments)
    assert not (tmp_path / "r.csv").exists()


def test_missing_system_file(tmp_path):
    refused(rotorfmu("simulate", tmp_path / "none.ssd"), "none.ssd: no such system file")


def test_bad_parameter_value_is_refused_by_the_fmu(tmp_path):
    # 0 is within the declared min="0.0" of mass: the FMU's own check (mass > 0) refuses it
    refused(
        rotorfmu("simulate", "--set", "vehicle.mass=0", "--out", tmp_path / "r.csv", cwd=tmp_path),
        "'vehicle' failed to initialise",
        "mass = 0.0 violates mass > 0",
    )


def test_a_value_outside_the_declared_bounds_is_refused_before_the_fmu_runs(tmp_path):
    refused(
        rotorfmu("simulate", "--set", "vehicle.mass=-1", "--out", tmp_path / "r.csv", cwd=tmp_path),
        "--set vehicle.mass: '-1' is below the variable's min 0",
    )
    assert not list(tmp_path.iterdir())


def test_fmu_failing_mid_run_keeps_results(tmp_path):
    path = systems.write(systems.loop_structure(values={"tau": 0.2, "fail_at": 0.35}), tmp_path)
    result = rotorfmu("simulate", path, "--out", tmp_path / "r.csv")
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 1 and len(lines) == 1 and "Traceback" not in result.stderr
    assert "component 'lag' failed at t = 0.3 s" in lines[0] and "lag diverged at t=0.3" in lines[0]
    r = Results.read_csv(tmp_path / "r.csv")
    assert np.allclose(r.time, [0.0, 0.1, 0.2, 0.3])


def test_simulate_writes_csv_and_plot(loop_ssd, tmp_path):
    result = rotorfmu(
        "simulate",
        loop_ssd,
        "--algorithm",
        "jacobi",
        "--set",
        "lag.k=0.25",
        "--seed",
        "3",
        "--stop-time",
        "0.5",
        "--out",
        tmp_path / "r.csv",
        "--plot",
        tmp_path / "r.png",
    )
    assert result.returncode == 0, result.stderr
    assert "jacobi" in result.stdout
    header = (tmp_path / "r.csv").read_text().splitlines()[0]
    assert header == "time,lag.y,lag.ydot,int.p,int.d,int.count"
    assert len(Results.read_csv(tmp_path / "r.csv")) == 6
    assert (tmp_path / "r.png").read_bytes()[:4] == b"\x89PNG"


def test_default_system_is_the_quadrotor(tmp_path):
    result = rotorfmu("simulate", "--stop-time", "0.2", "--out", tmp_path / "q.csv", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    r = Results.read_csv(tmp_path / "q.csv")
    assert r.names[:3] == ["vehicle.x[1]", "vehicle.x[2]", "vehicle.x[3]"] and len(r) == 21


def test_pack_writes_a_self_contained_archive(tmp_path):
    import zipfile

    result = rotorfmu("pack", REPO / "ssp" / "quadrotor_plant.ssd", "--out", tmp_path / "q.ssp", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    with zipfile.ZipFile(tmp_path / "q.ssp") as z:
        assert {
            "SystemStructure.ssd",
            "resources/Multirotor.fmu",
            "resources/Motors.fmu",
            "resources/parameters/vehicle.ssv",
            "resources/parameters/motors.ssv",
        } == set(z.namelist())
    run = rotorfmu("simulate", tmp_path / "q.ssp", "--stop-time", "0.1", "--out", tmp_path / "p.csv", cwd=tmp_path)
    assert run.returncode == 0, run.stderr


def test_pack_writes_omsimulators_annotation_and_the_jacobi_step_and_validates(tmp_path):
    """OMSimulator refuses an SSP without its system annotation ("[NewSystem] internal error"); the archive
    keeps the OSP one, both at the step Jacobi hosts need (the plant, sampling nothing: its own 10 ms; the
    closed loop: 2 ms, or what --step says), and validates against the SSP 1.0 schemas."""
    import zipfile

    from lxml import etree

    from rotorfmu.cosim import schema

    for ssd, options, step in (
        ("quadrotor_plant.ssd", [], 0.01),
        ("quadrotor_native.ssd", [], 0.002),
        ("quadrotor_native.ssd", ["--step", "0.005"], 0.005),
    ):
        out = tmp_path / f"{len(options)}{ssd}.ssp"
        result = rotorfmu("pack", REPO / "ssp" / ssd, "--out", out, *options, cwd=tmp_path)
        assert result.returncode == 0 and f"step {step:g} s" in result.stdout, result.stderr
        with zipfile.ZipFile(out) as z:
            root = etree.fromstring(z.read("SystemStructure.ssd"))
        assert schema.validate_element(root, ssd) == []
        assert root.nsmap["oms"] == "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"
        system = root.find("{*}System")
        annotation = system[-1].find("{*}Annotation")  # after the system's Connections
        assert system[-2].tag.endswith("Connections") and annotation.get("type") == "org.openmodelica"
        master = annotation.find("{*}Annotations/{*}SimulationInformation/{*}FixedStepMaster")
        assert master.get("description") == "oms-ma" and float(master.get("stepSize")) == step
        osp = root.find("{*}DefaultExperiment/{*}Annotations/{*}Annotation/{*}Algorithm/{*}FixedStepAlgorithm")
        assert float(osp.get("baseStepSize")) == step
    refused(
        rotorfmu("pack", REPO / "ssp" / "quadrotor_native.ssd", "--out", tmp_path / "x.ssp", "--step", "0.003"),
        "does not divide",
    )


def test_pack_refuses_a_missing_fmu(tmp_path):
    s = loop()
    s.component("lag").source = "/nowhere/ToyLag.fmu"
    refused(rotorfmu("pack", systems.write(s, tmp_path), "--out", tmp_path / "x.ssp"), "/nowhere/ToyLag.fmu not found")


NATIVE = REPO / "ssp" / "quadrotor_native.ssd"


def test_jacobi_at_the_systems_10_ms_is_refused_in_one_line_naming_why(tmp_path):
    """At 10 ms a Jacobi master's one-step delays make the Crazyflie fall 150 m (exit 0, before)."""
    result = rotorfmu("simulate", "--algorithm", "jacobi", "--out", tmp_path / "j.csv", cwd=tmp_path)
    refused(result, "--algorithm jacobi at step 0.01 s", "'controller' (sampled at 100 Hz)", "--step 0.002 or less")
    assert not (tmp_path / "j.csv").exists()


def test_jacobi_at_the_step_it_asks_for_flies_the_circle_of_the_default_flight_and_rotorpy(tmp_path):
    from support import flights

    result = rotorfmu("simulate", NATIVE, "--algorithm", "jacobi", "--step", "0.002", "--out", tmp_path / "j.csv")
    assert result.returncode == 0, result.stderr
    r = Results.read_csv(tmp_path / "j.csv")
    assert r.partial is None and len(r) == 5001
    flown = np.column_stack([r[n] for n in flights.NAMES])
    from_default, from_rotorpy = flights.off_course(r.time, flown, "quadrotor_native.ssd")
    assert from_default < flights.HOST_TOLERANCE and from_rotorpy < flights.HOST_TOLERANCE, (from_default, from_rotorpy)


def test_a_flight_that_leaves_the_world_ends_as_rotorpys_exit_1_rows_kept_marked_partial(tmp_path):
    """The vehicle three times heavier than its controller believes (thrust to weight 0.65): it falls, and
    at |v_z| > 20 m/s RotorPy's OVER_SPEED ends the run."""
    result = rotorfmu("simulate", NATIVE, "--set", "vehicle.mass=0.09", "--out", tmp_path / "f.csv")
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 1 and len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    assert "OVER_SPEED at t = " in lines[0] and "|vehicle.v[3]|" in lines[0] and "marked partial" in lines[0]
    r = Results.read_csv(tmp_path / "f.csv")
    assert r.partial and "OVER_SPEED" in r.partial
    v = r["vehicle.v[3]"]
    assert v[-1] < -20.0 and np.all(v[:-1] >= -20.0) and 1.0 < r.time[-1] < 10.0  # kept up to the exit
    # free fall of the rest: v_z falls at about (1 - 0.65) g
    assert r["vehicle.x[3]"][-1] < -5.0
