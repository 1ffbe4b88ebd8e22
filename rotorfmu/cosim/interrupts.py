"""Stopping a run cleanly on SIGINT (Ctrl-C) or SIGTERM.

Most of rotorfmu's FMUs run Python inside the master's process: a KeyboardInterrupt
raised in the middle of one of their calls would kill that FMU (pythonfmu reports
fmi2Fatal) and blame it for the user's Ctrl-C. While the master steps, these signals
only set a flag; the master looks at it after each communication point and stops
there with :class:`Interrupted`, every point computed so far kept.
"""

import signal
import threading

try:  # the C functions themselves: signal.signal wraps them in enum conversions costing ~10 us a call
    from _signal import getsignal as _getsignal
    from _signal import signal as _setsignal
except ImportError:  # pragma: no cover - other Python implementations
    _getsignal, _setsignal = signal.getsignal, signal.signal

SIGNALS = (int(signal.SIGINT), int(signal.SIGTERM))


class Interrupted(KeyboardInterrupt):
    """A run stopped by a signal at a communication point.

    It is a KeyboardInterrupt, so ``except Exception`` does not swallow it.

    Attributes
    ----------
    signum : int
        The signal (``signal.SIGINT`` or ``signal.SIGTERM``).
    time : float
        The last communication point computed (and recorded).
    results : object
        What was recorded up to ``time`` (:class:`~rotorfmu.cosim.results.Results`, or
        RotorPy's results dict from :meth:`rotorfmu.Environment.run`).
    exit_code : int
        128 + the signal number: 130 for SIGINT, 143 for SIGTERM (the shell's convention).
    """

    def __init__(self, signum, time, results=None, detail=""):
        self.signum, self.time, self.results = signum, time, results
        self.exit_code = 128 + int(signum)
        super().__init__(
            f"interrupted at t = {time:.10g} s ({signal.Signals(signum).name})" + (f"; {detail}" if detail else "")
        )


class SignalGuard:
    """While active (a context manager), SIGINT and SIGTERM set :attr:`received` instead of acting.

    Only in the main thread (elsewhere Python delivers no signals); a signal the
    process ignores stays ignored. Guards nest and share what they received: an inner
    guard starts with the outer one's signal and hands its own back on exit.
    """

    def __init__(self):
        self.received = 0
        self._previous = {}

    def _handler(self, signum, frame):
        self.received = signum

    def __enter__(self):
        self.received = 0
        if threading.current_thread() is threading.main_thread():
            for sig in SIGNALS:
                previous = _getsignal(sig)
                if previous == signal.SIG_IGN:
                    continue
                outer = getattr(previous, "__self__", None)
                if isinstance(outer, SignalGuard) and outer.received:
                    self.received = self.received or outer.received
                self._previous[sig] = previous
                _setsignal(sig, self._handler)
        return self

    def __exit__(self, *exc):
        for sig, previous in self._previous.items():
            outer = getattr(previous, "__self__", None)
            if isinstance(outer, SignalGuard) and self.received:
                outer.received = outer.received or self.received
            _setsignal(sig, previous if previous is not None else signal.SIG_DFL)
        self._previous.clear()
        return False
