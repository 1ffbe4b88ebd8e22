"""Issue 24's attacks on the studies and the commands around them, run as a careless user would.

Each ends with the promised exit code (2 a mistake refused before anything runs, 1 a
run or study that stopped early, 130 SIGINT), at most one line on stderr, no input
changed, and the finished rows kept (a plain CSV that pandas and the csv module read
as it is; ``NAME.partial`` beside it says why it is partial).
"""

import contextlib
import csv
import hashlib
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from rotorfmu.cosim.files import partial_marker
from rotorfmu.cosim.results import Results
from rotorfmu.cosim.ssd import ParameterBinding
from rotorfmu.cosim.ssv import ParameterSet, write_ssv
from support import systems
from support.cli import REPO, one_line, refused, rotorfmu, sigint_restored

QUADROTOR = REPO / "ssp" / "quadrotor.ssd"
QUIET = ("--no-progress",)


def digest(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def loop(tmp_path_factory):
    """The loop system (toy FMUs, fast) with its lag's parameters in a bound .ssv; its FMUs in the cache."""
    folder = tmp_path_factory.mktemp("study_attacks")
    write_ssv(ParameterSet("lag").add("tau", 100.0).add("k", 0.5).add("y0", 1.0), folder / "lag.ssv")
    structure = systems.loop_structure()
    structure.component("lag").bindings = [ParameterBinding(source="lag.ssv")]
    path = systems.write(structure, folder, "loop.ssd")
    warm = rotorfmu("simulate", path, "--out", folder / "warm.csv")
    assert warm.returncode == 0, warm.stderr
    return path


def in_process(*args, capsys):
    """``rotorfmu ARGS`` run by :func:`rotorfmu.cli.main` in this process, as a CompletedProcess (no
    interpreter start: for the refusals that end before anything runs)."""
    from rotorfmu.cli import main

    try:
        code = main([str(a) for a in args])
    except SystemExit as stop:  # argparse's own exit
        code = stop.code
    captured = capsys.readouterr()
    return subprocess.CompletedProcess(args, code, captured.out, captured.err)


def checked_lines(result, code):
    """Exit ``code``, at most one line on stderr and no traceback; the line (or '')."""
    lines = result.stderr.strip().splitlines()
    assert result.returncode == code, result.stderr
    assert len(lines) <= 1 and "Traceback" not in result.stderr, result.stderr
    return lines[0] if lines else ""


def read_both_ways(path):
    """The CSV as pandas and as the csv module read it, with nothing told about a marker."""
    frame = pd.read_csv(path)
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    assert rows and all(len(r) == len(rows[0]) for r in rows), "a line that is no row"
    return frame, rows


# ------------------------------------------------------------------ 1. one output guard


def _fmu_of(loop):
    from rotorfmu.cosim.ssd import read_ssd

    structure = read_ssd(loop)
    return Path(structure.resolve(structure.component("lag").source))


@pytest.mark.parametrize(
    "command, option, target, what",
    [
        ("sweep", "--out", "system", "the system file"),
        ("sweep", "--out", "ssv", "a parameter file of component 'lag'"),
        ("sweep", "--out", "fmu", "the FMU of component 'lag'"),
        ("sweep", "--plot", "link to system", "the system file"),
        ("sweep", "--out", "hard link to ssv", "a parameter file of component 'lag'"),
        ("simulate", "--animate", "link to system", "the system file"),
        ("simulate", "--out", "link to fmu", "the FMU of component 'lag'"),
        ("pack", "--out", "link to fmu", "the FMU of component 'lag'"),
        ("pack", "--out", "hard link to ssv", "a parameter file of component 'lag'"),
    ],
)
def test_no_output_may_name_a_file_the_run_reads(loop, tmp_path, command, option, target, what):
    sources = {"system": loop, "ssv": loop.parent / "lag.ssv", "fmu": _fmu_of(loop)}
    kind = target.rsplit(" ", 1)[-1]
    path = sources[kind]
    suffix = {"--plot": ".png", "--animate": ".gif"}.get(option, ".csv")
    if target.startswith("link"):
        path = tmp_path / f"link{suffix}"
        path.symlink_to(sources[kind])
    elif target.startswith("hard link"):
        path = tmp_path / f"hard{suffix}"
        os.link(sources[kind], path)
    before = digest(sources[kind])
    args = ["--vary", "lag.k=0.1:0.2:2", *QUIET] if command == "sweep" else []
    refused(rotorfmu(command, loop, *args, option, path, cwd=tmp_path), f"{option} {path}: is {what}")
    assert digest(sources[kind]) == before
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".rotorfmu-")]


