"""The quadrotor's figure of an SSP run: the components are found by their names in the system.

The quadrotor's systems (:mod:`.quadrotor`, :mod:`.repository`) name the vehicle
``vehicle``, its reference ``trajectory``, the motors ``motors`` and the wind ``wind``;
the panels are drawn for those of them that were recorded, and only with what they
hold: the rotors that turn, a wind that blows. Beside them, the flight seen from above
(x-y), with the reference dashed.
"""

import numpy as np

from ..cosim import plots

AXES = ("x", "y", "z")


def _vector(results, component, base, labels=AXES, suffix="", *style):
    """The lines of ``component.base[i]`` labelled ``labels[i]`` + ``suffix`` (``base[i]`` past the labels)."""
    names = plots.columns(results, component, base)
    lines = []
    for i, name in enumerate(names):
        label = labels[i] if len(names) <= len(labels) else name.split(".", 1)[1]
        lines.append((label + suffix, results[name], *style))
    return lines


def _rotors(results):
    names = plots.columns(results, "motors", "rotor_speeds") or plots.columns(results, "vehicle", "rotor_speeds")
    # a slot of a system that records all eight stays at 0 when unused
    return [(f"rotor {n.rpartition('[')[2][:-1]}", results[n]) for n in names if np.any(results[n] != 0.0)]


def quadrotor_panels(results):
    """The panels of :func:`rotorfmu.cosim.plots.plot_results` for a quadrotor run.

    Position of ``vehicle`` (x, y, z; with ``trajectory``'s dashed as desired), its
    attitude (roll, pitch, yaw), the speeds of the rotors of ``motors`` that turn, and
    ``wind`` if it blows (a windless run has no wind panel).
    """
    position = _vector(results, "vehicle", "x")
    if position:
        position += _vector(results, "trajectory", "x", AXES, " desired", "--")
    panels = [("position (m)", position)]
    quaternion = plots.columns(results, "vehicle", "q")
    if len(quaternion) == 4:
        angles = plots.euler_angles(np.column_stack([results[n] for n in quaternion]))
        panels.append(
            ("attitude (deg)", [(label, np.degrees(a)) for label, a in zip(("roll", "pitch", "yaw"), angles)])
        )
    panels.append(("rotor speed (rad/s)", _rotors(results)))
    wind = _vector(results, "wind", "wind")
    panels.append(("wind (m/s)", wind if any(np.any(values != 0.0) for _, values, *_ in wind) else []))
    return panels


def top_view(results):
    """The x-y view of the flight: ``vehicle``'s path and ``trajectory``'s dashed, or ``None`` without a vehicle.

    Returns
    -------
    tuple or None
        ``(x label, y label, lines)`` for :func:`rotorfmu.cosim.plots.plot_results`'s ``plane``.
    """
    vehicle = plots.columns(results, "vehicle", "x")
    if len(vehicle) != 3:
        return None
    lines = [("vehicle", results[vehicle[0]], results[vehicle[1]])]
    reference = plots.columns(results, "trajectory", "x")
    if len(reference) == 3:
        lines.append(("desired", results[reference[0]], results[reference[1]], "--"))
    return ("x (m)", "y (m)", lines)


def plot_results(results, path, title=None):
    """Save the figure of ``results`` to ``path``: :func:`quadrotor_panels` and :func:`top_view`, or for a
    fixed wing :func:`rotorfmu.systems.aircraft.aircraft_panels`; see :func:`rotorfmu.cosim.plots.plot_results`."""
    from .aircraft import aircraft_panels, is_aircraft_run

    if is_aircraft_run(results):
        return plots.plot_results(results, path, title=title, panels=aircraft_panels(results))
    return plots.plot_results(results, path, title=title, panels=quadrotor_panels(results), plane=top_view(results))
