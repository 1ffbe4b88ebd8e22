"""``rotorfmu sweep`` and ``rotorfmu.studies.sweep``: the issue's sweep against direct runs, bad input, Ctrl-C."""

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from rotorfmu.cli import main
from rotorfmu.cosim.results import Results
from rotorfmu.studies import sweep
from rotorfmu.studies.design import latin_hypercube
from support.cli import sigint_restored

SSD = Path(__file__).resolve().parents[1] / "ssp" / "quadrotor.ssd"


def rotorfmu(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "rotorfmu", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=300,
        check=False,
    )


@pytest.fixture(scope="module")
def mass_sweep(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sweep")
    result = rotorfmu(
        "sweep",
        SSD,
        "--vary",
        "vehicle.mass=0.027:0.033:4",
        "--stop-time",
        2,
        "--workers",
        2,
        "--out",
        "sweep.csv",
        "--plot",
        "sweep.png",
        cwd=folder,
    )
    return folder, result


def test_each_row_is_the_direct_simulate_run_of_its_mass(mass_sweep, tmp_path):
    folder, result = mass_sweep
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""  # no progress bar when stderr is no terminal, no worker's complaint
    assert result.stdout.startswith("quadrotor.ssd: 4 runs (4 ok, 0 failed)")
    frame = pd.read_csv(folder / "sweep.csv")
    assert len(frame) == 4 and set(frame["status"]) == {"ok"}
    np.testing.assert_array_equal(frame["vehicle.mass"], np.linspace(0.027, 0.033, 4))
    assert (folder / "sweep.png").stat().st_size > 10_000
    for i, mass in enumerate(frame["vehicle.mass"]):
        out = tmp_path / f"direct{i}.csv"
        assert (
            main(["simulate", str(SSD), "--set", f"vehicle.mass={mass!r}", "--stop-time", "2", "--out", str(out)]) == 0
        )
        direct = Results.read_csv(out)
        for axis in (1, 2, 3):
            name = f"vehicle.x[{axis}]"
            assert abs(frame[f"final.{name}"][i] - direct[name][-1]) <= 1e-12
            assert frame[f"max_abs.{name}"][i] == pytest.approx(np.max(np.abs(direct[name])), abs=1e-12)
        error = np.linalg.norm([direct[f"vehicle.x[{a}]"] - direct[f"trajectory.x[{a}]"] for a in (1, 2, 3)], axis=0)
        assert frame["tracking_error_max"][i] == pytest.approx(error.max(), abs=1e-12)
        speeds = np.column_stack([direct[f"motors.rotor_speeds[{r}]"] for r in (1, 2, 3, 4)])
        assert frame["peak_rotor_speed"][i] == pytest.approx(speeds.max(), abs=1e-9)
    # a heavier vehicle needs faster rotors
    assert np.all(np.diff(frame["peak_rotor_speed"]) > 0)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--vary", "vehicle.mass"], "expected COMPONENT.VARIABLE=START:STOP:N"),
        (["--vary", "vehicle.mass=0.03:0.04"], "needs the number of values N"),
        (["--vary", "vehicle.mass=0.03:0.04:0"], "N = 0 must be at least 1"),
        (["--vary", "vehicle.mass=a:0.04:3"], "START and STOP must be numbers"),
        (["--vary", "vehicle.mass=0.03:inf:3"], "must be finite"),
        (["--vary", "vehicle.mass=0.03:0.04:3", "--samples", "4"], "drop ':N'"),
        (["--vary", "vehicle.mass=0.03:0.04", "--samples", "0"], "--samples 0: must be at least 1"),
        (["--vary", "blimp.mass=0.03:0.04:3"], "no component 'blimp'"),
        (["--vary", "vehicle.mas=0.03:0.04:3"], "has no variable 'mas'"),
        (["--vary", "vehicle.x[1]=0:1:3"], "not a parameter or input that can be set"),
        (["--vary", "vehicle.wind[1]=0:3:2"], "the input is connected (wind.wind[1] -> vehicle.wind[1])"),
        (["--vary", "vehicle.mass=0.03:0.04:2", "--vary", "vehicle.mass=0.03:0.04:2"], "given twice"),
        (["--vary", "vehicle.mass=0.03:0.04:2", "--stop-time", "-1"], "--stop-time '-1'"),
        (["--vary", "vehicle.mass=0.03:0.04:2", "--workers", "2", "--scheduler", "tcp://x:1"], "exclude each other"),
        (["--vary", "vehicle.mass=0.03:0.04:2", "--out", "/no/such/folder/s.csv"], "does not exist"),
        (["--vary", "vehicle.mass=0.03:0.04:2", "--out", str(SSD)], "is the system file; writing there"),
        (["--vary", "vehicle.mass=0.03:0.04:2", "--out", "s.png", "--plot", "s.png"], "name the same file"),
        (["--vary", "vehicle.mass=0.03:0.04:2", "--plot", "s.txt"], "unknown figure format"),
        ([], "nothing to vary"),
        (
            ["--vary", "vehicle.mass=0.03:0.04:2", "--algorithm", "jacobi"],
            "'controller' (sampled at 100 Hz); use --step 0.002 or less",
        ),
        (
            ["--vary", "controller.sampling_rate=100:500:3", "--algorithm", "jacobi", "--step", "0.002"],
            "(sampled at 500 Hz); use --step 0.0004 or less",
        ),
    ],
)
def test_bad_input_is_one_line_and_exit_2_before_anything_runs(args, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", str(SSD), *args]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("rotorfmu: error: ") and message in lines[0], lines
    assert not list(tmp_path.iterdir())


def test_latin_hypercube_api_with_a_failing_run_one_worker(tmp_path):
    # mass 1e308 is absurd: the run fails (NaN or a refused value) and is recorded; the other runs go on
    vary = {"vehicle.mass": (0.027, 0.033), "controller.kp_att": (400.0, 800.0)}
    frame = sweep(SSD, vary, samples=3, stop_time=1.0, seed=4, workers=1, progress=False)
    expected = latin_hypercube(vary, 3, seed=4)
    assert [dict(zip(vary, row)) for row in frame[list(vary)].itertuples(index=False)] == expected
    cells = sorted(int((p["vehicle.mass"] - 0.027) / 0.002) for p in expected)
    assert cells == [0, 1, 2]  # one sample in each third of the range
    assert list(frame.columns[:4]) == ["vehicle.mass", "controller.kp_att", "status", "reason"]
    assert set(frame["status"]) == {"ok"} and "wall_time" not in frame
    broken = sweep(SSD, {"vehicle.mass": (0.03, 1e308, 2)}, stop_time=0.5, workers=1, progress=False)
    assert list(broken["status"]) == ["ok", "failed"] and broken["reason"][1]


def streamed_rows(folder):
    for path in folder.glob(".rotorfmu-*.part.csv"):
        try:
            return max(0, len(path.read_text().splitlines()) - 1)
        except OSError:
            pass
    return 0


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_ctrl_c_or_sigterm_keeps_the_finished_runs(signum, code, tmp_path):
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "rotorfmu",
            "sweep",
            str(SSD),
            "--vary",
            "vehicle.mass=0.027:0.033:8",
            "--stop-time",
            "4",
            "--workers",
            "1",
            "--out",
            "int.csv",
        ],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
        preexec_fn=sigint_restored,  # SIGINT as a terminal finds it, even under a pytest run in the background
    )
    chunks = []
    reader = threading.Thread(target=lambda: chunks.extend(iter(lambda: process.stderr.read1(4096), b"")))
    reader.start()
    deadline = time.monotonic() + 120
    while streamed_rows(tmp_path) < 2 and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)  # until two rows are in the CSV the sweep streams (written aside)
    if signum == signal.SIGINT:
        os.killpg(process.pid, signum)  # what the terminal does on Ctrl-C: the whole group
    else:
        process.send_signal(signum)  # what `timeout` or a batch system does: the command only
    process.wait(60)
    reader.join(10)
    stderr = b"".join(chunks).decode()
    assert process.returncode == code, stderr
    assert "Traceback" not in stderr
    last = stderr.strip().splitlines()[-1]
    assert last.startswith("rotorfmu: interrupted after ")
    assert last.endswith("of 8 runs; the finished ones are in int.csv")
    frame = pd.read_csv(tmp_path / "int.csv")
    assert 2 <= len(frame) < 8 and set(frame["status"]) == {"ok"}
    assert f"after {len(frame)} of 8" in last


