"""The quadrotor's figure of an SSP run: the components are found by their names in the system.

The quadrotor's systems (:mod:`.quadrotor`, :mod:`.repository`) name the vehicle
``vehicle``, its reference ``trajectory``, the motors ``motors`` and the wind ``wind``;
the panels are drawn for those of them that were recorded.
"""

import numpy as np

from ..cosim import plots


def _lines(results, component, base, suffix="", *style):
    return [(n.split(".", 1)[1] + suffix, results[n], *style) for n in plots.columns(results, component, base)]


def quadrotor_panels(results):
    """The panels of :func:`rotorfmu.cosim.plots.plot_results` for a quadrotor run.

    Position of ``vehicle`` (with ``trajectory``'s dashed as desired), its attitude (roll,
    pitch, yaw), the rotor speeds of ``motors`` (used slots) and ``wind``.
    """
    panels = [
        (
            "position (m)",
            _lines(results, "vehicle", "x")
            + (_lines(results, "trajectory", "x", " desired", "--") if _lines(results, "vehicle", "x") else []),
        )
    ]
    quaternion = plots.columns(results, "vehicle", "q")
    if len(quaternion) == 4:
        angles = plots.euler_angles(np.column_stack([results[n] for n in quaternion]))
        panels.append(
            ("attitude (deg)", [(label, np.degrees(a)) for label, a in zip(("roll", "pitch", "yaw"), angles)])
        )
    rotors = [
        line
        for line in _lines(results, "motors", "rotor_speeds") or _lines(results, "vehicle", "rotor_speeds")
        if np.any(line[1] != 0.0)
    ]  # unused rotor slots stay at 0
    panels.append(("rotor speed (rad/s)", rotors))
    panels.append(("wind (m/s)", _lines(results, "wind", "wind")))
    return panels


def plot_results(results, path, title=None):
    """Save the figure of ``results`` to ``path``: :func:`quadrotor_panels`, or for a fixed wing
    :func:`rotorfmu.systems.aircraft.aircraft_panels`; see :func:`rotorfmu.cosim.plots.plot_results`."""
    from .aircraft import aircraft_panels, is_aircraft_run

    panels = aircraft_panels(results) if is_aircraft_run(results) else quadrotor_panels(results)
    return plots.plot_results(results, path, title=title, panels=panels)
