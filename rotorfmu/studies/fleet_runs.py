"""Many :class:`~rotorfmu.Environment` runs of one structure as one fleet: one C call per step for all.

:func:`run_environments` gives, for each environment, what ``env.run(t_final, seed=seed,
terminate=False)`` gives, or None where that run must be made alone. The environments'
systems (one per structure: layout, FMUs, rate) are each one
:class:`~rotorfmu.cosim.fleet.Fleet` of the native FMUs (:func:`rotorfmu.batch.simulate.make_fleet`),
each member with its own parameters and seeds, stepped together; the rows are the one-by-one
runs' (the fleet runs each member's step as its master runs it, `tests/test_montecarlo_batch.py`).

Batched are the runs that can only end at ``t_final``: ``fmus="native"``, no world, no
user-written component, no RotorPy-style estimator. A member that breaks a safety limit
(|v_i| > 20 m/s, |w_i| > 100 rad/s), records a non-finite value or whose FMU fails leaves
the fleet and is None: its run alone says why, in its own words.
"""

import numpy as np

from ..frontend.exits import OVER_SPEED_LIMIT, OVER_SPIN_LIMIT, ExitStatus


def batchable(env):
    """Whether ``env``'s run can be a fleet member (see the module docstring)."""
    return (
        getattr(env, "fmus", "pythonfmu") == "native"
        and env.world is None
        and not env.user_components()
        and not getattr(env.estimator, "online", False)
        and not hasattr(env.estimator, "replay")
        and not env._extra_sensors()
    )


class _Group:
    """The environments of one system: its layout, system, recorded names and members' parameters."""

    def __init__(self, env, values, t_final):
        from ..environment import rotorpy_times
        from ..systems.quadrotor import cached_system, column_index, recorded

        self.layout = env.layout(False)
        self.sim_rate = env.sim_rate
        self.times = rotorpy_times(t_final, env.sim_rate)
        self.steps = len(self.times) - 1
        self.fmus = env._native_fmus(self.layout, values) or {}
        self.system = cached_system(self.layout, env.sim_rate, self.steps / env.sim_rate, fmus=self.fmus)
        self.names = [name for _, group in recorded(self.layout) for name in group]
        index = column_index(self.layout)
        self.checked = np.concatenate(
            [np.arange(len(self.names))[index[("state", key)]] for key in ("v", "w")]
        )  # the safety limits' columns, v then w
        self.limits = np.repeat([OVER_SPEED_LIMIT, OVER_SPIN_LIMIT], 3)
        self.members, self.parameters = [], []

    def key(self):
        return self.layout, self.sim_rate, self.steps, tuple(sorted((c, str(p)) for c, p in self.fmus.items()))

    def add(self, position, values):
        self.members.append(position)
        self.parameters.append({f"{c}.{name}": v for c, group in values.items() for name, v in group.items()})

    def run(self, environments, out):
        """Fly the members; their results dicts into ``out`` (None for a member that must run alone)."""
        from ..batch.simulate import make_fleet
        from ..systems.results import rotorpy_results

        fleet = make_fleet(self.system, self.parameters, [], self.names, label="run")
        n = len(self.members)
        history = np.empty((self.steps + 1, n, len(self.names)))
        alive = np.ones(n, dtype=bool)
        try:
            active = np.arange(n)
            for k in range(self.steps + 1):
                if k:
                    failures = []
                    fleet.step(active, failures)
                    for error in failures:
                        alive[error.index] = False
                history[k] = fleet.outputs
                rows = history[k]
                alive &= np.isfinite(rows).all(axis=1)
                alive &= (np.abs(rows[:, self.checked]) <= self.limits).all(axis=1)
                active = np.flatnonzero(alive)
                if not len(active):
                    break
        finally:
            fleet.close()
        for i, position in enumerate(self.members):
            if not alive[i]:
                out[position] = None
                continue
            env = environments[position]
            estimate = env.estimator.state_estimate(len(history))
            results = rotorpy_results(history[:, i], self.layout, self.sim_rate, ExitStatus.TIMEOUT, estimate)
            results["time"] = self.times.copy()
            env.result = results
            out[position] = results


def run_environments(environments, t_final, seeds):
    """``[env.run(t_final, seed=s, terminate=False) for env, s in ...]``, the batchable ones as fleets.

    Parameters
    ----------
    environments : list of Environment
    t_final : float
        s, for every run (RotorPy's time grid, as :meth:`Environment.run`'s default).
    seeds : list of int
        Each run's seed (:meth:`Environment.parameter_values`).

    Returns
    -------
    list of dict or None
        Each run's results dict (exit TIMEOUT), or None for a run to make alone: not
        batchable, or it ended before ``t_final`` or failed in the fleet.
    """
    out = [None] * len(environments)
    groups = {}
    for position, (env, seed) in enumerate(zip(environments, seeds)):
        env._check()
        if not batchable(env):
            continue
        values = env.parameter_values(seed)
        group = _Group(env, values, t_final)
        group = groups.setdefault(group.key(), group)
        group.add(position, values)
    for group in groups.values():
        group.run(environments, out)
    return out