def test_montecarlo_output_naming_one_of_its_fmus_is_refused(tmp_path):
    from rotorfmu.systems.quadrotor import fmu_paths

    name, fmu = sorted(fmu_paths().items())[0]
    before = digest(fmu)
    refused(
        rotorfmu("montecarlo", "wind-ukf", "--trials", "1", "--out", fmu, *QUIET, cwd=tmp_path),
        f"--out {fmu}: is the FMU of {name}",
    )
    assert digest(fmu) == before


# ------------------------------------------------------------------ 3. options checked before any worker


@pytest.mark.parametrize(
    "args, fragments",
    [
        (["--vary", "lag.k=0.1:0.2:2", "--algorithm", "foo"], ["unknown algorithm 'foo'"]),
        (["--vary", "lag.k=0.1:0.2:100000000"], ["100000000 runs, more than the limit of 100000", "--max-runs"]),
        (["--vary", "lag.k=0:1:1000", "--vary", "lag.tau=1:2:1000"], ["(1000 x 1000): 1000000 runs"]),
        (["--vary", "lag.k=0:1", "--samples", "1000000000"], ["--samples 1000000000: 1000000000 runs, more than"]),
        (["--vary", "lag.k=0.1:0.2:3", "--max-runs", "2"], ["3 runs, more than the limit of 2"]),
        (["--vary", "lag.k=0.1:0.2:2", "--max-runs", "0"], ["--max-runs 0: must be at least 1"]),
        (["--vary", "lag.k=0_1:0.2:2"], ["START and STOP must be numbers"]),
        (["--vary", "lag.k=0.1:0.2:\u0663"], ["N '\u0663' is not an integer"]),
        (["--vary", "lag.k=0.1:0.2:2", "--set", "lag.tau=1_00"], ["--set lag.tau: '1_00' is not a number"]),
        (["--vary", "lag.k=0.1:0.2:2", "--stop-time", "\uff11\uff10"], ["--stop-time '\uff11\uff10': not a number"]),
        (["--vary", "lag.k=0.1:0.2:2", "--seed", "1_0"], ["--seed '1_0': not an integer"]),
        (["--vary", "lag.k=0.1:0.2:2", "--workers", "100000"], ["--workers 100000: more than 8 per core"]),
        (["--vary", "lag.k=0.1:0.2:2", "--timeout", "nan"], ["--timeout 'nan': must be a positive finite number"]),
    ],
    ids=lambda v: " ".join(v)[:48] if isinstance(v, list) and v and v[0].startswith("--") else None,
)
def test_sweep_mistakes_are_refused_before_any_worker_starts(loop, tmp_path, args, fragments, capsys):
    refused(in_process("sweep", loop, *args, "--out", tmp_path / "s.csv", capsys=capsys), *fragments)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(
    "vary, fragment",
    [
        ("vehicle.mass=-0.03:-0.01:2", "--vary vehicle.mass=-0.03: -0.03 is below the variable's min 0"),
        ("vehicle.num_rotors=2:4:3", "is below the variable's min 3"),
        ("vehicle.mass=0:0.03:2", "'vehicle' failed to initialise"),  # within min = 0, refused by the FMU: mass > 0
    ],
)
def test_sweep_values_the_system_refuses_are_refused_before_any_worker_starts(tmp_path, vary, fragment):
    refused(rotorfmu("sweep", QUADROTOR, "--vary", vary, "--out", tmp_path / "s.csv", *QUIET, cwd=tmp_path), fragment)
    assert not list(tmp_path.iterdir())


