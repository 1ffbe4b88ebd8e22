"""SIGINT and SIGTERM stop a run at a communication point, keep every row and blame nobody; bounded recorders.

The signals are real: the process sends them to itself from the master's per-point
hook, i.e. while the master steps (the toy FMUs run Python inside this process,
where a KeyboardInterrupt would have killed them).
"""

import io
import os
import signal

import numpy as np
import pytest

from rotorfmu.cosim import Master
from rotorfmu.cosim.interrupts import Interrupted, SignalGuard
from rotorfmu.cosim.results import MemoryRecorder
from support import systems


@pytest.fixture(scope="module")
def loop_ssd(tmp_path_factory):
    return systems.write(systems.loop_structure(), tmp_path_factory.mktemp("signals"))


def _kill_at(k_signal, signum):
    def until(k, values):
        if k == k_signal:
            os.kill(os.getpid(), signum)
        return False

    return until


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_a_signal_stops_at_the_point_and_the_components_live_on(loop_ssd, signum, code, algorithm):
    previous = signal.getsignal(signum)
    with Master(loop_ssd, algorithm=algorithm) as m:
        with pytest.raises(Interrupted) as caught:
            m.run(until=_kill_at(5, signum))
        error = caught.value
        assert isinstance(error, KeyboardInterrupt) and error.exit_code == code and error.signum == signum
        assert str(error) == f"interrupted at t = 0.5 s ({signal.Signals(signum).name})"
        assert len(error.results) == 6 and error.results.partial == "interrupted at t = 0.5 s"
        m.step(2)  # no FMU was hurt: the run goes on from where it stopped
        assert len(m.results()) == 8 and list(m.results()["int.count"]) == list(range(8))
    assert signal.getsignal(signum) is previous  # the handler is put back


def test_nested_guards_share_the_signal():
    with SignalGuard() as outer:
        with SignalGuard() as inner:
            os.kill(os.getpid(), signal.SIGINT)
        assert inner.received == signal.SIGINT
        assert outer.received == signal.SIGINT
    with SignalGuard() as again:
        assert again.received == 0


def test_environment_run_raises_with_the_partial_results_dict():
    from rotorfmu import Environment, Multirotor, SE3Control
    from rotorfmu.trajectories import HoverTraj
    from rotorfmu.vehicles import crazyflie

    def terminate(t, state):
        if abs(t - 0.05) < 1e-9:
            os.kill(os.getpid(), signal.SIGINT)
        return None

    env = Environment(vehicle=Multirotor(crazyflie), controller=SE3Control(crazyflie), trajectory=HoverTraj())
    with pytest.raises(Interrupted) as caught:
        env.run(t_final=1.0, terminate=terminate)
    results = caught.value.results
    assert results is env.result and len(results["time"]) == 6 and results["state"]["x"].shape == (6, 3)
    np.testing.assert_allclose(results["time"], np.arange(6) / env.sim_rate)


def test_thinned_recorder_is_bounded_and_evenly_spaced():
    recorder = MemoryRecorder(1, max_points=100)
    rows = np.arange(2570, dtype=float)
    for start in range(0, len(rows), 256):
        chunk = rows[start : start + 256]
        recorder.write(chunk, chunk[:, None])
    time, values = recorder.arrays()
    assert len(recorder) <= 100 and recorder.stride == 32
    assert np.array_equal(time[:-1], np.arange(0, 2570, 32)) and time[-1] == 2569.0  # the last row is kept
    assert np.array_equal(values[:, 0], time)


def test_progress_bar_on_a_terminal_and_quiet(loop_ssd, tmp_path, monkeypatch):
    from rotorfmu.cli import main, simulate

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    monkeypatch.setattr(simulate, "PROGRESS_DELAY", 0.0)
    monkeypatch.setattr(simulate, "PROGRESS_INTERVAL", 0.0)
    for quiet in (False, True):
        terminal = Terminal()
        monkeypatch.setattr("sys.stderr", terminal)
        args = ["simulate", str(loop_ssd), "--stop-time", "100", "--out", str(tmp_path / "r.csv")]
        assert main(args + (["--quiet"] if quiet else [])) == 0
        shown = terminal.getvalue()
        if quiet:
            assert shown == ""
        else:
            assert "system.ssd:  26%|" in shown and "| t = 25.5 of 100 s" in shown, shown  # after 256 rows
            assert shown.endswith("\r"), shown  # and the bar is cleared for the summary line
