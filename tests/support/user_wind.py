"""A user's RotorPy wind class exported with ``export_component``, for the host tests.

The class lives in a module file of its own (as export_component asks) whose only import
is numpy, written into the test's folder, so that the FMU needs nothing a plain Python
lacks: not rotorfmu, not pytest.
"""

import importlib
import sys

MODULE = "gust_ramp"
SOURCE = '''"""A wind that ramps up along x: wind = (base + rate t, -0.28, 0)."""

import numpy as np


class GustRamp:
    def __init__(self, base=0.5, rate=0.1):
        self.base, self.rate = base, rate

    def update(self, t, position):
        if position[0] < -100.0:
            raise ValueError(f"position x = {position[0]} m is outside the gust field (x >= -100 m)")
        return np.array([self.base + self.rate * t, -0.28, 0.0])


class CallCounter:
    """A stateful wind: the number of calls so far along x."""

    def __init__(self):
        self.calls = 0

    def update(self, t, position):
        self.calls += 1
        return np.array([float(self.calls), 0.0, 0.0])
'''


def wind(t, base=0.5, rate=0.1):
    """What GustRamp returns at time ``t``."""
    return [base + rate * t, -0.28, 0.0]


def export_gust_ramp(folder, cls="GustRamp"):
    """Write the module into ``folder``, import it and export ``cls()`` (``GustRamp`` or ``CallCounter``);
    return the FMU's path."""
    from rotorfmu.frontend.export_component import export_component

    (folder / f"{MODULE}.py").write_text(SOURCE)
    sys.path.insert(0, str(folder))
    try:
        module = importlib.import_module(MODULE)
        return export_component(getattr(module, cls)(), "wind", folder / "fmu")
    finally:
        sys.path.remove(str(folder))
        sys.modules.pop(MODULE, None)
