"""rotorfmu: RotorPy's multirotor models as FMI 2.0 Co-Simulation FMUs.

The equations live in :mod:`rotorfmu.models`, the parameter sets in
:mod:`rotorfmu.vehicles`, the FMU sources in the repository's ``fmus/`` folder.
"""

__version__ = "0.1.0"
