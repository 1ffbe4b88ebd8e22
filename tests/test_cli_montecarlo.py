"""``rotorfmu montecarlo wind-ukf`` as a user runs it: bad input is one line and exit 2; a small study."""

from pathlib import Path

import pandas as pd
import pytest

from rotorfmu.cli import main
from support import cli


def rotorfmu(*args, cwd=None):
    return cli.rotorfmu("montecarlo", *args, cwd=cwd or Path.cwd())


@pytest.mark.parametrize(
    "args, message",
    [
        (["wind-ukf", "--trials", "0"], "--trials 0: must be at least 1"),
        (["wind-ukf", "--trials", "-3"], "--trials -3"),
        (["wind-ukf", "--trials", "many"], "--trials 'many': not an integer"),
        (["wind-ukf", "--vehicle", "blimp"], "unknown vehicle 'blimp'"),
        (["wind-ukf", "--workers", "0"], "--workers 0"),
        (["wind-ukf", "--workers", "2", "--scheduler", "tcp://127.0.0.1:8786"], "exclude each other"),
        (["wind-ukf", "--scheduler", "tcp://127.0.0.1:1", "--timeout", "1"], "cannot reach a dask scheduler"),
        (["wind-ukf", "--scheduler", "nonsense::address"], "cannot reach a dask scheduler"),
        (["wind-ukf", "--out", "/no/such/folder/mc.csv"], "does not exist"),
        (["wind-kalman"], "unknown study 'wind-kalman'"),
        (["wind-ukf", "--gusts", "von-karman"], "--gusts 'von-karman': expected one of mil-f-8785c, rotorpy"),
        (["wind-ukf", "--filter", "ekf"], "--filter 'ekf': expected one of ours, rotorpy, both"),
        (["wind-ukf", "--mismatch", "-0.1"], "--mismatch"),
        (["wind-ukf", "--mismatch", "1"], "--mismatch 1: must be below 1"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, message, capsys):
    assert main(["montecarlo", *args]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("rotorfmu: error: ") and message in lines[0], lines


def test_an_unreachable_scheduler_is_one_line_without_traceback_from_the_shell():
    result = rotorfmu("wind-ukf", "--scheduler", "tcp://127.0.0.1:1", "--timeout", "1")
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2 and len(lines) == 1, result.stderr
    assert "cannot reach a dask scheduler at 'tcp://127.0.0.1:1'" in lines[0] and "Traceback" not in result.stderr


def test_a_small_study_writes_the_table_and_the_figure(tmp_path):
    result = rotorfmu(
        "wind-ukf",
        "--trials",
        2,
        "--seed",
        5,
        "--workers",
        2,
        "--vehicle",
        "crazyflie",
        "--out",
        "mc.csv",
        "--plot",
        "mc.png",
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""  # no progress bar when stderr is no terminal
    assert result.stdout.startswith("crazyflie: 2 trials (2 ok, 0 failed): 6/6 per-axis wind RMSEs under 0.5 m/s")
    frame = pd.read_csv(tmp_path / "mc.csv")
    assert list(frame["seed"]) == [5, 6] and set(frame["status"]) == {"ok"}
    for column in ("mass", "c_Dx", "k_d", "k_z", "wind_mean_x", "sigma_u", "rmse_x", "rmse_y", "rmse_z", "reason"):
        assert column in frame
    assert (frame["c_Dx"] == 0).all()  # the Crazyflie's parasitic drag is zero whatever the factor
    assert (tmp_path / "mc.png").stat().st_size > 10_000