def test_a_scheduler_without_workers_is_one_line_and_exit_2(capsys, tmp_path, monkeypatch):
    import logging

    monkeypatch.chdir(tmp_path)
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=0, processes=True, dashboard_address=":0", silence_logs=logging.CRITICAL) as cluster:
        code = main(
            [
                "sweep",
                str(SSD),
                "--vary",
                "vehicle.mass=0.03:0.04:2",
                "--scheduler",
                cluster.scheduler_address,
                "--timeout",
                "1",
                "--no-progress",
            ]
        )
    lines = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and "has no workers (none joined within 1 s)" in lines[0], lines
    assert not list(tmp_path.iterdir())


def test_a_share_run_as_one_batch_gives_the_one_by_one_rows():
    """What a worker runs for a share of 3 points (one fleet, run_points): the rows run_point gives, a failure too."""
    import functools

    from rotorfmu.studies.engine import run_share
    from rotorfmu.studies.parameter_sweep import run_point, run_points

    path = str(SSD)
    points = [{"vehicle.mass": m} for m in (0.027, 1e308, 0.033)]  # 1e308: a non-finite output at t = 0
    trial = functools.partial(run_point, path, 0.5, None, "gauss-seidel", 3, {})
    trial.batch = functools.partial(run_points, path, 0.5, None, "gauss-seidel", 3, {})
    batched = [row for _, row in run_share(trial, list(enumerate(points)))]
    alone = [trial(**p) for p in points]
    assert [r["status"] for r in batched] == [r["status"] for r in alone] == ["ok", "failed", "ok"]
    assert batched[1]["reason"] == alone[1]["reason"] and "non-finite" in alone[1]["reason"]
    for a, b in zip(batched, alone):
        assert set(a) - {"wall_time"} == set(b)
        for key, value in b.items():
            if isinstance(value, float):
                assert a[key] == value or (np.isnan(a[key]) and np.isnan(value)), key
    # and physically a run: the heavier vehicle sags further below the trajectory after 0.5 s
    assert batched[2]["tracking_error_max"] > batched[0]["tracking_error_max"] > 0
