"""The fixed-wing aircraft's systems: the Aerosonde under the book's autopilot, in a wind.

Components ``aircraft`` (``fmus/aerosonde_fmu.py``), ``autopilot``
(``fmus/autopilot_fmu.py``), ``wind`` (``fmus/wind_fmu.py``) and ``sensors``
(``fmus/aircraft_sensors_fmu.py``), wired by :data:`RULES`: the autopilot reads the
aircraft's air data and attitude, the aircraft its surfaces and throttle from the
autopilot and the wind from the Wind FMU (which reads the aircraft's position in its own
frame, x north, y west, z up), the sensors the aircraft's state, airspeed and specific
force (they measure it; the autopilot flies on the true state, as the book's chapter 6).
The aircraft starts at the trim of :func:`rotorfmu.linear.aircraft.trim`, the autopilot
carries the gains :func:`rotorfmu.linear.aircraft.design_autopilot` designs there (both
computed when the system is written). ``python -m rotorfmu.systems`` writes ``ssp/aerosonde.ssd``.
"""

import math

from .assembly import assemble
from .components import ComponentDescription
from .ports import POSITION, WIND, PortGroup
from .wiring import Rule, connect

SCRIPTS = {"aircraft": "aerosonde", "autopilot": "autopilot", "wind": "wind", "sensors": "aircraft_sensors"}
AIR_DATA = PortGroup("air data", ("Va", "altitude", "chi", "phi", "theta", "beta", "rates"))
CONTROLS = PortGroup("controls", ("elevator", "aileron", "rudder", "throttle"))
SENSED = PortGroup("sensed", ("position", "velocity", "q", "rates", "Va", "specific_force"))
RULES = (
    Rule("aircraft", "autopilot", AIR_DATA),
    Rule("autopilot", "aircraft", CONTROLS),
    Rule("wind", "aircraft", WIND),
    Rule("aircraft", "wind", POSITION),
    Rule("aircraft", "sensors", SENSED),
)
#: What a run records, by component: the flight, the commands, the wind and the sensors' readings.
RECORDED = {
    "aircraft": (
        "position",
        "velocity",
        "rates",
        "Va",
        "alpha",
        "beta",
        "altitude",
        "phi",
        "theta",
        "psi",
        "chi",
        "Vg",
        "specific_force",
    ),
    "autopilot": (
        "elevator",
        "aileron",
        "rudder",
        "throttle",
        "phi_c",
        "theta_c",
        "airspeed_c",
        "altitude_c",
        "course_c",
    ),
    "wind": ("wind",),
    "sensors": (
        "gyro",
        "accel",
        "abs_pressure",
        "diff_pressure",
        "pressure_altitude",
        "airspeed",
        "mag",
        "gps_position",
        "gps_Vg",
        "gps_course",
    ),
}


def _indexed(name, values):
    return {f"{name}[{i}]": float(v) for i, v in enumerate(values, start=1)}


