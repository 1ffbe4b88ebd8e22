"""A snapshot of a whole co-simulation: every FMU's state plus the master's own.

The FMU states are opaque pointers owned by their FMU instances (fmi2GetFMUstate),
so a :class:`SystemState` is only valid for the master that made it, and must be
released with :meth:`Master.free_state` (the master frees any left at close).
"""

from dataclasses import dataclass, field


@dataclass
class SystemState:
    """Everything needed to resume a run at communication point ``step``.

    Attributes
    ----------
    step : int
        The index k of the communication point t_k = t0 + k h.
    fmu_states : dict
        ``{component name: fmi2FMUstate pointer}``.
    buffers : list of numpy.ndarray
        Copies of the master's value buffers (last outputs read, inputs held).
    rows : int
        How many result rows were recorded when the state was taken.
    """

    step: int
    fmu_states: dict = field(default_factory=dict)
    buffers: list = field(default_factory=list)
    rows: int = 0
    freed: bool = False
