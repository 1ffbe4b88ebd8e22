"""SSP files: what we write validates against fmpy's SSP 1.0 XSDs and reads back the same."""

import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from lxml import etree

from rotorfmu.cosim import archive, compare, schema, ssd, ssv
from rotorfmu.errors import UserError
from rotorfmu.parameters.ssv import hover_speed, motors_parameter_set, vehicle_parameter_set
from rotorfmu.systems import regenerate
from rotorfmu.systems import repository as systems
from rotorfmu.vehicles import VEHICLES

REPO_SSP = Path(__file__).resolve().parents[1] / "ssp"
SSP_FILES = sorted(REPO_SSP.rglob("*.ssd")) + sorted(REPO_SSP.rglob("*.ssv"))


def test_schemas_are_fmpys():
    assert (schema.schema_dir() / "SystemStructureDescription.xsd").is_file()


@pytest.mark.parametrize("path", SSP_FILES, ids=lambda p: str(p.relative_to(REPO_SSP)))
def test_every_file_under_ssp_validates(path):
    assert schema.validate(path) == []


def test_there_are_system_and_vehicle_files():
    names = {p.relative_to(REPO_SSP).as_posix() for p in SSP_FILES}
    assert "quadrotor.ssd" in names
    for vehicle in ("crazyflie", "crazyflie_brushless", "hummingbird", "hexarotor"):
        assert {f"vehicles/{vehicle}.ssv", f"vehicles/{vehicle}_motors.ssv"} <= names


def test_committed_files_are_generated():
    """Nothing drifts: regenerating the repository's ssp/ gives the committed files, numbers to 1e-8 relative."""
    assert regenerate.stale_files() == {}, "stale: python -m rotorfmu.systems"


def test_another_cpus_blas_regenerates_the_same_files():
    """The LQR gains' last digits follow OpenBLAS's kernel (the CPU); the check does not.

    OpenBLAS picks its kernels by CPU unless OPENBLAS_CORETYPE names one: Prescott's
    (SSE3, no AVX) stands for an older x86-64 CPU; where the name means nothing (ARM)
    the child runs this machine's kernels, and the check must pass as well.
    """
    env = dict(os.environ, OPENBLAS_CORETYPE="Prescott")
    result = subprocess.run(
        [sys.executable, "-m", "rotorfmu.systems", "--check"], capture_output=True, text=True, env=env, cwd=REPO_SSP
    )
    assert result.returncode == 0, result.stderr


def test_numbers_compare_to_a_tolerance_and_structure_exactly(tmp_path):
    committed = REPO_SSP / "quadrotor_lqr.ssv"
    text = committed.read_text()
    gain = re.search(r'name="K\[1,9\]">\s*<ssv:Real value="([^"]+)"', text).group(1)
    value = float(gain)

    def variant(new):
        path = tmp_path / "variant.ssv"
        path.write_text(text.replace(f'value="{gain}"', f'value="{new!r}"', 1))
        return compare.xml_difference(committed, path)

    assert variant(value * (1 + 5e-10)) is None  # another CPU's last digits
    assert "K[1,9]" in variant(value * (1 + 1e-6)) and gain in variant(value * (1 + 1e-6))  # a real change
    renamed = tmp_path / "renamed.ssv"
    renamed.write_text(text.replace('name="K[1,9]"', 'name="K[1,90]"', 1))
    assert "K[1,90]" in compare.xml_difference(committed, renamed)
    shorter = tmp_path / "shorter.ssv"
    shorter.write_text(re.sub(r'<ssv:Parameter name="K\[1,9\]">.*?</ssv:Parameter>', "", text, count=1, flags=re.S))
    assert "child elements" in compare.xml_difference(committed, shorter)


