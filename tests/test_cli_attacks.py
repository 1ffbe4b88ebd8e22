"""Issue 13's attacks on the command line, re-run as a careless user would (subprocess).

Each must end in one line naming the culprit with the documented exit code and no
traceback: 2 for a mistake (refused before anything runs), 1 for a run that stopped
early (rows kept, the file marked partial), 130 / 143 for SIGINT / SIGTERM (rows
kept). No input is ever overwritten.
"""

import hashlib
import math
import os
import re
import resource
import signal
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

from rotorfmu.cosim import Results
from rotorfmu.cosim.ssd import Connection, DefaultExperiment, ParameterBinding, SystemStructure
from rotorfmu.cosim.ssv import ParameterSet, write_ssv
from support import systems
from support.cli import REPO, one_line, rotorfmu, start

QUADROTOR = REPO / "ssp" / "quadrotor.ssd"


def digest(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def loop_dir(tmp_path_factory):
    """The loop system with its lag's parameters in a bound .ssv file."""
    folder = tmp_path_factory.mktemp("attacks")
    write_ssv(ParameterSet("lag").add("tau", 0.2).add("k", 0.5).add("y0", 1.0), folder / "lag.ssv")
    structure = systems.loop_structure()
    structure.component("lag").bindings = [ParameterBinding(source="lag.ssv")]
    systems.write(structure, folder, "loop.ssd")
    return folder


def grid(results, h=0.1):
    k = np.rint(results.time / h)
    return np.array_equal(results.time, 0.0 + k * h) and np.array_equal(k, np.arange(len(k)))


# ------------------------------------------------------------------ 1. no input overwritten


@pytest.mark.parametrize("target", ["loop.ssd", "lag.ssv", "fmu"])
def test_out_naming_an_input_is_refused_and_the_input_kept(loop_dir, target):
    path = systems.toy_dir() / "ToyLag.fmu" if target == "fmu" else loop_dir / target
    before = digest(path)
    what = {
        "loop.ssd": "the system file",
        "lag.ssv": "a parameter file of component 'lag'",
        "fmu": "the FMU of component 'lag'",
    }[target]
    one_line(rotorfmu("simulate", loop_dir / "loop.ssd", "--out", path), 2, f"--out {path}: is {what}")
    assert digest(path) == before


def test_out_through_a_link_to_the_input_is_refused(loop_dir, tmp_path):
    link = tmp_path / "link.ssd"
    link.symlink_to(loop_dir / "loop.ssd")
    before = digest(loop_dir / "loop.ssd")
    one_line(rotorfmu("simulate", loop_dir / "loop.ssd", "--plot", link), 2, "is the system file")
    assert digest(loop_dir / "loop.ssd") == before and link.is_symlink()


def test_out_and_plot_naming_one_file(loop_dir, tmp_path):
    one_line(
        rotorfmu("simulate", loop_dir / "loop.ssd", "--out", tmp_path / "x.png", "--plot", tmp_path / "x.png"),
        2,
        "name the same file",
    )
    assert not (tmp_path / "x.png").exists()


def test_pack_out_naming_its_system_is_refused(loop_dir):
    before = digest(loop_dir / "loop.ssd")
    one_line(rotorfmu("pack", loop_dir / "loop.ssd", "--out", loop_dir / "loop.ssd"), 2, "is the system file")
    assert digest(loop_dir / "loop.ssd") == before


# ------------------------------------------------------------------ 2. values and options


@pytest.mark.parametrize(
    "args, fragments",
    [
        (["--stop-time", "inf"], ["--stop-time 'inf': not a finite number"]),
        (["--stop-time", "nan"], ["--stop-time 'nan': not a finite number"]),
        (["--step", "nan"], ["--step 'nan': not a finite number"]),
        (["--stop-time", "1e12"], ["points of 5 variables make about", "free there"]),
        (["--seed", "2147483648"], ["--seed: 2147483648 is outside the Integer range"]),
        (["--set", "lag.seed=-2147483649"], ["--set lag.seed: '-2147483649' is outside the Integer range"]),
        (["--set", "lag.u=1"], ["--set lag.u: the input is connected (int.p -> lag.u)"]),
        (["--plot", "r.xyz"], ["--plot r.xyz: unknown figure format '.xyz'"]),
        (["--out", "/nowhere/r.csv"], ["--out /nowhere/r.csv: folder /nowhere does not exist"]),
        (["--out", "."], ["--out .: not a file name"]),
        (["--out", ""], ["--out '': not a file name"]),
        (["--out", "sub"], ["--out sub: is a folder"]),
        (["--out", "a" * 300 + ".csv"], ["file name longer than"]),
        (["--out", "/proc/r.csv"], ["--out /proc/r.csv: cannot write in /proc"]),
    ],
    ids=lambda v: "_".join(v)[:40] if isinstance(v, list) and v[0].startswith("--") else None,
)
def test_mistakes_are_one_line_before_the_run(loop_dir, tmp_path, args, fragments):
    (tmp_path / "sub").mkdir()
    one_line(rotorfmu("simulate", loop_dir / "loop.ssd", *args, cwd=tmp_path), 2, *fragments)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sub"]  # nothing written, nothing left aside


def test_a_folder_as_the_system(tmp_path):
    one_line(rotorfmu("simulate", tmp_path, "--out", tmp_path / "r.csv"), 2, "is a folder, not a system file")


def test_a_closed_pipe_ends_quietly(loop_dir):
    """``rotorfmu simulate --out /dev/stdout | head -1``: no message, no traceback, the pipe's status."""
    process = start("simulate", loop_dir / "loop.ssd", "--stop-time", "1e4", "--out", "/dev/stdout")
    assert process.stdout.readline().startswith(b"time,")
    process.stdout.close()
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 141 and stderr == b""


def test_non_finite_output_stops_the_run_and_keeps_the_rows(loop_dir, tmp_path):
    """``k = 1e300`` is a valid gain; k u overflows once p has grown (ydot = inf)."""
    out = tmp_path / "r.csv"
    result = rotorfmu("simulate", loop_dir / "loop.ssd", "--set", "lag.k=1e308", "--out", out)
    line = one_line(result, 1, "component 'lag' output ydot is inf at t = 0 s (non-finite)", "1 point kept in")
    r = Results.read_csv(out)
    assert len(r) == 1 and math.isinf(r["lag.ydot"][0]) and r.partial.startswith("component 'lag' output ydot")
    assert "marked partial" in line


def test_a_write_failing_mid_run_keeps_the_rows_written_and_marks_partial(loop_dir, tmp_path):
    """A disk that fills up: the file size limit makes a chunk of rows fail to write mid-run."""

    def small_files():
        resource.setrlimit(resource.RLIMIT_FSIZE, (4000, resource.RLIM_INFINITY))

    warm = rotorfmu("simulate", loop_dir / "loop.ssd", "--out", loop_dir / "warm.csv")  # FMUs in the cache first
    assert warm.returncode == 0, warm.stderr
    out = tmp_path / "r.csv"
    result = rotorfmu("simulate", loop_dir / "loop.ssd", "--stop-time", "100", "--out", out, preexec_fn=small_files)
    line = one_line(result, 1, f"--out {out}: cannot write: File too large", "(marked partial)")
    r = Results.read_csv(out)
    assert 10 < len(r) < 1001 and grid(r) and f"{len(r)} points kept in {out}" in line
    assert "File too large" in r.partial and out.stat().st_size <= 4000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv", "r.csv.partial"]


# ------------------------------------------------------------------ systems and FMUs


def _write(structure, folder, name="s.ssd"):
    return systems.write(structure, folder, name)


@pytest.mark.parametrize("hint", [0.0, float("nan")], ids=["zero", "nan"])
def test_bad_step_size_hint(tmp_path, hint):
    s = systems.loop_structure()
    s.component("int").step_size = hint
    one_line(
        rotorfmu("simulate", _write(s, tmp_path), "--out", tmp_path / "r.csv"),
        2,
        "component 'int': step size",
        "must be a positive number",
    )


def test_non_finite_linear_transformation(tmp_path):
    s = systems.loop_structure()
    s.connections[0].factor = float("nan")
    one_line(
        rotorfmu("simulate", _write(s, tmp_path), "--out", tmp_path / "r.csv"),
        2,
        "connection lag.ydot -> int.a: LinearTransformation factor nan is not a finite number",
    )


@pytest.mark.parametrize(
    "args, code, fragments",
    [
        (
            ["--set", "vehicle.mass=1e308"],
            1,
            ["component 'vehicle' output v_dot[3] is -inf at t = 0 s", "1 point kept in", "(marked partial)"],
        ),
        (
            ["--set", "vehicle.wind[1]=3"],
            2,
            ["--set vehicle.wind[1]: the input is connected (wind.wind[1] -> vehicle.wind[1])"],
        ),
    ],
    ids=["huge mass", "connected wind"],
)
def test_the_quadrotor_attacks(tmp_path, args, code, fragments):
    one_line(
        rotorfmu("simulate", "--stop-time", "0.1", *args, "--out", tmp_path / "r.csv", cwd=tmp_path), code, *fragments
    )
    assert (tmp_path / "r.csv").exists() == (code == 1)


def test_empty_system(tmp_path):
    s = SystemStructure("empty", [], [], DefaultExperiment(0.0, 1.0, 0.1))
    one_line(rotorfmu("simulate", _write(s, tmp_path), "--out", tmp_path / "r.csv"), 2, "the system has no components")


def _copy_fmu(tmp_path, keep):
    source = systems.toy_dir() / "ToyLag.fmu"
    target = tmp_path / "ToyLag.fmu"
    with zipfile.ZipFile(source) as zin, zipfile.ZipFile(target, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item)
            if keep(item.filename, data) is not None:
                zout.writestr(item, keep(item.filename, data))
    return target


def test_fmu_without_a_linux64_binary(tmp_path):
    fmu = _copy_fmu(tmp_path, lambda name, data: None if name.startswith("binaries/linux64/") else data)
    s = systems.loop_structure()
    s.component("lag").source = str(fmu)
    one_line(
        rotorfmu("simulate", _write(s, tmp_path), "--out", tmp_path / "r.csv"),
        2,
        "component 'lag': ToyLag.fmu has no binary for linux64",
    )


def test_fmu_with_a_truncated_binary(tmp_path):
    fmu = _copy_fmu(tmp_path, lambda name, data: data[:1000] if name.endswith(".so") else data)
    s = systems.loop_structure()
    s.component("lag").source = str(fmu)
    one_line(
        rotorfmu(
            "simulate",
            _write(s, tmp_path),
            "--out",
            tmp_path / "r.csv",
            env={"ROTORFMU_CACHE": str(tmp_path / "cache")},
        ),
        2,
        "component 'lag': ToyLag.fmu: binary ToyLag.so is truncated (1000 of",
    )


def test_a_truncated_binary_in_the_cache_is_extracted_again(loop_dir, tmp_path):
    cache = tmp_path / "cache"
    env = {"ROTORFMU_CACHE": str(cache)}
    assert rotorfmu("simulate", loop_dir / "loop.ssd", "--out", tmp_path / "a.csv", env=env).returncode == 0
    for binary in cache.glob("fmu/*/binaries/linux64/*.so"):
        binary.write_bytes(binary.read_bytes()[:1000])
    result = rotorfmu("simulate", loop_dir / "loop.ssd", "--out", tmp_path / "b.csv", env=env)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "a.csv").read_text() == (tmp_path / "b.csv").read_text()


