"""Sample-and-hold timing for sensor FMUs that sample at their own rate.

Samples are due at t0 + j / f_s, j = 0, 1, ... A communication point t takes a new
sample when at least one sample time fell in (previous point, t]; the sensor's
outputs then follow its inputs at t (plus the noise drawn for that sample) and hold
until the next point that takes a sample. With f_s equal to the communication rate
every point takes one. Sample times are counted in integers, never accumulated.
"""

import math

# Relative slack in j = (t - t0) f_s, so that 0.03 * 100 = 2.9999999999999996 counts as 3.
_SLACK = 1e-7


class SampleClock:
    """Counts the samples due by each communication point.

    A sensor FMU calls :meth:`start` at initialisation (sample 0 is taken) and
    :meth:`due` at the end of each doStep; ``live`` says whether the latest point took
    a sample (then the outputs follow the inputs, else they hold). :meth:`state` and
    :meth:`restore` carry the clock in the FMU state.

    Parameters
    ----------
    start_time : float
        t0, the time of sample 0, s.
    rate : float
        f_s, samples per second (> 0).
    """

    def __init__(self, start_time, rate):
        self.start_time = float(start_time)
        self.rate = float(rate)
        self.taken = 0
        self.live = False

    def advance(self, t):
        """The number of samples that fell due in (previous point, t]; records them as taken."""
        due = math.floor((t - self.start_time) * self.rate + _SLACK)
        new = max(0, due - self.taken)
        self.taken += new
        return new

    def start(self):
        """Take sample 0, at t0."""
        self.advance(self.start_time)
        self.live = True

    def due(self, t):
        """:meth:`advance` to the communication point t, setting ``live``; the number of new samples."""
        new = self.advance(t)
        self.live = new > 0
        return new

    def state(self):
        """The clock, JSON-safe."""
        return {"taken": self.taken, "start_time": self.start_time, "live": self.live}

    def restore(self, data):
        """Restore what :meth:`state` returned."""
        self.taken, self.start_time, self.live = data["taken"], data["start_time"], data["live"]
