"""What an FMU claims about its platforms holds: a tool that trusts the claim can use it.

fmpy's ``supported_platforms`` reads the claim as other tools do: ``c-code`` when
``sources/`` holds C, and a platform per ``binaries/<platform>/``. Every FMU rotorfmu
makes that ships C sources builds from them with fmpy's own build
(``fmpy.build.build_platform_binary``, CMake) and the rebuilt binary runs as the
shipped one does (same outputs); the pythonfmu FMUs claim no sources and only the
platform they are built and tested on.
"""

import shutil
import zipfile

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description, supported_platforms

from rotorfmu import build
from rotorfmu.native import build as native_build

NATIVE = (*native_build.MODELS, *native_build.COMBINED)  # MultirotorPlant too
PYTHONFMU = tuple(sorted(build.fmu_scripts()))
needs_cmake = pytest.mark.skipif(shutil.which("cmake") is None, reason="fmpy's build_platform_binary needs CMake")


@pytest.fixture(scope="module")
def pythonfmu_fmus():
    return build.build_all()


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    from support.user_wind import export_gust_ramp

    return export_gust_ramp(tmp_path_factory.mktemp("export"))


def _binary_dir(md):
    return "linux64" if md.fmiVersion == "2.0" else "x86_64-linux"


def _outputs(md):
    return [v.name for v in md.modelVariables if v.causality == "output" and v.type in ("Real", "Float64")]


def rebuilt_from_sources(fmu, folder):
    """``fmu`` unzipped into ``folder``, its binary deleted and built again from ``sources/`` by fmpy."""
    from fmpy.build import build_platform_binary

    md = read_model_description(str(fmu))
    identifier = (md.coSimulation or md.modelExchange).modelIdentifier
    unzipped = folder / "fmu"
    with zipfile.ZipFile(fmu) as z:
        z.extractall(unzipped)
    binary = unzipped / "binaries" / _binary_dir(md) / f"{identifier}.so"
    binary.unlink()
    (folder / "cmake").mkdir()
    build_platform_binary(unzipped, build_dir=folder / "cmake", configuration="Debug")  # -O0: quick to compile
    assert binary.is_file()
    return unzipped


def _run(fmu):
    md = read_model_description(str(fmu))
    return fmpy.simulate_fmu(str(fmu), stop_time=0.2, output_interval=0.01, output=_outputs(md))


@needs_cmake
@pytest.mark.parametrize("fmi_version", [2, 3])
@pytest.mark.parametrize("name", NATIVE)
def test_every_native_fmu_builds_from_its_sources_with_fmpy_and_runs_as_shipped(name, fmi_version, tmp_path):
    fmu = native_build.build_native_fmu(name, fmi_version=fmi_version)
    assert "c-code" in supported_platforms(str(fmu))
    shipped = _run(fmu)
    rebuilt = _run(rebuilt_from_sources(fmu, tmp_path))
    assert len(shipped) == 21
    for output in _outputs(read_model_description(str(fmu))):
        assert np.all(np.isfinite(shipped[output])), output
        np.testing.assert_allclose(rebuilt[output], shipped[output], rtol=1e-12, atol=1e-12, err_msg=output)


@pytest.mark.parametrize("name", PYTHONFMU)
def test_pythonfmu_fmus_claim_no_sources_and_only_the_tested_platform(pythonfmu_fmus, name):
    fmu = pythonfmu_fmus[name]
    assert supported_platforms(str(fmu)) == ["linux64"]
    with zipfile.ZipFile(fmu) as z:
        names = z.namelist()
    assert not [n for n in names if n.startswith("sources/")]
    assert {n.split("/")[1] for n in names if n.startswith("binaries/")} == {"linux64"}
    assert build.GATE_ENTRY in names  # the gate's source still travels, as documentation


def test_an_exported_component_claims_what_rotorfmus_own_do(exported):
    assert supported_platforms(str(exported)) == ["linux64"]
