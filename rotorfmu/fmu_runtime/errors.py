"""The exception that parameter checks raise, from wherever the equations live.

In the repository the equations are :mod:`rotorfmu.models`; inside an FMU the same
files are the top-level package ``rotorfmu_models``. The runtime catches the class of
the copy its FMU script uses.
"""

if __package__ and __package__.startswith("rotorfmu."):
    from ..models.checks import ParameterError
else:
    from rotorfmu_models.checks import ParameterError

__all__ = ["ParameterError"]