def aerosonde(
    *,
    airspeed=25.0,
    altitude=100.0,
    wind=(5.0, -2.0, 0.0),
    gusts=(1.06, 1.06, 0.7),
    stop_time=60.0,
    step_size=0.01,
    fmu_dir="../fmus/build",
    commands=None,
    sensors=None,
):
    """The Aerosonde under the autopilot, trimmed at ``airspeed`` and ``altitude``, in a steady wind and gusts.

    Parameters
    ----------
    airspeed, altitude : float
        The trim and the commands, m/s and m.
    wind : 3-sequence
        Steady wind in the Wind FMU's frame (x north, y west, z up), m/s; default 5 m/s from the
        south and 2 m/s from the west.
    gusts : 3-sequence
        Dryden turbulence intensities sigma (m/s, MIL-F-8785C, the Wind FMU's kind 4), default the
        book's light turbulence at low altitude (1.06, 1.06, 0.7); all 0: steady wind only.
    stop_time, step_size : float
        DefaultExperiment stop time and step, s.
    fmu_dir : str
        Where the FMUs are, relative to the ``.ssd``.
    commands : dict, optional
        Autopilot parameters to override (``altitude_step``, ``course_step``, ``step_time``, ...).
    sensors : dict, optional
        AircraftSensors parameters to override (``seed``, ``gps_rate``, the sigmas, ...); by
        default the book's sensors with the air density and gravity of the aircraft.

    Returns
    -------
    rotorfmu.cosim.ssd.SystemStructure
    """
    from ..linear import aircraft as ac
    from ..models.rotation import quaternion_from_euler_zyx
    from ..parameters import aerosonde as params

    op = ac.trim("aerosonde", airspeed)
    gains = ac.design_autopilot("aerosonde", op)
    from ..models import vec3
    from ..models.fixed_wing import euler_rotation

    # the trim is relative to the air: the body moves at the trim's air velocity plus the wind,
    # heading into the crosswind so that its course is the commanded 0 (north)
    steady = (wind[0], -wind[1], -wind[2])  # north, east, down
    air = vec3.matvec(euler_rotation(op.phi, op.theta, 0.0), op.state[3:6])
    psi = -math.asin(steady[1] / math.hypot(air[0], air[1]))
    R = euler_rotation(op.phi, op.theta, psi)
    u, v, w = vec3.add(op.state[3:6], vec3.transpose_matvec(R, steady))
    q0 = quaternion_from_euler_zyx(psi, op.theta, op.phi)
    aircraft = {
        **_indexed("position0", (0.0, 0.0, -altitude)),
        **_indexed("velocity0", (u, v, w)),
        **_indexed("q0", q0),
        **{name: float(value) for name, value in zip(("elevator", "aileron", "rudder", "throttle"), op.inputs)},
    }
    autopilot = {**gains.fmu_parameters(), "altitude_command": float(altitude), **(commands or {})}
    if any(gusts):
        weather = {"kind": 4, **_indexed("sigma", gusts), "airspeed": float(airspeed), "altitude": float(altitude)}
    else:
        weather = {"kind": 1}
    weather.update(_indexed("mean", wind))
    components = [
        ComponentDescription("aircraft", SCRIPTS["aircraft"], aircraft),
        ComponentDescription("autopilot", SCRIPTS["autopilot"], autopilot),
        ComponentDescription("wind", SCRIPTS["wind"], weather),
        ComponentDescription(
            "sensors", SCRIPTS["sensors"], {"rho": params["rho"], "gravity": params["gravity"], **(sensors or {})}
        ),
    ]
    from .ports import ports

    fmus = {c.name: ports(c.fmu) for c in components}
    links = connect(RULES, fmus)
    recorded = [f"{c}.{e}" for c, bases in RECORDED.items() for b in bases for e in fmus[c].elements(b)]
    heading = f"wind ({', '.join(f'{c:g}' for c in wind)}) m/s" + (
        f", Dryden gusts sigma ({', '.join(f'{c:g}' for c in gusts)}) m/s" if any(gusts) else ""
    )
    return assemble(
        components,
        links,
        recorded=recorded,
        name="aerosonde",
        system_name="aerosonde",
        description=f"Aerosonde under the Beard & McLain autopilot at {airspeed:g} m/s, {altitude:g} m; {heading}",
        experiment=(0.0, stop_time, step_size),
        fmu_source=lambda d, ports: f"{fmu_dir}/{ports.identifier}.fmu",
    )


def is_aircraft_run(results):
    """True if ``results`` (a run's) hold an ``aircraft``'s airspeed."""
    return "aircraft.Va" in results.names


def aircraft_panels(results):
    """The panels of :func:`rotorfmu.cosim.plots.plot_results` for a fixed-wing run.

    Airspeed (with its command), altitude (with its command), course and attitude (deg,
    with the roll and pitch commands), the surfaces (deg) and the throttle, the wind.
    """
    from ..cosim import plots

    def line(component, base, label, scale=1.0, *style):
        names = plots.columns(results, component, base)
        return [(label, scale * results[names[0]], *style)] if names else []

    deg = math.degrees(1.0)
    return [
        ("airspeed (m/s)", line("aircraft", "Va", "Va") + line("autopilot", "airspeed_c", "Va command", 1.0, "--")),
        ("altitude (m)", line("aircraft", "altitude", "h") + line("autopilot", "altitude_c", "h command", 1.0, "--")),
        ("course (deg)", line("aircraft", "chi", "chi", deg) + line("autopilot", "course_c", "chi command", deg, "--")),
        (
            "attitude (deg)",
            line("aircraft", "phi", "roll", deg)
            + line("aircraft", "theta", "pitch", deg)
            + line("aircraft", "beta", "sideslip", deg)
            + line("autopilot", "phi_c", "roll command", deg, "--")
            + line("autopilot", "theta_c", "pitch command", deg, "--"),
        ),
        (
            "surfaces (deg)",
            line("autopilot", "elevator", "elevator", deg)
            + line("autopilot", "aileron", "aileron", deg)
            + line("autopilot", "rudder", "rudder", deg),
        ),
        ("throttle (1)", line("autopilot", "throttle", "throttle")),
        ("wind (m/s)", [(n.split(".", 1)[1], results[n]) for n in plots.columns(results, "wind", "wind")]),
    ]