def test_csv_header_quotes_any_name(tmp_path):
    s = systems.loop_structure()
    s.component("lag").name = 'la,g "x"'
    s.connections = [Connection('la,g "x"', "ydot", "int", "a"), Connection("int", "p", 'la,g "x"', "u")]
    result = rotorfmu("simulate", _write(s, tmp_path), "--out", tmp_path / "r.csv")
    assert result.returncode == 0, result.stderr
    r = Results.read_csv(tmp_path / "r.csv")
    assert r.names[:2] == ['la,g "x".y', 'la,g "x".ydot'] and len(r) == 11 and r.values.shape == (11, 5)


# ------------------------------------------------------------------ archives


def _ssp(path, ssd_text, extra=()):
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", ssd_text)
        for name, data in extra:
            z.writestr(name, data)
    return path


@pytest.mark.parametrize("reference", ["../../../../../../../../etc/passwd", "/etc/passwd", "file:///etc/passwd"])
def test_archive_referring_outside_itself_is_refused_and_leaves_nothing(loop_dir, tmp_path, reference):
    from rotorfmu.cosim import archive
    from rotorfmu.cosim.ssd import read_ssd

    good = archive.pack(read_ssd(loop_dir / "loop.ssd"), tmp_path / "good.ssp")
    with zipfile.ZipFile(good) as z:
        entries = {name: z.read(name) for name in z.namelist()}
    text = entries["SystemStructure.ssd"].decode()
    packed = re.search(r'source="(resources/[^"]*lag\.ssv)"', text).group(1)  # the lag's parameters, packed
    entries["SystemStructure.ssd"] = text.replace(f'source="{packed}"', f'source="{reference}"').encode()
    ssp = _ssp(tmp_path / "evil.ssp", entries.pop("SystemStructure.ssd"), entries.items())
    cache = tmp_path / "cache"
    one_line(
        rotorfmu("simulate", ssp, "--out", tmp_path / "r.csv", env={"ROTORFMU_CACHE": str(cache)}),
        2,
        f"its parameter file {reference!r} is outside the archive",
    )
    assert not list(cache.glob("ssp/*")) and not (tmp_path / "r.csv").exists()
    assert rotorfmu("simulate", good, "--out", tmp_path / "r.csv", env={"ROTORFMU_CACHE": str(cache)}).returncode == 0