def test_montecarlo_trials_beyond_the_limit_are_refused_at_once(tmp_path):
    refused(
        rotorfmu("montecarlo", "wind-ukf", "--trials", "1000000000", *QUIET, cwd=tmp_path),
        "--trials 1000000000: more than the limit of 100000; give --max-trials 1000000000",
    )
    refused(rotorfmu("montecarlo", "wind-ukf", "--trials", "1e9", cwd=tmp_path), "--trials '1e9': not an integer")
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["--set", "lag.k=0_5"], "--set lag.k: '0_5' is not a number"),
        (["--set", "lag.k=\u0663"], "--set lag.k: '\u0663' is not a number"),
        (["--set", "lag.k=-1"], None),  # a plain negative number is a number
        (["--stop-time", "1_0"], "--stop-time '1_0': not a number"),
        (["--seed", "\u0967"], "--seed '\u0967': not an integer"),
        (["--stop-time"], "argument --stop-time: expected one argument"),
        (["--bogus"], "unrecognized arguments: --bogus"),
    ],
)
def test_simulate_reads_numbers_strictly(loop, tmp_path, args, fragment, capsys):
    result = in_process("simulate", loop, *args, "--out", tmp_path / "r.csv", capsys=capsys)
    if fragment is None:
        assert result.returncode == 0, result.stderr
        assert Results.read_csv(tmp_path / "r.csv").partial is None
        return
    refused(result, fragment)


def test_an_animation_that_would_keep_too_many_points_is_refused_before_the_run(loop, tmp_path):
    result = rotorfmu(
        "simulate", loop, "--stop-time", "1e5", "--animate", "a.gif", cwd=tmp_path, env={"ROTORFMU_MAX_MEMORY": "1e6"}
    )
    refused(result, "--animate a.gif: it keeps every point, 1000001 points of 5 variables", "ROTORFMU_MAX_MEMORY")
    assert not list(tmp_path.iterdir())


