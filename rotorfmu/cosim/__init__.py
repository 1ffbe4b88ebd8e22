"""SSP systems and rotorfmu's co-simulation master.

- :mod:`.ssd`, :mod:`.ssv`: SSP 1.0 system structures and parameter sets as plain classes;
- :mod:`.schema`: validation against the SSP 1.0 XSDs bundled with fmpy;
- :mod:`.archive`: ``.ssp`` archives, and the content-addressed extraction cache;
- :mod:`.system`: loading and checking a system before it runs;
- :mod:`.master`: the fixed-step Gauss-Seidel / Jacobi master;
- :mod:`.state`, :mod:`.results`, :mod:`.plots`: system snapshots, recorded series, figures.
"""

from .master import ALGORITHMS, Master, simulate
from .results import Results
from .state import SystemState
from .system import System, load_system

__all__ = ["ALGORITHMS", "Master", "Results", "System", "SystemState", "load_system", "simulate"]
