"""``rotorpy.simulate``: the exit statuses and the helpers RotorPy scripts import from it.

The simulation itself is :meth:`rotorfmu.Environment.run` (the master runs the FMUs);
scripts that step vehicles themselves use :meth:`rotorfmu.vehicles.multirotor.Multirotor.step`
and :func:`merge_dicts`.
"""

import numpy as np

from .frontend.exits import ExitStatus


def merge_dicts(dicts_in):
    """A list of N dicts with the same keys as one dict of arrays with a new leading axis of N.

    Parameters
    ----------
    dicts_in : list of dict
        E.g. the states a loop collected.

    Returns
    -------
    dict
        ``{key: np.array([d[key] for d in dicts_in])}``.
    """
    if not dicts_in:
        return {}
    return {key: np.array([d[key] for d in dicts_in]) for key in dicts_in[0]}


def time_exit(time, t_final):
    """``ExitStatus.TIMEOUT`` once ``time >= t_final``, else None."""
    return ExitStatus.TIMEOUT if time >= t_final else None


__all__ = ["ExitStatus", "merge_dicts", "time_exit"]
