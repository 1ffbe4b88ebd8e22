"""``rotorpy.simulate``: the exit statuses and the helpers RotorPy scripts import from it.

The simulation itself is :meth:`rotorfmu.Environment.run` (the master runs the FMUs), and
:func:`simulate_batch` (:mod:`rotorfmu.batch`) flies a batch, each vehicle on its own FMUs;
scripts that step vehicles themselves use :meth:`rotorfmu.vehicles.multirotor.Multirotor.step`
and :func:`merge_dicts`.
"""

import numpy as np

from .batch.simulate import simulate_batch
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


def merge_dicts_batch(dicts_in):
    """RotorPy's ``merge_dicts_batch``: N dicts of (B, ...) arrays or tensors as one dict of (N, B, ...) arrays."""
    from .batch.arrays import to_numpy

    if not dicts_in:
        return {}
    return {key: np.array([to_numpy(d[key]) for d in dicts_in]) for key in dicts_in[0]}


def time_exit_batch(times, t_finals):
    """RotorPy's ``time_exit_batch``: True per vehicle once its time reaches its ``t_final``."""
    return np.where(np.asarray(times) >= np.asarray(t_finals), True, False)


__all__ = ["ExitStatus", "merge_dicts", "time_exit", "simulate_batch", "merge_dicts_batch", "time_exit_batch"]
