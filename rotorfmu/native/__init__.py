"""Native FMUs: C generated from :mod:`rotorfmu.models` by casadi, over one hand-written C runtime.

The pythonfmu FMUs of ``fmus/`` need Python on the machine that runs them; their native
twins need nothing but libc and libm. Each native FMU has the variable table of its
twin (same names, value references, units, start values, parameter checks and
semantics), so a system runs on either. Layout, as the Modelica Association's
Reference FMUs: one model file per FMU over a shared framework.

- :mod:`.twins` reads the twins' tables from ``fmus/*_fmu.py``;
- :mod:`.models` builds each FMU's casadi Functions from the equations;
- :mod:`.symbolic` turns a table into symbols and Functions into C;
- :mod:`.cgen` writes the C variable table, :mod:`.description` the model description;
- ``c/`` holds the runtime (``rf_fmi2.c``: the FMI 2.0 interface, ``rf_runtime.c``:
  checks and the noise generator, ``rf_vehicle.c``: the vehicle checks) and one model
  file per FMU;
- :mod:`.build` puts it together (``rotorfmu build --native``); :mod:`rotorfmu.provision`
  runs a system on native FMUs.

Noise: xoshiro256** (Blackman and Vigna, 2018) seeded through splitmix64 from the
FMU's ``seed`` and its stream name, Gaussian draws by Marsaglia's polar method; its
state is part of the FMU state. See ``rotorfmu/native/README.md``.
"""

from .build import MODELS, build_all_native, build_native_fmu, default_out_dir, fmu_path

__all__ = ["MODELS", "build_all_native", "build_native_fmu", "default_out_dir", "fmu_path"]
