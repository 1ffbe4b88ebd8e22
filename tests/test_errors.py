"""rotorfmu's exceptions subclass the built-ins (python-control's habit) and carry the CLI's exit code."""

import pytest

from rotorfmu import build, errors
from rotorfmu.cli import main
from rotorfmu.linear import TrimError, trim


def test_each_error_is_the_builtin_it_refines():
    assert issubclass(errors.UserError, ValueError) and not issubclass(errors.UserError, RuntimeError)
    assert issubclass(errors.SimulationError, RuntimeError)
    assert issubclass(errors.BuildError, RuntimeError) and not issubclass(errors.BuildError, errors.UserError)
    assert issubclass(errors.ToolchainError, errors.BuildError)
    assert issubclass(errors.UnknownNameError, errors.UserError) and issubclass(
        errors.UnknownNameError, errors.BuildError
    )
    assert build.BuildError is errors.BuildError  # the old name still imports


def test_exit_codes_are_attributes():
    codes = {
        cls: cls.exit_code
        for cls in (
            errors.UserError,
            errors.SimulationError,
            errors.BuildError,
            errors.ToolchainError,
            errors.UnknownNameError,
        )
    }
    assert codes == {
        errors.UserError: 2,
        errors.SimulationError: 1,
        errors.BuildError: 1,
        errors.ToolchainError: 3,
        errors.UnknownNameError: 2,
    }


def test_a_failed_trim_is_a_numerical_error_not_a_command_line_one():
    with pytest.raises(TrimError) as caught:
        trim("crazyflie", velocity=(200.0, 0.0, 0.0))
    assert isinstance(caught.value, ValueError) and not isinstance(caught.value, errors.Error)


def test_a_missing_compiler_is_not_the_users_mistake(tmp_path, monkeypatch, capsys):
    from rotorfmu.native import build as native

    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    with pytest.raises(errors.ToolchainError, match="no C compiler"):
        native.compile_binary(tmp_path, [], tmp_path / "x.so")
    assert main(["build", "--native", "--force", "--out", str(tmp_path / "out")]) == 3
    err = capsys.readouterr().err
    assert err.startswith("rotorfmu: build failed: no C compiler") and err.count("\n") == 1


def test_an_unknown_fmu_name_is_the_users_mistake_and_a_build_error():
    from rotorfmu.native import build as native

    for call in (lambda: build.fmu_path("Nope"), lambda: native.build_native_fmu("Nope")):
        with pytest.raises(errors.UnknownNameError) as caught:
            call()
        assert isinstance(caught.value, errors.BuildError) and caught.value.exit_code == 2


def test_the_cli_reads_the_exit_code(tmp_path, capsys):
    assert main(["simulate", str(tmp_path / "missing.ssd")]) == 2
    assert capsys.readouterr().err.startswith("rotorfmu: error: ")
