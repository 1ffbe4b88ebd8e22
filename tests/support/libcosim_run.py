"""Run an .ssp in libcosim in a process of its own and print its time series as JSON.

libcosim steps its FMUs on worker threads of its own; keeping it out of the test
process keeps those threads and its teardown away from everything else the suite
loads. Usage: ``python -m support.libcosim_run SSP STEPS COMPONENT.VARIABLE ...``.
"""

import json
import sys
from ctypes import POINTER, c_double, c_int, c_int64, c_size_t, c_uint32

from libcosimpy._internal import libcosimc, wrap_function
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver


def real_samples(observer, index, ref, count):
    """(step numbers, times in s, values) of a time series, as many as libcosim has.

    libcosimpy 0.0.6's own reader trims its result by counting zero step numbers,
    which drops a sample whenever step 0 is included; this calls the C function and
    trusts the count it returns.
    """
    get = wrap_function(
        lib=libcosimc(),
        funcname="cosim_observer_slave_get_real_samples",
        argtypes=[
            POINTER(CosimObserver),
            c_int,
            c_uint32,
            c_int64,
            c_size_t,
            c_double * count,
            c_int64 * count,
            c_int64 * count,
        ],
        restype=c_int64,
    )
    values, steps, times = (c_double * count)(), (c_int64 * count)(), (c_int64 * count)()
    n = get(observer._CosimObserver__ptr, index, ref, 0, count, values, steps, times)
    if n < 0:
        raise RuntimeError(f"libcosim returned {n} samples")
    return list(steps[:n]), [t * 1e-9 for t in times[:n]], list(values[:n])


def run(ssp, steps, keys):
    """``{"component.variable": (step numbers, times, values)}`` after ``steps`` base steps."""
    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_ssp_file(str(ssp))
    observer = CosimObserver.create_time_series()
    execution.add_observer(observer)
    refs = {}
    for key in keys:
        component, name = key.split(".", 1)
        index = execution.slave_index_from_instance_name(component)
        by_name = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
        refs[key] = (index, by_name[name])
        observer.start_time_series(index, by_name[name], CosimVariableType.REAL)
    if not execution.step(steps):
        raise RuntimeError("libcosim's step failed")
    return {key: real_samples(observer, index, ref, steps + 1) for key, (index, ref) in refs.items()}


if __name__ == "__main__":
    print(json.dumps(run(sys.argv[1], int(sys.argv[2]), sys.argv[3:])))
