"""Interop: the packed quadrotor runs unchanged in libcosim (an engine we did not write),
and rotorfmu's Jacobi master reproduces libcosim's results.
"""

from pathlib import Path

import numpy as np
import pytest

libcosim = pytest.importorskip("libcosimpy.CosimExecution")
from libcosimpy.CosimEnums import CosimVariableType  # noqa: E402
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402

from rotorfmu.cosim import Master, archive  # noqa: E402
from rotorfmu.cosim.provision import build_on_demand  # noqa: E402
from rotorfmu.cosim.ssd import read_ssd  # noqa: E402
from support import systems  # noqa: E402

QUADROTOR = Path(__file__).resolve().parents[1] / "ssp" / "quadrotor.ssd"


def real_samples(observer, index, ref, count):
    """(step numbers, times in s, values) of a time series, as many as libcosim has.

    libcosimpy 0.0.6's own reader trims its result by counting zero step numbers,
    which drops a sample whenever step 0 is included; this calls the C function and
    trusts the count it returns.
    """
    from ctypes import POINTER, c_double, c_int, c_int64, c_size_t, c_uint32

    from libcosimpy._internal import libcosimc, wrap_function

    get = wrap_function(lib=libcosimc(), funcname="cosim_observer_slave_get_real_samples",
                        argtypes=[POINTER(CosimObserver), c_int, c_uint32, c_int64, c_size_t, c_double * count,
                                  c_int64 * count, c_int64 * count], restype=c_int64)
    values, steps, times = (c_double * count)(), (c_int64 * count)(), (c_int64 * count)()
    n = get(observer._CosimObserver__ptr, index, ref, 0, count, values, steps, times)
    assert n >= 0
    return np.array(steps[:n]), np.array(times[:n]) * 1e-9, np.array(values[:n])


def run_libcosim(ssp, observed, steps):
    """Run ``ssp`` in libcosim for ``steps`` base steps; ``{"component.name": (step numbers, times, values)}``."""
    log_output_level(CosimLogLevel.ERROR)
    execution = libcosim.CosimExecution.from_ssp_file(str(ssp))
    observer = CosimObserver.create_time_series()
    execution.add_observer(observer)
    refs = {}
    for component, names in observed.items():
        index = execution.slave_index_from_instance_name(component)
        by_name = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
        for name in names:
            refs[f"{component}.{name}"] = (index, by_name[name])
            observer.start_time_series(index, by_name[name], CosimVariableType.REAL)
    assert execution.step(steps)
    return {key: real_samples(observer, index, ref, steps + 1) for key, (index, ref) in refs.items()}


SYSTEMS = [QUADROTOR, QUADROTOR.with_name("quadrotor_plant.ssd")]


@pytest.mark.parametrize("ssd", SYSTEMS, ids=lambda p: p.stem)
def test_quadrotor_in_libcosim_matches_jacobi(ssd, tmp_path):
    """The default system (and the open-loop plant), packed, runs unchanged in libcosim; vehicle position within 1e-6 m."""
    structure = read_ssd(ssd)
    fmus = {c.name: build_on_demand(structure.resolve(c.source)) for c in structure.components}
    ssp = archive.pack(structure, tmp_path / f"{ssd.stem}.ssp", fmus)
    names = [f"vehicle.x[{i}]" for i in (1, 2, 3)]
    theirs = run_libcosim(ssp, {"vehicle": [n.split(".")[1] for n in names]}, steps=200)
    with Master(ssp, algorithm="jacobi", record=names, instance_prefix="rotorfmu_") as master:
        ours = master.run(2.0)
    for n in names:
        steps, times, _ = theirs[n]
        assert list(steps) == list(range(201))
        np.testing.assert_allclose(times, ours.time, atol=1e-12)
    difference = max(np.max(np.abs(theirs[n][2] - ours[n])) for n in names)
    assert difference < 1e-6
    moved = np.max(np.abs(np.column_stack([ours[n] - ours[n][0] for n in names])))
    assert moved > 0.1  # the vehicle really moved


@pytest.mark.parametrize("int_step", [None, 0.2], ids=["single-rate", "int-every-2-steps"])
def test_feedthrough_loop_matches_libcosim_exactly(tmp_path, int_step):
    """A loop through a feedthrough output: the delay and the initialisation must match libcosim's."""
    structure = systems.loop_structure()
    structure.component("int").step_size = int_step
    structure.base_dir = tmp_path
    ssp = archive.pack(structure, tmp_path / "loop.ssp")
    theirs = run_libcosim(ssp, {"lag": ["y", "ydot"], "int": ["p"]}, steps=10)
    with Master(ssp, algorithm="jacobi", instance_prefix="rotorfmu_") as master:
        ours = master.run()
    for name in ("lag.y", "lag.ydot", "int.p"):
        steps, _, values = theirs[name]
        every = 2 if int_step and name.startswith("int") else 1
        assert list(steps) == list(range(0, 11, every))  # a slow component is observed when it steps
        np.testing.assert_allclose(ours[name][steps], values, rtol=0, atol=1e-12, err_msg=name)
