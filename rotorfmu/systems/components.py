"""What a front-end object yields: a component description, and a sensor's place in a system."""

from dataclasses import dataclass, field


@dataclass
class ComponentDescription:
    """One component of a system: its name, its FMU and the parameter values it sets.

    Attributes
    ----------
    name : str
        The component (SSP element) name, e.g. ``vehicle``.
    fmu : str
        The FMU script ``fmus/<fmu>_fmu.py`` (e.g. ``multirotor``).
    parameters : dict
        ``{FMU variable name: value}`` (Python ``float``, ``int``, ``bool``), applied after ``sources``.
    sources : tuple of str
        ``.ssv`` files applied first, relative to the ``.ssd`` (the repository's systems bind
        the shared vehicle files this way).
    """

    name: str
    fmu: str
    parameters: dict = field(default_factory=dict)
    sources: tuple = ()


@dataclass(frozen=True)
class Sensor:
    """A sensor's place in a system: its component, its FMU and where its outputs go.

    A sensor's inputs are wired from the vehicle's outputs of the same names
    (:data:`rotorfmu.systems.ports.VEHICLE_OUTPUTS`); each of its outputs is recorded
    and lands in RotorPy's results dict as ``results[group][name]``, by default
    ``group = results`` and ``name`` the output's base name.

    A front-end sensor object carries one as its ``sensor`` attribute, with
    ``fmu_parameters()`` (``{FMU variable: value}``) and optionally ``bind_world(world)``
    and ``postprocess(measurements, results)``; see "Adding a sensor" in
    ``docs/architecture.md``.

    Attributes
    ----------
    name : str
        The component name, e.g. ``camera``.
    fmu : str
        The FMU script ``fmus/<fmu>_fmu.py``.
    results : str
        The results dict key of its outputs, e.g. ``camera_measurements``.
    rename : tuple of (str, (str, str))
        ``(output base, (group, name))`` pairs that send an output elsewhere (the IMU's
        ``accel_true`` goes to ``imu_gt/accel``).
    """

    name: str
    fmu: str
    results: str
    rename: tuple = ()

    def destination(self, output):
        """``(group, name)`` of the output ``output`` in RotorPy's results dict."""
        return dict(self.rename).get(output, (self.results, output))
