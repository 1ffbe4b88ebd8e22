"""``rotorfmu linearize``: text and JSON output, and a missing trim as one clear error line."""

import argparse
import importlib
import json
import math

import pytest

from rotorfmu.cli import linearize as linearize_cli
from rotorfmu.errors import UserError


def _run(argv):
    parser = argparse.ArgumentParser(prog="rotorfmu")
    linearize_cli.add_parser(parser.add_subparsers(dest="command"))
    args = parser.parse_args(argv)
    args.run(args)


def test_text_output_names_the_trim_and_the_modes(capsys):
    _run(["linearize"])
    out = capsys.readouterr().out
    assert "crazyflie" in out and "1788.5505" in out
    assert "rotor_speed1..4 (motor lag)" in out and "vx, vy (velocity)" in out
    assert "16-state model" in out


def test_json_output_at_5_m_s(capsys):
    _run(["linearize", "--speed", "5", "--json"])
    data = json.loads(capsys.readouterr().out)
    op = data["operating_point"]
    assert op["pitch_deg"] == pytest.approx(7.11, abs=0.005)
    assert sum(op["rotor_speeds"]) / 4 == pytest.approx(1791.85, abs=0.005)
    assert len(data["states"]) == 16
    assert sum(m["multiplicity"] * (2 if m["eigenvalue"][1] else 1) for m in data["modes"]) == 16


def test_wind_yaw_and_twelve_states(capsys):
    _run(["linearize", "--vehicle", "hexarotor", "--wind", "-3", "0", "0", "--yaw", "90", "--no-motors", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert len(data["states"]) == 12 and len(data["inputs"]) == 6
    assert data["operating_point"]["yaw_deg"] == pytest.approx(90)
    assert math.hypot(data["operating_point"]["roll_deg"], data["operating_point"]["pitch_deg"]) > 1


def test_no_trim_is_a_user_error():
    with pytest.raises(UserError, match="largest airspeed"):
        _run(["linearize", "--speed", "200"])


def test_main_prints_one_line_and_exits_2(capsys):
    cli = importlib.import_module("rotorfmu.cli")
    assert cli.main(["linearize", "--speed", "200"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("rotorfmu: error: no trim for crazyflie") and err.count("\n") == 1


def test_json_carries_the_matrices_and_integrators_are_zero(capsys):
    _run(["linearize", "--json"])
    data = json.loads(capsys.readouterr().out)
    A, B, C, D = (data[k] for k in "ABCD")
    assert (len(A), len(A[0])) == (16, 16) and (len(B), len(B[0])) == (16, 4)
    assert (len(C), len(C[0])) == (16, 16) and (len(D), len(D[0])) == (16, 4)
    assert data["states"][:3] == ["x", "y", "z"] and data["outputs"] == data["states"]
    assert data["inputs"] == [f"cmd_rotor_speed{i}" for i in range(1, 5)]
    assert A[3][7] == pytest.approx(9.81, abs=1e-3)  # d vx'/d pitch = g
    integrator = data["modes"][0]
    assert integrator["kind"] == "integrator" and integrator["eigenvalue"] == [0.0, 0.0]
    assert integrator["damping"] is None and integrator["multiplicity"] == 6


def test_mat_file_has_the_model_and_the_operating_point(tmp_path, capsys):
    import scipy.io

    path = tmp_path / "cf.mat"
    _run(["linearize", "--speed", "2", "--mat", str(path)])
    assert f"wrote {path}" in capsys.readouterr().out
    mat = scipy.io.loadmat(path)
    assert mat["A"].shape == (16, 16) and mat["B"].shape == (16, 4) and mat["D"].shape == (16, 4)
    assert [str(s[0]) for s in mat["states"].ravel()][:3] == ["x", "y", "z"]
    point = mat["operating_point"][0, 0]
    assert float(point["v"][0, 0]) == pytest.approx(2.0)
    assert mat["x0"].shape == (16, 1)


def test_mat_to_a_missing_folder_is_one_line(capsys):
    cli = importlib.import_module("rotorfmu.cli")
    assert cli.main(["linearize", "--mat", "/nonexistent-folder/x.mat"]) == 2
    assert "--mat /nonexistent-folder/x.mat: folder /nonexistent-folder does not exist" in capsys.readouterr().err


def test_a_closed_pipe_ends_quietly():
    import subprocess
    import sys

    process = subprocess.Popen(
        [sys.executable, "-m", "rotorfmu", "linearize", "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    process.stdout.close()  # the reader has gone before the first byte
    err = process.stderr.read().decode()
    assert process.wait() == 0 and "Traceback" not in err and err == ""


def test_solver_chatter_is_captured_and_shown_only_with_verbose(monkeypatch, capfd):
    """casadi's solvers print from C (file descriptor 1), past Python's sys.stdout."""
    import os

    from rotorfmu import linear

    real_trim = linear.trim

    def chatty_trim(*args, **kwargs):
        os.write(1, b"EXIT: Optimal Solution Found.\n")
        return real_trim(*args, **kwargs)

    monkeypatch.setattr(linear, "trim", chatty_trim)
    _run(["linearize", "--json"])
    out, err = capfd.readouterr()
    assert "EXIT" not in out and "EXIT" not in err
    json.loads(out)  # stdout is still exactly the JSON
    _run(["linearize", "--json", "--verbose"])
    out, err = capfd.readouterr()
    assert "EXIT" not in out and "casadi:\nEXIT: Optimal Solution Found." in err
