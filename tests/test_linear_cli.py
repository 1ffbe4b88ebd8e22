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