def test_zip_bomb_is_refused_and_leaves_nothing(loop_dir, tmp_path):
    cache = tmp_path / "cache"
    ssp = tmp_path / "bomb.ssp"
    with zipfile.ZipFile(ssp, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", (loop_dir / "loop.ssd").read_text())
        with z.open("resources/zeros.bin", "w") as f:
            block = bytes(1 << 20)
            for _ in range(32):
                f.write(block)
    assert ssp.stat().st_size < 200_000
    one_line(
        rotorfmu("simulate", ssp, "--out", tmp_path / "r.csv", env={"ROTORFMU_CACHE": str(cache)}),
        2,
        "archive entry 'resources/zeros.bin' expands",
        "likely zip bomb",
    )
    assert not [p for p in cache.rglob("*") if p.is_file()]


def test_extraction_size_limit(loop_dir, tmp_path):
    cache = tmp_path / "cache"
    ssp = _ssp(tmp_path / "big.ssp", (loop_dir / "loop.ssd").read_text(), [("resources/data.bin", os.urandom(4096))])
    one_line(
        rotorfmu(
            "simulate",
            ssp,
            "--out",
            tmp_path / "r.csv",
            env={"ROTORFMU_CACHE": str(cache), "ROTORFMU_MAX_EXTRACT_BYTES": "4000"},
        ),
        2,
        "more than the limit of 4000 (ROTORFMU_MAX_EXTRACT_BYTES)",
    )
    assert not [p for p in cache.rglob("*") if p.is_file()]


def test_cache_shows_and_prunes(loop_dir, tmp_path):
    cache = tmp_path / "cache"
    env = {"ROTORFMU_CACHE": str(cache)}
    assert rotorfmu("simulate", loop_dir / "loop.ssd", "--out", tmp_path / "r.csv", env=env).returncode == 0
    (cache / "fmu" / "0123456789ab.xyz.staging").mkdir()  # what a killed extraction leaves
    os.utime(cache / "fmu" / "0123456789ab.xyz.staging", (time.time() - 7200, time.time() - 7200))
    shown = rotorfmu("cache", env=env)
    assert shown.returncode == 0 and "fmu      3 entries" in shown.stdout and "(1 unfinished)" in shown.stdout
    pruned = rotorfmu("cache", "prune", env=env)
    assert pruned.returncode == 0 and "removed 1 entries" in pruned.stdout  # the recent ones are kept
    assert len(list((cache / "fmu").iterdir())) == 2
    assert rotorfmu("cache", "prune", "--all", env=env).returncode == 0
    assert list((cache / "fmu").iterdir()) == []
    one_line(rotorfmu("cache", "prune", "--older-than", "soon", env=env), 2, "--older-than 'soon': not a number")


# ------------------------------------------------------------------ 3. signals


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["SIGINT", "SIGTERM"])
def test_a_signal_stops_at_the_step_and_keeps_every_row(loop_dir, tmp_path, signum, code):
    out = tmp_path / "r.csv"
    process = start("simulate", loop_dir / "loop.ssd", "--stop-time", "1e5", "--out", out, cwd=tmp_path, text=True)
    deadline = time.time() + 120
    while time.time() < deadline:  # until rows stream into the file written aside
        aside = list(tmp_path.glob(".rotorfmu-*.part.csv"))
        if aside and aside[0].stat().st_size > 20_000:
            break
        time.sleep(0.05)
    process.send_signal(signum)
    _, stderr = process.communicate(timeout=120)
    lines = stderr.strip().splitlines()
    assert process.returncode == code, stderr
    assert len(lines) == 1 and "Traceback" not in stderr and "failed" not in stderr, stderr
    assert lines[0].startswith("rotorfmu: interrupted at t = ") and signal.Signals(signum).name in lines[0]
    r = Results.read_csv(out)
    assert r.partial.startswith("interrupted at t = ") and len(r) > 100 and grid(r)
    assert f"interrupted at t = {r.time[-1]:.10g} s" in lines[0] and f"{len(r)} points kept" in lines[0]
    assert not list(tmp_path.glob(".rotorfmu-*"))


