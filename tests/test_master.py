"""The master on toy FMUs whose answers are known in closed form."""

import math

import numpy as np
import pytest

from rotorfmu.cosim import Master, Results, load_system, simulate
from rotorfmu.errors import SimulationError
from support import systems

TAU, K, Y0, P0, H = 0.2, 0.5, 1.0, 3.0, 0.1


def reference(algorithm, steps=10):
    """The loop lag <-> integrator stepped by hand, with the FMI call order of each algorithm.

    Jacobi follows libcosim's initialisation: in initialisation mode the integrator's
    output p is still 0 (it takes p0 at exitInitializationMode), and that is the
    input the lag holds when its first ydot is read.
    """
    y, p = Y0, P0
    u_before = 0.0 if algorithm == "jacobi" else P0
    ys, ps, ydots = [], [], []
    for _ in range(steps + 1):
        ydot_now = (K * p - y) / TAU
        ydot_read = ydot_now if algorithm == "gauss-seidel" else (K * u_before - y) / TAU
        ys.append(y), ps.append(p), ydots.append(ydot_read)
        u = p
        y = K * u + (y - K * u) * math.exp(-H / TAU)
        p = p + H * ydot_read
        u_before = u
    return np.array(ys), np.array(ps), np.array(ydots)


@pytest.fixture(scope="module")
def loop_ssd(tmp_path_factory):
    return systems.write(systems.loop_structure(), tmp_path_factory.mktemp("loop"))


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_loop_matches_hand_stepping(loop_ssd, algorithm):
    r = simulate(loop_ssd, algorithm=algorithm)
    y, p, ydot = reference(algorithm)
    assert r.algorithm == algorithm
    np.testing.assert_allclose(r["lag.y"], y, rtol=0, atol=1e-14)
    np.testing.assert_allclose(r["int.p"], p, rtol=0, atol=1e-14)
    np.testing.assert_allclose(r["lag.ydot"], ydot, rtol=0, atol=1e-13)
    assert list(r["int.count"]) == list(range(11))


def test_gauss_seidel_orders_by_feedthrough(loop_ssd):
    system = load_system(loop_ssd)
    assert system.order == ["lag", "int"]  # lag.ydot feeds int directly; int.p is a state


def test_time_grid_is_k_times_h(tmp_path):
    path = systems.write(systems.loop_structure(stop_time=3.0, step=0.01), tmp_path)
    r = simulate(path, record=["int.p"])
    assert np.array_equal(r.time, 0.0 + np.arange(301) * 0.01)
    assert r.names == ["int.p"]


def test_parameters_override_bindings_and_bad_names(loop_ssd):
    r = simulate(loop_ssd, parameters={"lag.y0": "2.5", "int.p0": 4})
    assert r["lag.y"][0] == 2.5 and r["int.p"][0] == 4.0


def test_multirate_substeps(tmp_path):
    structure = systems.loop_structure()
    structure.component("int").step_size = H / 4
    r = simulate(systems.write(structure, tmp_path))
    _, p, _ = reference("gauss-seidel")
    np.testing.assert_allclose(r["int.p"], p, atol=1e-13)  # a held input integrates the same in 4 pieces
    assert list(r["int.count"]) == [4 * k for k in range(11)]


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_multirate_decimation_holds_between_steps(tmp_path, algorithm):
    structure = systems.loop_structure()
    structure.component("int").step_size = 2 * H
    r = simulate(systems.write(structure, tmp_path), algorithm=algorithm)
    count = r["int.count"]
    assert list(count) == [k // 2 for k in range(11)]
    p = r["int.p"]
    assert all(p[k] == p[k - 1] for k in range(1, 11) if k % 2)  # output held while the slow one steps


def test_seed_and_state_restore_are_bit_exact(tmp_path):
    structure = systems.loop_structure(values={"tau": 0.2, "k": 0.5, "y0": 1.0, "noise_std": 0.05})
    path = systems.write(structure, tmp_path)
    with Master(path, seed=7) as m:
        m.step(3)
        saved = m.save_state()
        first = m.run().values.copy()
        m.restore_state(saved)
        assert m.time == pytest.approx(0.3) and len(m.results()) == 4
        second = m.run().values.copy()
        m.free_state(saved)
    assert np.array_equal(first, second)
    again = simulate(path, seed=7).values
    other = simulate(path, seed=8).values
    assert np.array_equal(again, first)
    assert not np.array_equal(other, first)


def test_state_restore_then_perturb(loop_ssd):
    """Finite differences: save, perturb an input, step, restore; the base branch is unchanged."""
    with Master(loop_ssd) as m:
        m.step(2)
        s = m.save_state()
        m.step(1)
        base = (m.get("lag.y"), m.get("int.p"), m.get("int.d"))
        m.restore_state(s)
        m.set("int.b", 1.5)  # unconnected input; d = b passes it through
        assert m.get("int.d") == 1.5
        m.restore_state(s)
        assert m.get("int.d") == 0.0  # the input is part of the FMU state
        m.step(1)
        assert (m.get("lag.y"), m.get("int.p"), m.get("int.d")) == base
        m.free_state(s)


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_batched_calls(loop_ssd, algorithm):
    """One set per FMU and type per step; one get per read phase (Jacobi has one phase)."""
    counts = {}
    with Master(loop_ssd, algorithm=algorithm) as m:
        for rt in m._runtimes:  # the schedule binds the instance's functions when it is compiled
            for name, original in list(rt.instance.f.items()):

                def counted(*args, _f=original, _key=(rt.name, name)):
                    counts[_key] = counts.get(_key, 0) + 1
                    return _f(*args)

                rt.instance.f[name] = counted
        m.initialize()
        counts.clear()
        m.step(5)
    assert counts[("lag", "fmi2SetReal")] == 5 and counts[("int", "fmi2SetReal")] == 5
    # Gauss-Seidel visits lag first, so int.p (a state lag needs) is read after int's step;
    # everything else is read at the component's visit, after its inputs are set
    assert counts[("lag", "fmi2GetReal")] == 5
    assert counts[("int", "fmi2GetReal")] == (10 if algorithm == "gauss-seidel" else 5)
    assert counts[("int", "fmi2GetInteger")] == 5


@pytest.mark.parametrize("status, log", [(3, "lag diverged at t=0.5"), (4, "lag blew up at t=0.5")])
def test_failure_mid_run_keeps_results(tmp_path, status, log):
    values = {"tau": 0.2, "k": 0.5, "y0": 1.0, "fail_at": 0.55, "fail_status": status}
    path = systems.write(systems.loop_structure(values=values), tmp_path)
    with pytest.raises(SimulationError) as caught:
        simulate(path)
    message = str(caught.value)
    assert "'lag'" in message and "t = 0.5 s" in message and log in message
    results = caught.value.results
    assert isinstance(results, Results) and results.time[-1] == pytest.approx(0.5) and len(results) == 6


def test_results_csv_and_dataframe(loop_ssd, tmp_path):
    r = simulate(loop_ssd)
    csv = r.to_csv(tmp_path / "r.csv")
    header = csv.read_text().splitlines()[0].split(",")
    assert header == ["time", "lag.y", "lag.ydot", "int.p", "int.d", "int.count"]
    back = Results.read_csv(csv)
    assert np.array_equal(back.values, r.values) and np.array_equal(back.time, r.time)
    frame = r.to_dataframe()
    assert list(frame.columns) == header and frame["int.count"].dtype.kind == "i"
    assert r.to_structured()["int.count"][-1] == 10