def test_an_output_folder_removed_mid_run_keeps_the_rows_in_a_rescued_copy(loop, tmp_path):
    (tmp_path / "out").mkdir()
    process = subprocess.Popen(
        [sys.executable, "-m", "rotorfmu", "simulate", str(loop), "--stop-time", "3e3", "--out", "out/r.csv"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    _wait(lambda: _aside_rows(tmp_path / "out") > 100 or process.poll() is not None)
    for path in (tmp_path / "out").iterdir():  # what `rm -r out` does
        path.unlink()
    (tmp_path / "out").rmdir()
    _, stderr = process.communicate(timeout=300)
    line = checked_lines(subprocess.CompletedProcess([], process.returncode, "", stderr), 1)
    (rescued,) = tmp_path.glob("r-rescued-*.csv")
    assert f"--out out/r.csv: cannot write: No such file or directory; the rows are kept in {rescued}" in line
    frame, _ = read_both_ways(rescued)
    assert len(frame) > 100 and frame["time"].dtype == np.float64
    np.testing.assert_allclose(frame["time"], 0.1 * np.arange(len(frame)), rtol=0, atol=1e-9)
    assert Results.read_csv(rescued).partial.startswith("--out out/r.csv: cannot write")


def test_a_parameter_file_reads_numbers_strictly(tmp_path):
    (tmp_path / "lag.ssv").write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
        'version="1.0" name="lag"><ssv:Parameters>'
        '<ssv:Parameter name="k"><ssv:Real value="0_5"/></ssv:Parameter>'
        "</ssv:Parameters></ssv:ParameterSet>\n"
    )
    structure = systems.loop_structure()
    structure.component("lag").bindings = [ParameterBinding(source="lag.ssv")]
    path = systems.write(structure, tmp_path, "loop.ssd")
    refused(rotorfmu("simulate", path, "--out", tmp_path / "r.csv"), "'0_5' is not a number")
    assert not (tmp_path / "r.csv").exists()


def test_strict_numbers():
    from rotorfmu.parsing import integer, real

    assert [real(t) for t in ("0.03", "3e-2", ".5", "-1", "+2.", "1E5")] == [0.03, 0.03, 0.5, -1.0, 2.0, 1e5]
    assert math.isinf(real("inf")) and math.isnan(real("nan")) and real(7) == 7.0
    for text in ("0_03", "\u0663", "\uff11", "1e", "", "e5", "0x1", "1 2", "1,5"):
        with pytest.raises(ValueError):
            real(text)
    assert integer(" -3 ") == -3
    for text in ("1_0", "1.0", "\u0663", "1e3", "", 1.0):
        with pytest.raises(ValueError):
            integer(text)


def test_linearize_refuses_a_mat_file_it_cannot_write_before_the_trim(tmp_path, capsys):
    mat = tmp_path / "no" / "x.mat"
    refused(in_process("linearize", "--mat", mat, capsys=capsys), f"--mat {mat}: folder {mat.parent} does not exist")


def test_option_mistakes_of_build_exit_2_in_one_line():
    for args in (["--native", "--arrays"], ["--arrays"], ["--fmi-version", "3"], ["--fmi-version", "4"]):
        line = one_line(rotorfmu("build", *args), 2)
        assert line.startswith("rotorfmu: error: ") and ("--arrays" in line or "--fmi-version" in line), line


# ------------------------------------------------------------------ CC split as make splits it


def test_cc_with_flags_is_a_compiler(monkeypatch, tmp_path):
    from rotorfmu.cosim import sweep
    from rotorfmu.parsing import c_compiler

    gcc = "gcc" if subprocess.run(["which", "gcc"], capture_output=True).returncode == 0 else "cc"
    monkeypatch.setenv("CC", f"{gcc} -O0")
    assert c_compiler() == [gcc, "-O0"]
    assert sweep.LIBRARY.compile(tmp_path / "rf_sweep.so") and (tmp_path / "rf_sweep.so").stat().st_size > 1000
    monkeypatch.setenv("CC", f"'{subprocess.check_output(['which', gcc], text=True).strip()}' -O1 -g0")
    assert c_compiler()[1:] == ["-O1", "-g0"]
    for missing in ("no-such-cc -O2", "'unbalanced", "  "):
        monkeypatch.setenv("CC", missing)
        assert (c_compiler() is None) == (missing.strip() != ""), missing  # blank: the default cc


# ------------------------------------------------------------------ 2. rows streamed, kept whatever ends the study


def _aside_rows(folder):
    """Data rows in the CSV a study is streaming (written aside, hidden name)."""
    for path in folder.glob(".rotorfmu-*.part.csv"):
        with contextlib.suppress(OSError):
            return max(0, len(path.read_text().splitlines()) - 1)
    return 0


def _wait(condition, timeout=240):
    deadline = time.monotonic() + timeout
    while not condition() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert condition(), "timed out"


def start_sweep(loop, folder, *args, **options):
    return subprocess.Popen(
        [sys.executable, "-m", "rotorfmu", "sweep", str(loop), *map(str, args)],
        cwd=folder,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **options,
    )


def test_ctrl_c_twice_keeps_every_finished_row(loop, tmp_path):
    """Ctrl-C, then Ctrl-C again while the study keeps its rows and shuts the cluster down: one stop."""
    process = start_sweep(
        loop,
        tmp_path,
        "--vary",
        "lag.k=0.1:0.9:12",
        "--stop-time",
        "300",
        "--workers",
        "1",
        "--out",
        "s.csv",
        *QUIET,
        start_new_session=True,
        preexec_fn=sigint_restored,
    )
    _wait(lambda: _aside_rows(tmp_path) >= 2 or process.poll() is not None)
    for _ in range(3):  # what an impatient user does: the second and third land during the shutdown
        os.killpg(process.pid, signal.SIGINT)
        time.sleep(0.3)
    _, stderr = process.communicate(timeout=120)
    line = checked_lines(subprocess.CompletedProcess([], process.returncode, "", stderr), 130)
    frame, rows = read_both_ways(tmp_path / "s.csv")
    assert line == f"rotorfmu: interrupted after {len(frame)} of 12 runs; the finished ones are in s.csv"
    assert 2 <= len(frame) < 12 and set(frame["status"]) == {"ok"} and len(rows) == len(frame) + 1
    np.testing.assert_array_equal(frame["lag.k"], np.linspace(0.1, 0.9, 12)[: len(frame)])
    assert "interrupted after" in partial_marker(tmp_path / "s.csv").read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.csv", "s.csv.partial"]


def test_a_sweep_whose_file_cannot_grow_keeps_the_rows_it_wrote(loop, tmp_path):
    """RLIMIT_FSIZE (inherited by the cluster's workers too): the CSV stops growing mid-sweep."""

    def small_files():
        import resource

        resource.setrlimit(resource.RLIMIT_FSIZE, (1200, resource.RLIM_INFINITY))

    result = rotorfmu(
        "sweep",
        loop,
        "--vary",
        "lag.k=0.1:0.9:80",
        "--workers",
        "1",
        "--out",
        tmp_path / "s.csv",
        *QUIET,
        preexec_fn=small_files,
        cwd=tmp_path,
    )
    line = checked_lines(result, 1)
    frame, rows = read_both_ways(tmp_path / "s.csv")
    assert line.startswith("rotorfmu: study stopped: --out ") and "cannot write: File too large" in line
    assert f"{len(frame)} of them kept in {tmp_path / 's.csv'} (marked partial)" in line
    assert 3 <= len(frame) < 80 and set(frame["status"]) == {"ok"}
    np.testing.assert_array_equal(frame["lag.k"], np.linspace(0.1, 0.9, 80)[: len(frame)])
    assert "File too large" in partial_marker(tmp_path / "s.csv").read_text()


@pytest.fixture
def small_disk(tmp_path):
    """A 16 MB tmpfs mounted for the test (we are root in CI), unmounted after."""
    disk = tmp_path / "disk"
    disk.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=16m", "tmpfs", str(disk)], capture_output=True)
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {mounted.stderr.decode().strip()}")
    try:
        yield disk
    finally:
        subprocess.run(["umount", "-l", str(disk)], check=False)


def fill(disk):
    """Take every free byte of ``disk`` (what another program writing there does)."""
    with open(disk / "filler", "wb") as f:
        with contextlib.suppress(OSError):
            while True:
                f.write(bytes(1 << 16))
                f.flush()


def test_simulate_on_a_disk_that_fills_up_keeps_its_rows_and_marks_partial(loop, small_disk):
    out = small_disk / "r.csv"
    process = subprocess.Popen(
        [sys.executable, "-m", "rotorfmu", "simulate", str(loop), "--stop-time", "1e4", "--out", str(out), "--quiet"],
        cwd=small_disk,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    _wait(lambda: _aside_rows(small_disk) > 500 or process.poll() is not None)
    fill(small_disk)
    _, stderr = process.communicate(timeout=300)
    line = checked_lines(subprocess.CompletedProcess([], process.returncode, "", stderr), 1)
    assert f"--out {out}: cannot write: No space left on device" in line and "(marked partial)" in line
    frame, rows = read_both_ways(out)
    assert frame["time"].dtype == np.float64 and len(frame) > 500 and f"{len(frame)} points kept in" in line
    np.testing.assert_allclose(frame["time"], 0.1 * np.arange(len(frame)), rtol=0, atol=1e-9)
    r = Results.read_csv(out)
    assert "No space left on device" in r.partial and len(r) == len(frame)
    assert sorted(p.name for p in small_disk.iterdir()) == ["filler", "r.csv", "r.csv.partial"]


def test_a_sweep_on_a_disk_that_fills_up_keeps_its_finished_rows(loop, small_disk):
    """The disk is filled after 3 rows; the CSV's first page still takes some 100 rows, the next one fails."""
    out = small_disk / "s.csv"
    process = start_sweep(
        loop, small_disk, "--vary", "lag.k=0.1:0.9:300", "--stop-time", "5", "--workers", "1", "--out", out, *QUIET
    )
    _wait(lambda: _aside_rows(small_disk) >= 3 or process.poll() is not None)
    fill(small_disk)
    _, stderr = process.communicate(timeout=300)
    line = checked_lines(subprocess.CompletedProcess([], process.returncode, "", stderr), 1)
    assert "cannot write: No space left on device" in line and "(marked partial)" in line
    frame, _ = read_both_ways(out)
    assert 10 <= len(frame) < 300 and set(frame["status"]) == {"ok"} and "wall_time" not in frame
    np.testing.assert_array_equal(frame["lag.k"], np.linspace(0.1, 0.9, 300)[: len(frame)])
    assert "No space left on device" in partial_marker(out).read_text()


# ------------------------------------------------------------------ 5. lost workers


@pytest.fixture
def external_cluster(tmp_path):
    """A dask scheduler and one worker (no nanny: killed, it stays dead), as processes of their own."""
    file = tmp_path / "scheduler.json"
    env = dict(os.environ, PYTHONPATH=str(REPO))
    scheduler = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--scheduler-file", str(file), "--port", "0"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=env,
        cwd=tmp_path,
    )
    import json

    def written():
        try:
            return bool(json.loads(file.read_text())["address"])
        except (OSError, ValueError, KeyError):
            return False

    _wait(written, 60)
    worker = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_worker", "--scheduler-file", str(file)]
        + ["--no-nanny", "--nthreads", "1"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=env,
        cwd=tmp_path,
    )
    address = json.loads(file.read_text())["address"]
    try:
        yield address, worker, scheduler
    finally:
        for process in (worker, scheduler):
            process.kill()
            process.wait(30)


def test_the_only_worker_of_a_scheduler_killed_mid_sweep_is_one_line(loop, tmp_path, external_cluster):
    address, worker, _ = external_cluster
    process = start_sweep(
        loop,
        tmp_path,
        "--vary",
        "lag.k=0.1:0.9:20",
        "--stop-time",
        "100",
        "--scheduler",
        address,
        "--timeout",
        "8",
        "--out",
        "s.csv",
        *QUIET,
    )
    _wait(lambda: _aside_rows(tmp_path) >= 2 or process.poll() is not None)
    worker.kill()
    _, stderr = process.communicate(timeout=120)
    line = checked_lines(subprocess.CompletedProcess([], process.returncode, "", stderr), 1)
    assert "the dask cluster lost its workers: none for 8 s" in line and "(marked partial)" in line
    frame, _ = read_both_ways(tmp_path / "s.csv")
    assert 2 <= len(frame) < 20 and set(frame["status"]) == {"ok"}
    assert "lost its workers" in partial_marker(tmp_path / "s.csv").read_text()


def test_the_scheduler_killed_mid_sweep_is_one_line(loop, tmp_path, external_cluster):
    address, _, scheduler = external_cluster
    process = start_sweep(
        loop, tmp_path, "--vary", "lag.k=0.1:0.9:20", "--stop-time", "100", "--scheduler", address, "--timeout", "8"
    )
    _wait(lambda: _aside_rows(tmp_path) >= 2 or process.poll() is not None)
    scheduler.kill()
    _, stderr = process.communicate(timeout=120)
    line = checked_lines(subprocess.CompletedProcess([], process.returncode, "", stderr), 1)
    assert "the dask scheduler went away" in line and "kept in sweep.csv (marked partial)" in line
    frame, _ = read_both_ways(tmp_path / "sweep.csv")
    assert 2 <= len(frame) < 20 and set(frame["status"]) == {"ok"}  # an unfinished run is no failed row


# ------------------------------------------------------------------ the figure of a sweep that failed throughout


def test_a_sweep_plot_when_every_run_failed_is_one_line(loop, tmp_path):
    result = rotorfmu(
        "sweep",
        loop,
        "--vary",
        "lag.k=1e308:1e308:2",
        "--out",
        "s.csv",
        "--plot",
        "s.png",
        "--workers",
        "1",
        *QUIET,
        cwd=tmp_path,
    )
    line = checked_lines(result, 1)
    assert line.startswith("rotorfmu: study failed: all 2 runs failed, the first: ") and "non-finite" in line
    assert line.endswith("the reasons are in s.csv")
    frame, _ = read_both_ways(tmp_path / "s.csv")
    assert list(frame["status"]) == ["failed", "failed"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.csv"]  # a complete table, no figure


# ------------------------------------------------------------------ 7. QuadrotorEnv


def test_quadrotor_env_checks_its_actions_and_options():
    from rotorfmu.errors import UserError
    from rotorfmu.learning import QuadrotorEnv

    env = QuadrotorEnv(control_mode="cmd_ctbr", max_time=0.1)
    env.reset(seed=0)
    for action, fragment in (
        (np.zeros(5), "action of shape (5,); expected shape (4,)"),
        (np.zeros((2, 2)), "action of shape (2, 2); expected shape (4,)"),
        (np.array(["a"] * 4), "action of dtype <U1; expected shape (4,)"),
        (np.full(4, np.nan), "is not finite; expected shape (4,)"),
    ):
        with pytest.raises(UserError, match=fragment.replace("(", r"\(").replace(")", r"\)")):
            env.step(action)
    for bad in (float("nan"), -1.0, "2", float("inf")):
        with pytest.raises(UserError, match="pos_bound = .* must be a finite number >= 0"):
            env.reset(options={"pos_bound": bad})
    env.close()


def test_quadrotor_env_flies_the_hexarotor():
    """Six rotors: one action per rotor; hover speeds hold the altitude, full speed climbs."""
    from rotorfmu.learning import QuadrotorEnv
    from rotorfmu.vehicles import get

    env = QuadrotorEnv(quad_params=get("hexarotor"), control_mode="cmd_motor_speeds", max_time=0.3)
    assert env.action_space.shape == (6,)
    obs, _ = env.reset(seed=0, options={"initial_states": "deterministic"})
    hover = (env.hover_speed - env.rotor_speed_min) / (env.rotor_speed_max - env.rotor_speed_min) * 2 - 1
    for _ in range(20):
        obs, *_ = env.step(np.full(6, hover, dtype=np.float32))
    assert abs(obs[2]) < 0.01 and np.linalg.norm(obs[3:6]) < 0.05  # 0.2 s at hover: z and v barely move
    env.reset(seed=0, options={"initial_states": "deterministic"})
    for _ in range(20):
        obs, *_ = env.step(np.ones(6))
    assert obs[2] > 0.05 and obs[5] > 0.5  # full speed: it climbs
    env.close()


# ------------------------------------------------------------------ 8. soak: 1e6 s in bounded memory

RUN_POINT = """
import sys, tracemalloc
from rotorfmu.studies.parameter_sweep import load, run_point

path, stop = sys.argv[1], float(sys.argv[2])
load(path, stop, 20.0)
tracemalloc.start()
row = run_point(path, stop, 20.0, "gauss-seidel", None, {}, **{"lag.tau": 100.0})
print(row["status"], tracemalloc.get_traced_memory()[1])
"""

RUN_POINTS = """
import sys, tracemalloc
from rotorfmu.studies.parameter_sweep import load, run_points

path, stop = sys.argv[1], float(sys.argv[2])
load(path, stop, 20.0)
tracemalloc.start()
rows = run_points(path, stop, 20.0, "gauss-seidel", None, {}, [{"lag.tau": 100.0}, {"lag.tau": 200.0}])
print(",".join(r["status"] for r in rows), tracemalloc.get_traced_memory()[1])
"""

SIMULATE = """
import sys, tracemalloc
from rotorfmu.cli import main

tracemalloc.start()
code = main(["simulate", sys.argv[1], "--stop-time", sys.argv[2], "--step", "20", "--out", sys.argv[3], "--quiet"])
print(code, tracemalloc.get_traced_memory()[1])
"""


def fresh(script, *args):
    """``(first word, peak traced bytes)`` printed by ``script`` run in a fresh interpreter (no other test moves it)."""
    done = subprocess.run(
        [sys.executable, "-c", script, *map(str, args)], capture_output=True, text=True, timeout=600, check=False
    )
    assert done.returncode == 0, done.stderr
    word, peak = done.stdout.split()[-2:]
    return word, int(peak)


def test_soak_a_1e6_s_sweep_run_and_simulate_stay_in_bounded_memory(loop, tmp_path):
    """5e4 points of 1e6 s against 500 of 1e4 s: keeping every point would take 2.4 MB more."""
    short, long = fresh(RUN_POINT, loop, 1e4), fresh(RUN_POINT, loop, 1e6)
    assert short[0] == long[0] == "ok"
    assert long[1] < 1.3 * short[1] + 200_000, (short, long)
    short, long = fresh(RUN_POINTS, loop, 1e4), fresh(RUN_POINTS, loop, 1e6)  # a worker's batch of runs
    assert short[0] == long[0] == "ok,ok"
    assert long[1] < 1.3 * short[1] + 200_000, (short, long)
    short, long = (fresh(SIMULATE, loop, stop, tmp_path / f"r{stop:g}.csv") for stop in (1e4, 1e6))
    assert short[0] == long[0] == "0"
    assert long[1] < 1.3 * short[1] + 200_000, (short, long)
    r = Results.read_csv(tmp_path / "r1e+06.csv")
    assert len(r) == 50_001 and r.time[-1] == 1e6 and r.partial is None
    # the loop settles where the lag's rate vanishes: y = k p (k = 0.5)
    assert abs(0.5 * r["int.p"][-1] - r["lag.y"][-1]) < 1e-6 * max(1.0, abs(r["lag.y"][-1]))


def test_soak_a_1e6_s_sweep_finishes(loop, tmp_path):
    result = rotorfmu(
        "sweep",
        loop,
        "--vary",
        "lag.tau=100:100:1",
        "--stop-time",
        "1e6",
        "--step",
        "10",
        "--workers",
        "1",
        "--out",
        "s.csv",
        *QUIET,
        cwd=tmp_path,
        timeout=900,
    )
    assert result.returncode == 0, result.stderr
    frame, _ = read_both_ways(tmp_path / "s.csv")
    assert list(frame["status"]) == ["ok"] and not partial_marker(tmp_path / "s.csv").exists()
