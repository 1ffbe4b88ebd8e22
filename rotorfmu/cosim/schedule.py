"""The master's schedule: every call of a communication step, compiled once per system.

A step from t_k to t_k+1 is a :class:`Phase`: the inputs set (Jacobi), the doSteps,
then at t_k+1 the outputs read, the Gauss-Seidel visits or the Jacobi transfers. With
every component at the base step there is one phase; with multi-rate components
(OSP ``StepSizeHint``) the pattern repeats every ``period`` = lcm of the decimations
points, so phase ``k % period`` holds exactly the calls due at k: the loop itself never
tests who is due. The records are named tuples, put in the order they run by
:func:`.sweep.program`.
"""

import math
from typing import NamedTuple


class Call(NamedTuple):
    """One batched get or set: ``function(c, vr, n, values)`` returns an FMI status."""

    function: object
    c: object
    vr: object
    n: int
    values: object
    name: str
    instance: object


class Transfer(NamedTuple):
    """Connected values moved: ``dst[dst_index] = src[src_index]`` (``* factor + offset`` if given)."""

    dst: object
    dst_index: object
    src: object
    src_index: object
    factor: object
    offset: object


class Step(NamedTuple):
    """One ``do_step(c, t + offset, h, fmi2True)``."""

    do_step: object
    c: object
    offset: float
    h: float
    instance: object


class Visit(NamedTuple):
    """Gauss-Seidel's visit of one component: its inputs moved in and set, then its outputs read."""

    transfers: tuple
    pushes: tuple
    reads: tuple


class Phase(NamedTuple):
    """From t_k to t_k+1, for k = this phase modulo the period.

    ``pushes`` (Jacobi) set the inputs at t_k, ``steps`` advance; at t_k+1 ``reads``
    are read first, then ``visits`` (Gauss-Seidel) or, after recording, ``transfers``
    (Jacobi).
    """

    pushes: tuple
    steps: tuple
    reads: tuple
    visits: tuple
    transfers: tuple


class Schedule(NamedTuple):
    """``phases[k % period]`` for each step; ``start`` the calls at t0 (every component is due)."""

    period: int
    phases: list
    start: Phase


def _call(batch, instance):
    function = instance.f[batch.name]
    return Call(
        function,
        instance.c,
        instance.vr_argument(batch.vr),
        batch.n,
        instance.values_argument(batch.values),
        batch.name,
        instance,
    )


def _transfers(runtime, point):
    return tuple(t.transfer for t in runtime.transfers if point % t.every == 0)


def compile_schedule(runtimes, ordered, h, jacobi):
    """The :class:`Schedule` of instantiated components.

    Parameters
    ----------
    runtimes : list
        The master's components in system order (``instance``, ``decimation``,
        ``substeps``, batches ``inputs``, ``reads_a``, ``reads_b``, ``transfers``).
    ordered : list
        The same in Gauss-Seidel visiting order.
    h : float
        The base step.
    jacobi : bool
        Compile Jacobi's phases (else Gauss-Seidel's).
    """
    period = math.lcm(*(rt.decimation for rt in runtimes)) if runtimes else 1

    def due(point):
        return [rt for rt in runtimes if point % rt.decimation == 0]

    def arrival(point):
        now = due(point)
        reads = tuple(_call(b, rt.instance) for rt in now for b in rt.reads_a)
        if jacobi:
            return reads, (), tuple(t for rt in runtimes for t in _transfers(rt, point))
        visits = tuple(
            Visit(
                _transfers(rt, point),
                tuple(_call(b, rt.instance) for b in rt.inputs),
                tuple(_call(b, rt.instance) for b in rt.reads_b),
            )
            for rt in ordered
            if point % rt.decimation == 0
        )
        return reads, visits, ()

    def departure(point):
        steps = []
        for rt in due(point):
            c, do_step = rt.instance.c, rt.instance.f["fmi2DoStep"]
            if rt.substeps == 1:
                steps.append(Step(do_step, c, 0.0, h * rt.decimation, rt.instance))
            else:
                sub = h / rt.substeps
                steps.extend(Step(do_step, c, j * sub, sub, rt.instance) for j in range(rt.substeps))
        pushes = tuple(_call(b, rt.instance) for rt in due(point) for b in rt.inputs) if jacobi else ()
        return pushes, tuple(steps)

    phases = [Phase(*departure(q), *arrival((q + 1) % period)) for q in range(period)]
    everyone = tuple(_call(b, rt.instance) for rt in runtimes for b in rt.inputs) if jacobi else ()
    start = Phase(everyone, (), *arrival(0))
    return Schedule(period, phases, start)