# ------------------------------------------------------------------ 2. memory flat in simulated time

PEAK = """
import sys, tracemalloc
from rotorfmu.cosim import Master
from rotorfmu.cosim.results import CsvWriter

system, stop, keep, out = sys.argv[1], float(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
with Master(system, stop_time=stop, max_points=keep) as master:
    writer = CsvWriter(out, master.names, master.types)
    master.add_writer(writer)
    master.initialize()
    tracemalloc.start()
    master.run()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    writer.close()
print(peak)
"""


def fresh_peak(*args):
    """Peak traced allocations of a run in a fresh interpreter: nothing another test did can move it."""
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-c", PEAK, *map(str, args)], capture_output=True, text=True, timeout=300, check=False
    )
    assert done.returncode == 0, done.stderr
    return int(done.stdout.split()[-1])


@pytest.mark.parametrize("keep", [2, 200], ids=["csv only", "csv and a bounded figure"])
def test_peak_memory_is_flat_in_simulated_time(loop_dir, tmp_path, keep):
    """Peak allocations (numpy included) while the master runs as the CLI runs it, 300 s against 30 s.

    Each run is measured in its own fresh interpreter, from the start of the run: what
    loading costs, and what other tests left behind, cannot hide or move what the run
    costs. Rows kept in memory would make the longer run about ten times the shorter.
    """
    peaks = {stop: fresh_peak(loop_dir / "loop.ssd", stop, keep, tmp_path / f"r{stop:g}.csv") for stop in (30, 300)}
    assert len(Results.read_csv(tmp_path / "r300.csv")) == 3001
    assert peaks[300] < 1.3 * peaks[30], peaks
