"""``rotorfmu montecarlo`` stopped the hard ways, as real processes on real dask: Ctrl-C three times, a disk
that fills up, the only worker of a cluster killed. Each ends in one line with a non-zero exit and keeps the
finished trials (marked partial), and ``--resume`` then runs only the others: the complete table, each row the
trial's own.

The helpers and fixtures are those of the sweep's attacks (``tests/test_study_attacks.py``).
"""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd

from rotorfmu.cli import main
from rotorfmu.cosim.files import partial_marker
from rotorfmu.estimation import wind_ukf_trial
from support.cli import sigint_restored
from test_study_attacks import (  # noqa: F401 - small_disk and external_cluster are fixtures
    _aside_rows,
    _wait,
    checked_lines,
    external_cluster,
    fill,
    read_both_ways,
    small_disk,
)

QUIET = ("--no-progress",)
TRIALS = 16  # on one worker thread: shares of 4 trials, each flown as one fleet


def start_study(folder, *args, **options):
    return subprocess.Popen(
        [sys.executable, "-m", "rotorfmu", "montecarlo", "wind-ukf", "--trials", str(TRIALS), *map(str, args), *QUIET],
        cwd=folder,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **options,
    )


def ended(process, code):
    """The study's one stderr line, once it exited with ``code``."""
    _, stderr = process.communicate(timeout=180)
    return checked_lines(subprocess.CompletedProcess([], process.returncode, "", stderr), code)


def kept(out, reason):
    """The finished trials in ``out``: ok rows, a plain CSV marked partial with ``reason``."""
    frame, rows = read_both_ways(out)
    assert 1 <= len(frame) < TRIALS and set(frame["status"]) == {"ok"} and len(rows) == len(frame) + 1
    assert frame["seed"].is_unique and frame["seed"].between(0, TRIALS - 1).all()
    assert reason in partial_marker(out).read_text()
    return frame


def resumes(folder, out, before, capsys, *args):
    """``--resume`` runs the trials ``before`` lacks: the complete table, the kept rows as they were, not marked.

    In this process (:func:`rotorfmu.cli.main`, its dask workers processes of their own): no second interpreter start.
    """
    out = folder / out
    code = main(["montecarlo", "wind-ukf", "--trials", str(TRIALS), "--out", str(out), "--resume", *args, *QUIET])
    captured = capsys.readouterr()
    assert code == 0 and captured.err == "", captured.err
    assert f"hummingbird: {TRIALS} trials ({TRIALS} ok, 0 failed)" in captured.out
    frame = pd.read_csv(out)
    assert list(frame["seed"]) == list(range(TRIALS)) and set(frame["status"]) == {"ok"}
    again = frame.set_index("seed").loc[before["seed"]].reset_index()
    pd.testing.assert_frame_equal(again[before.columns], before)
    assert not partial_marker(out).exists()
    new = sorted(set(range(TRIALS)) - set(before["seed"]))[-1]
    alone = wind_ukf_trial(new, fmus="native")  # a trial the resumed study ran is the trial's own
    rmse = frame.loc[new, [f"rmse_{a}" for a in "xyz"]].astype(float)
    np.testing.assert_allclose(rmse, [alone[f"rmse_{a}"] for a in "xyz"], rtol=1e-9)


def test_ctrl_c_three_times_keeps_the_finished_trials_and_resume_runs_the_rest(tmp_path, capsys):
    """Ctrl-C (the terminal's SIGINT to the whole process group), twice more while the study shuts down."""
    process = start_study(
        tmp_path, "--workers", 1, "--out", "mc.csv", start_new_session=True, preexec_fn=sigint_restored
    )
    _wait(lambda: _aside_rows(tmp_path) >= 1 or process.poll() is not None)
    for _ in range(3):
        os.killpg(process.pid, signal.SIGINT)
        time.sleep(0.3)
    line = ended(process, 130)
    before = kept(tmp_path / "mc.csv", "interrupted after")
    assert line == f"rotorfmu: interrupted after {len(before)} of {TRIALS} trials; the finished ones are in mc.csv"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mc.csv", "mc.csv.partial"]
    resumes(tmp_path, "mc.csv", before, capsys, "--workers", "1")


def test_a_disk_that_fills_up_keeps_the_finished_trials_and_resume_runs_the_rest(small_disk, capsys):  # noqa: F811
    out = small_disk / "mc.csv"
    process = start_study(small_disk, "--workers", 1, "--out", out)
    _wait(lambda: _aside_rows(small_disk) >= 1 or process.poll() is not None)
    fill(small_disk)
    line = ended(process, 1)
    assert line.startswith(f"rotorfmu: study stopped: --out {out}: cannot write: No space left on device")
    before = kept(out, "No space left on device")
    assert f"{len(before)} of them kept in {out} (marked partial)" in line
    (small_disk / "filler").unlink()  # the user makes room, then resumes
    resumes(small_disk, "mc.csv", before, capsys, "--workers", "1")


def test_the_only_worker_of_a_cluster_killed_keeps_the_finished_trials_and_resume_runs_the_rest(
    tmp_path,
    external_cluster,  # noqa: F811
    capsys,
):
    address, worker, _ = external_cluster
    process = start_study(tmp_path, "--scheduler", address, "--timeout", 8, "--out", "mc.csv")
    _wait(lambda: _aside_rows(tmp_path) >= 1 or process.poll() is not None)
    worker.kill()
    line = ended(process, 1)
    assert "the dask cluster lost its workers: none for 8 s" in line and "kept in mc.csv (marked partial)" in line
    before = kept(tmp_path / "mc.csv", "lost its workers")
    resumes(tmp_path, "mc.csv", before, capsys, "--workers", "1")  # on this machine's own cluster