def test_check_names_a_stale_file_and_writes_nothing(tmp_path):
    ssp = tmp_path / "ssp"
    shutil.copytree(REPO_SSP, ssp)
    (ssp / "vehicles" / "hummingbird.ssv").unlink()
    gains = ssp / "quadrotor_lqr.ssv"
    gains.write_text(
        gains.read_text().replace(
            'name="K[1,9]">\n      <ssv:Real value="8.', 'name="K[1,9]">\n      <ssv:Real value="9.'
        )
    )
    before = {p: p.read_bytes() for p in ssp.rglob("*") if p.is_file()}
    check = [sys.executable, "-m", "rotorfmu.systems", "--check", "--dir", str(ssp)]
    result = subprocess.run(check, capture_output=True, text=True, cwd=tmp_path)
    assert result.returncode == 1
    assert "quadrotor_lqr.ssv is stale" in result.stderr and "K[1,9]" in result.stderr
    assert "hummingbird.ssv is stale (missing)" in result.stderr
    assert {p: p.read_bytes() for p in ssp.rglob("*") if p.is_file()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ssp"]
    regenerate_ = subprocess.run(check[:3] + check[4:], capture_output=True, text=True, cwd=tmp_path)
    assert regenerate_.returncode == 0, regenerate_.stderr
    assert sorted(regenerate_.stdout.split()) == sorted(
        str(ssp / n) for n in ("quadrotor_lqr.ssv", "vehicles/hummingbird.ssv")
    )
    assert subprocess.run(check, capture_output=True, cwd=tmp_path).returncode == 0
    untouched = ssp / "quadrotor.ssd"
    assert untouched.read_bytes() == before[untouched]  # a file that agrees is not rewritten


def test_help_writes_nothing(tmp_path):
    before = {p: p.stat().st_mtime_ns for p in REPO_SSP.rglob("*")}
    result = subprocess.run(
        [sys.executable, "-m", "rotorfmu.systems", "--help"], capture_output=True, text=True, cwd=tmp_path
    )
    assert result.returncode == 0 and "--check" in result.stdout
    assert {p: p.stat().st_mtime_ns for p in REPO_SSP.rglob("*")} == before
    assert list(tmp_path.iterdir()) == []


def test_schema_rejects_what_ssp_forbids(tmp_path):
    root = ssd.to_element(systems.quadrotor())
    root.find(f".//{{{ssd.SSD}}}Connector").set("kind", "sideways")
    assert any("sideways" in e for e in schema.validate_element(root))
    inline = root.find(f".//{{{ssv.SSV}}}ParameterSet")
    inline.attrib.pop("name")
    assert any("name" in e for e in schema.validate_element(root))  # the inline set is checked too


def test_ssd_round_trip(tmp_path):
    structure = systems.quadrotor()
    structure.components[1].step_size = 0.005
    structure.connections[0].factor, structure.connections[0].offset = 2.0, -1.0
    path = tmp_path / "q.ssd"
    ssd.write_ssd(structure, path)
    assert schema.validate(path) == []
    back = ssd.read_ssd(path)
    assert back.components == structure.components
    assert back.connections == structure.connections
    assert back.default_experiment == ssd.DefaultExperiment(0.0, 10.0, 0.01)
    assert back.units == {k: {u: str(e) for u, e in v.items()} for k, v in structure.units.items()}
    assert back.base_dir == tmp_path


def test_osp_step_annotation_is_where_libcosim_reads_it():
    root = ssd.to_element(systems.quadrotor())
    fixed = root.find(
        f"{{{ssd.SSD}}}DefaultExperiment/{{{ssd.SSD}}}Annotations/{{{ssd.SSC}}}Annotation"
        f"/{{{ssd.OSP}}}Algorithm/{{{ssd.OSP}}}FixedStepAlgorithm"
    )
    assert fixed.get("baseStepSize") == "0.01"
    assert etree.tostring(root).count(b"osp:FixedStepAlgorithm") == 1  # literal prefixes, as libcosim matches them


def test_ssv_round_trip_all_types(tmp_path):
    p = ssv.ParameterSet("all").add("r", 0.1).add("i", -3).add("b", True).add("s", "text").add("u", 2.5, unit="m")
    ssv.write_ssv(p, tmp_path / "p.ssv")
    assert schema.validate(tmp_path / "p.ssv") == []
    back = ssv.read_ssv(tmp_path / "p.ssv")
    assert back == p
    assert [x.type for x in back.parameters] == ["Real", "Integer", "Boolean", "String", "Real"]


@pytest.mark.parametrize("name", list(VEHICLES))
def test_vehicle_parameter_sets_carry_the_dict(name):
    params = VEHICLES[name]
    body = vehicle_parameter_set(name).as_dict()
    motors = motors_parameter_set(name).as_dict()
    n = params["num_rotors"]
    assert body["mass"] == params["mass"] and body["num_rotors"] == n == motors["num_rotors"]
    assert body["tau_m"] == motors["tau_m"] == params["tau_m"]
    assert motors["rotor_speed_max"] == body["rotor_speed_max"] == params["rotor_speed_max"]
    positions = list(params["rotor_pos"].values())
    for i in range(8):
        for j in range(3):
            assert body[f"rotor_pos[{i + 1},{j + 1}]"] == (float(positions[i][j]) if i < n else 0.0)
        assert body[f"rotor_directions[{i + 1}]"] == (int(params["rotor_directions"][i]) if i < n else 0)
    assert set(motors) == {"num_rotors", "tau_m", "rotor_speed_min", "rotor_speed_max", "motor_noise_std"}


def test_hexarotor_has_six_rotors():
    body = ssv.read_ssv(REPO_SSP / "vehicles" / "hexarotor.ssv").as_dict()
    assert body["num_rotors"] == 6
    assert body["rotor_directions[6]"] == -1 and body["rotor_directions[7]"] == 0


def test_open_loop_command_is_hover_with_asymmetry():
    structure = ssd.read_ssd(REPO_SSP / "quadrotor_plant.ssd")
    motors = structure.component("motors")
    assert motors.bindings[0].source == "vehicles/crazyflie_motors.ssv"
    command = motors.bindings[1].values
    assert command.name == ""  # libcosim applies sets named "" besides the first (see rotorfmu.systems.repository)
    values = command.as_dict()
    hover = hover_speed("crazyflie")
    assert hover == pytest.approx((0.03 * 9.81 / (4 * 2.3e-8)) ** 0.5)
    assert values["cmd_motor_speeds[2]"] == hover and values["cmd_motor_speeds[1]"] > hover
    assert structure.component("vehicle").bindings[0].source == "vehicles/crazyflie.ssv"
    assert [str(c) for c in structure.connections[:1]] == ["motors.rotor_speeds[1] -> vehicle.rotor_speeds[1]"]
    assert len(structure.connections) == 16  # rotor_speeds and rotor_speeds_dot, all 8 slots (5-8 read 0)


def test_pack_rewrites_paths_and_includes_files(tmp_path):
    structure = ssd.read_ssd(REPO_SSP / "quadrotor_plant.ssd")
    fake = tmp_path / "fake.fmu"
    fake.write_bytes(b"PK\x05\x06" + b"\0" * 18)  # an empty zip stands in for the FMUs
    out = archive.pack(structure, tmp_path / "q.ssp", fmus={"vehicle": fake, "motors": fake})
    with zipfile.ZipFile(out) as z:
        names = set(z.namelist())
        packed = ssd.from_element(etree.fromstring(z.read("SystemStructure.ssd")))
        assert schema.validate_element(etree.fromstring(z.read("SystemStructure.ssd"))) == []
        vehicle = ssv.from_element(etree.fromstring(z.read("resources/parameters/vehicle.ssv")))
    assert names == {
        "SystemStructure.ssd",
        "resources/fake.fmu",
        "resources/parameters/vehicle.ssv",
        "resources/parameters/motors.ssv",
    }
    assert [c.source for c in packed.components] == ["resources/fake.fmu"] * 2
    # one binding per component, one parameter set named alike everywhere (what Ecos applies)
    assert [[b.source for b in c.bindings] for c in packed.components] == [
        ["resources/parameters/vehicle.ssv"],
        ["resources/parameters/motors.ssv"],
    ]
    assert vehicle.name == archive.PARAMETER_SET
    expected = {}
    for binding in structure.component("vehicle").bindings:
        values = ssv.read_ssv(structure.resolve(binding.source)) if binding.source else binding.values
        expected.update(values.as_dict())
    assert vehicle.as_dict() == expected


def test_pack_refuses_missing_fmu(tmp_path):
    structure = ssd.read_ssd(REPO_SSP / "quadrotor.ssd")
    with pytest.raises(UserError, match="FMU .*nowhere.fmu not found"):
        archive.pack(structure, tmp_path / "q.ssp", fmus={"vehicle": tmp_path / "nowhere.fmu"})


def test_malformed_xml_is_one_user_error(tmp_path):
    bad = tmp_path / "bad.ssd"
    bad.write_text("<ssd:SystemStructureDescription")
    with pytest.raises(UserError, match="not well-formed"):
        ssd.read_ssd(bad)


def test_system_level_bindings_are_refused_not_ignored(tmp_path):
    root = ssd.to_element(systems.quadrotor())
    system = root.find(f"{{{ssd.SSD}}}System")
    bindings = etree.SubElement(system, f"{{{ssd.SSD}}}ParameterBindings")
    etree.SubElement(bindings, f"{{{ssd.SSD}}}ParameterBinding", source="x.ssv")
    system.remove(bindings)
    system.find(f"{{{ssd.SSD}}}Connections").addnext(bindings)  # schema order: after Connections
    with pytest.raises(UserError, match="system-level ParameterBindings are not supported"):
        ssd.from_element(root)


def test_packed_fmus_start_from_the_components_values(tmp_path):
    """Each packed pythonfmu FMU states its component's values as start values and carries them in
    resources/rotorfmu_start_values.json; the copy passes fmpy validate; a native FMU is left as it is."""
    import json

    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    from rotorfmu.cosim.start_values import carries_start_values
    from rotorfmu.native.build import build_native_fmu
    from rotorfmu.provision import build_on_demand

    structure = ssd.read_ssd(REPO_SSP / "quadrotor.ssd")
    fmus = {c.name: build_on_demand(structure.resolve(c.source)) for c in structure.components}
    fmus["wind"] = build_native_fmu("Wind")
    out = archive.pack(structure, tmp_path / "q.ssp", fmus)
    with zipfile.ZipFile(out) as z:
        z.extractall(tmp_path / "x")
    vehicle = tmp_path / "x" / "resources" / "Multirotor.fmu"
    assert validate_fmu(str(vehicle)) == []
    starts = {v.name: v.start for v in read_model_description(str(vehicle)).modelVariables}
    assert float(starts["x0[1]"]) == 1.5 and float(starts["v0[2]"]) == 2.5  # inline values of ssp/quadrotor.ssd
    with zipfile.ZipFile(vehicle) as z:
        carried = json.loads(z.read("resources/rotorfmu_start_values.json"))
    assert carried["x0[1]"] == 1.5 and carried["num_rotors"] == 4
    assert set(ssv.read_ssv(REPO_SSP / "vehicles" / "crazyflie.ssv").as_dict()) <= set(carried)  # the file's too
    assert read_model_description(str(vehicle)).guid != read_model_description(str(fmus["vehicle"])).guid
    wind = tmp_path / "x" / "resources" / "Wind.fmu"
    assert carries_start_values(fmus["wind"]) and wind.read_bytes() != fmus["wind"].read_bytes()  # native too
    assert validate_fmu(str(wind)) == []
    with zipfile.ZipFile(wind) as z:
        assert json.loads(z.read("resources/rotorfmu_start_values.json")) == {"kind": 0}  # the inline value


def test_components_sharing_an_fmu_each_get_a_copy_with_their_values(tmp_path):
    import copy
    import json

    from rotorfmu.provision import build_on_demand

    structure = ssd.read_ssd(REPO_SSP / "quadrotor_plant.ssd")
    spare = copy.deepcopy(structure.component("motors"))
    spare.name, spare.connectors = "spare_motors", []
    spare.bindings = [ssd.ParameterBinding(values=ssv.ParameterSet("").add("tau_m", 0.05))]
    structure.components.append(spare)
    motors = build_on_demand(structure.resolve(spare.source))
    out = archive.pack(structure, tmp_path / "two.ssp", {"spare_motors": motors, "motors": motors})
    with zipfile.ZipFile(out) as z:
        z.extractall(tmp_path / "x")
        fmus = sorted(n for n in z.namelist() if n.endswith(".fmu"))
    packed = ssd.read_ssd(tmp_path / "x" / archive.SSD_NAME)
    sources = {c.name: c.source for c in packed.components}
    assert sources["motors"] != sources["spare_motors"]
    assert fmus == sorted(set(sources.values()))  # no unused copy of the shared FMU

    def carried(name):
        with zipfile.ZipFile(tmp_path / "x" / sources[name]) as z:
            return json.loads(z.read("resources/rotorfmu_start_values.json"))

    assert carried("spare_motors") == {"tau_m": 0.05}
    assert carried("motors")["tau_m"] == 0.072 and "cmd_motor_speeds[1]" in carried("motors")
