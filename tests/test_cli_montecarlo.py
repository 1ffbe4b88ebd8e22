"""``rotorfmu montecarlo wind-ukf`` as a user runs it: bad input is one line and exit 2; a small study."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from rotorfmu.cli import main
from rotorfmu.estimation import wind_ukf_trial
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
        (["wind-ukf", "--fmus", "fortran"], "--fmus 'fortran': expected one of pythonfmu, native"),
        (["wind-ukf", "--resume", "--filter", "both"], "--resume: not with --filter both"),
        (["wind-ukf", "--resume", "--plot", "mc.png"], "--resume needs --out"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, message, capsys):
    assert main(["montecarlo", *args]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("rotorfmu: error: ") and message in lines[0], lines


@pytest.mark.parametrize(
    "table, message",
    [
        ("seed,status,vehicle\n0,ok,hummingbird\n", "does not say its gusts (no gusts column)"),
        ("seed,status,reason\n3,failed,x\n0,failed,y\n3,failed,z\n", "holds seed 3 twice"),
        ("seed,status\n0,failed\n9,failed\n", "holds seed 9, outside --seed 0 --trials 4"),
        ("trial,status\n0,ok\n", "is not a table of this study (no seed column)"),
        (
            "seed,status,vehicle,gusts,filter,mismatch,fit_thrust,fmus\n1,ok,crazyflie,mil-f-8785c,ours,0,True,native\n",
            "was made with vehicle 'crazyflie', this study's is 'hummingbird'",
        ),
    ],
)
def test_a_table_of_another_study_is_not_resumed(tmp_path, table, message, capsys):
    (tmp_path / "mc.csv").write_text(table)
    out = str(tmp_path / "mc.csv")
    assert main(["montecarlo", "wind-ukf", "--trials", "4", "--resume", "--out", out]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("rotorfmu: error: --resume: ") and message in lines[0], lines
    assert (tmp_path / "mc.csv").read_text() == table  # left as it was


def test_an_unreachable_scheduler_is_one_line_without_traceback_from_the_shell():
    result = rotorfmu("wind-ukf", "--scheduler", "tcp://127.0.0.1:1", "--timeout", "1")
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2 and len(lines) == 1, result.stderr
    assert "cannot reach a dask scheduler at 'tcp://127.0.0.1:1'" in lines[0] and "Traceback" not in result.stderr


def test_a_small_study_writes_the_table_and_the_figure(tmp_path):
    """8 trials on one worker: shares of two (4 per worker thread), each flown as one fleet on the native FMUs."""
    result = rotorfmu(
        "wind-ukf",
        "--trials",
        8,
        "--seed",
        5,
        "--workers",
        1,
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
    assert result.stdout.startswith("crazyflie: 8 trials (8 ok, 0 failed): 24/24 per-axis wind RMSEs under 0.5 m/s")
    frame = pd.read_csv(tmp_path / "mc.csv")
    assert list(frame["seed"]) == list(range(5, 13)) and set(frame["status"]) == {"ok"}
    for column in ("mass", "c_Dx", "k_d", "k_z", "wind_mean_x", "sigma_u", "rmse_x", "rmse_y", "rmse_z", "reason"):
        assert column in frame
    assert (frame["c_Dx"] == 0).all()  # the Crazyflie's parasitic drag is zero whatever the factor
    assert (tmp_path / "mc.png").stat().st_size > 10_000
    walls = frame["wall_time"].to_numpy()
    np.testing.assert_array_equal(walls[0::2], walls[1::2])  # a share's rows share its batch's time
    for i in (0, 7):  # each row is the trial run alone on the native FMUs
        alone = wind_ukf_trial(5 + i, vehicle="crazyflie", fmus="native")
        for key, value in alone.items():
            if isinstance(value, float):
                np.testing.assert_allclose(frame[key][i], value, rtol=1e-9, atol=1e-15, err_msg=key)
            else:
                assert frame[key][i] == value, key


def test_resume_keeps_ok_and_failed_trials_but_runs_one_whose_worker_died_again(tmp_path):
    from rotorfmu.cli.montecarlo import resumed

    settings = {"vehicle": "hummingbird", "gusts": "mil-f-8785c", "filter": "ours", "mismatch": 0.0}
    settings.update(fit_thrust=True, fmus="native")
    header = "seed,status,reason," + ",".join(settings) + ",rmse_x"
    lines = [
        "10,ok,,hummingbird,mil-f-8785c,ours,0.0,True,native,0.0125",
        "11,failed,worker died (KilledWorker): the process running the trial exited,,,,,,,",
        "12,failed,TrialFailed: hover: vehicle diverged,,,,,,,",
    ]
    (tmp_path / "mc.csv").write_text("\n".join([header, *lines]) + "\n")
    rows = resumed(tmp_path / "mc.csv", 10, 4, settings)
    assert sorted(rows) == [0, 2] and rows[0]["rmse_x"] == 0.0125 and rows[0]["reason"] == ""
    assert rows[2]["status"] == "failed" and rows[2]["reason"].startswith("TrialFailed")
    assert resumed(tmp_path / "none.csv", 10, 4, settings) == {}  # no table yet: nothing to keep
