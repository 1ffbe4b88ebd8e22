"""The RotorPy-compatible front end: Python objects that describe a flight, turned into
an SSP system and run on rotorfmu's master.

Modules
-------
arguments   coercion of user arguments (vectors, numbers, names) with errors that name them
vehicle     ``Multirotor``: the vehicle, its motors and its control abstraction
controller  ``SE3Control``: RotorPy 3.0.0's geometric controller
exits       ``ExitStatus`` and the per-point exit checks (RotorPy's, plus NaN)
system      the system builder: layout -> SSD, parameter values, cached loaded systems
convert     master results -> RotorPy's results dict
plots       RotorPy-like figures saved to files

The user-facing names live in :mod:`rotorfmu.environment`, :mod:`rotorfmu.trajectories`,
:mod:`rotorfmu.wind`, :mod:`rotorfmu.sensors`, :mod:`rotorfmu.world`,
:mod:`rotorfmu.estimators` and :mod:`rotorfmu.results`.
"""
