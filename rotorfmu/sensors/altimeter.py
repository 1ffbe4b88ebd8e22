"""``Altimeter``: a downward range finder, the Altimeter FMU (``fmus/altimeter_fmu.py``) in an Environment.

rotorfmu's own (RotorPy has no altimeter); the worked example of "Adding a sensor" in
``docs/architecture.md``::

    env = Environment(vehicle, controller, trajectory, sensors=[Altimeter(max_range=4)])
    env.run(t_final=5)["altimeter"]["range"]      # (N,), m
"""

from ..frontend.arguments import number
from ..systems import Sensor


class Altimeter:
    """The distance to the ground plane z = 0 along the body -z axis, capped at ``max_range``.

    Parameters
    ----------
    max_range : float
        The largest range reported (also when the ground is not below the sensor), m.
    """

    sensor = Sensor("altimeter", "altimeter", "altimeter")

    def __init__(self, max_range=4.0):
        self.max_range = number(max_range, "Altimeter max_range", positive=True)

    def fmu_parameters(self):
        """The Altimeter FMU's parameters, ``{name: value}``."""
        return {"max_range": self.max_range}


__all__ = ["Altimeter"]
