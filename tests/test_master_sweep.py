"""The per-step sweep in C (rotorfmu.cosim.sweep) against the master's Python loop: same numbers, same errors."""

from pathlib import Path

import numpy as np
import pytest

from rotorfmu.cosim import Master, load_system
from rotorfmu.cosim.inprocess import InProcessComponent
from rotorfmu.cosim.ssd import Connection
from rotorfmu.cosim.sweep import sweep_function
from rotorfmu.errors import SimulationError, UserError
from rotorfmu.provision import resolve_native
from support import systems

NATIVE = Path(__file__).resolve().parents[1] / "ssp" / "quadrotor_native.ssd"
pytestmark = pytest.mark.skipif(sweep_function() is None, reason="no C compiler for the sweep")


def _run(path, sweep, **options):
    with Master(path, sweep=sweep, **options) as m:
        m.initialize()
        assert (m._swept is not None) == (sweep == "c")
        return m.run()


def _structures():
    """The loop plain, with unit conversions on both links, with a component at h/4 and one at 2h."""
    plain = systems.loop_structure(values={"tau": 0.2, "k": 0.5, "y0": 1.0, "noise_std": 0.05})
    scaled = systems.loop_structure()
    scaled.connections[:] = [
        Connection("lag", "ydot", "int", "a", factor=1.5, offset=-0.25),
        Connection("int", "p", "lag", "u", factor=0.75, offset=0.1),
    ]
    fast, slow = systems.loop_structure(), systems.loop_structure()
    fast.component("int").step_size = 0.1 / 4
    slow.component("int").step_size = 2 * 0.1
    return {"plain": plain, "scaled": scaled, "substeps": fast, "decimation": slow}


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
@pytest.mark.parametrize("case", ["plain", "scaled", "substeps", "decimation"])
def test_c_sweep_equals_the_python_loop_on_the_toys(tmp_path, case, algorithm):
    path = systems.write(_structures()[case], tmp_path)
    python = _run(path, "python", algorithm=algorithm, seed=4)
    c = _run(path, "c", algorithm=algorithm, seed=4)
    np.testing.assert_array_equal(c.values, python.values)
    if case == "scaled":  # the conversions are applied (else the loop would equal the plain one's)
        unscaled = systems.write(systems.loop_structure(), tmp_path, name="unscaled.ssd")
        assert not np.array_equal(c.values, _run(unscaled, "c", algorithm=algorithm).values)


def test_c_sweep_equals_the_python_loop_on_the_native_circle():
    python = _run(NATIVE, "python", resolve_fmu=resolve_native, stop_time=2.0)
    c = _run(NATIVE, "c", resolve_fmu=resolve_native, stop_time=2.0)
    assert len(c) == 201
    np.testing.assert_array_equal(c.values, python.values)


@pytest.mark.parametrize("status, log", [(3, "lag diverged at t=0.5"), (4, "lag blew up at t=0.5")])
def test_a_failure_in_the_c_sweep_is_reported_as_in_python(tmp_path, status, log):
    values = {"tau": 0.2, "k": 0.5, "y0": 1.0, "fail_at": 0.55, "fail_status": status}
    path = systems.write(systems.loop_structure(values=values), tmp_path)
    errors = []
    for sweep in ("python", "c"):
        with pytest.raises(SimulationError) as caught:
            _run(path, sweep)
        errors.append(caught.value)
    assert str(errors[1]) == str(errors[0])
    assert "fmi2DoStep" in str(errors[1]) and log in str(errors[1]) and "t = 0.5 s" in str(errors[1])
    np.testing.assert_array_equal(errors[1].results.values, errors[0].results.values)


def test_sweep_c_refuses_an_in_process_component(tmp_path):
    path = systems.write(systems.loop_structure(), tmp_path)
    description = load_system(path).component("int").model_description
    with Master(path, sweep="c", components={"int": InProcessComponent(description)}) as m:
        with pytest.raises(UserError, match=r"sweep='c'.*not an FMU"):
            m.initialize()
    with Master(path, components={"int": InProcessComponent(description)}) as m:
        m.initialize()
        assert m._swept is None  # auto: the Python loop


def test_an_unknown_sweep_is_refused(tmp_path):
    with pytest.raises(UserError, match=r"sweep = 'fortran': choose one of auto, c, python"):
        Master(systems.write(systems.loop_structure(), tmp_path), sweep="fortran")
