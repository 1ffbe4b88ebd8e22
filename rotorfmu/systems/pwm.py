"""The plant driven by PWM: the motors' duty cycles and the battery voltage in, the flight out.

Components: ``esc`` (``fmus/pwm_motor_map_fmu.py``, the PWM motor map) ->
``motors`` (Motors, the first-order lag) -> ``vehicle`` (Multirotor), wired by
:data:`RULES` (the quadrotor's, with the map's speed commands into the motors). The
system's inputs are the map's: ``esc.pwm[1..n]`` (counts of 65535) and ``esc.vbat``
(V), connected to nothing, set by whoever flies it (``rotorfmu replay`` sets the logged
PWM and voltage each step). ``ssp/crazyflie_pwm.ssd`` (:func:`pwm_plant`) is RotorPy's
Crazyflie with Förster's map, its PWM held at the hover speeds of ``ssp/quadrotor_plant.ssd``
(a small left/right asymmetry: it rolls away as that plant does); ``rotorfmu calibrate --out
fitted.ssv`` writes a parameter set of this system's names (``esc.k_pwm``,
``motors.tau_m``, ``vehicle.mass``, ...) that :func:`pwm_plant` binds with ``fitted``.
"""

from ..models.motors import PWM_FULL_SCALE, PWM_MAP_RANGE
from ..parameters import get
from ..parameters.ssv import hover_speed, ssv_paths
from .assembly import assemble
from .components import ComponentDescription
from .ports import MOTOR_COMMAND, VEHICLE_OUTPUTS, ports
from .quadrotor import RULES as QUADROTOR_RULES
from .quadrotor import SCRIPTS as QUADROTOR_SCRIPTS
from .repository import OPEN_LOOP_ASYMMETRY
from .wiring import Rule, connect

SCRIPTS = {"esc": "pwm_motor_map", "motors": QUADROTOR_SCRIPTS["motors"], "vehicle": QUADROTOR_SCRIPTS["vehicle"]}
RULES = (Rule("esc", "motors", MOTOR_COMMAND), *QUADROTOR_RULES)
MAP = tuple(PWM_MAP_RANGE)  # the map's coefficients, parameters of ``esc``
FULL_BATTERY = 4.2  # V: the held vbat of the default system (Förster's map has no voltage term)


def _forster_map():
    """Förster's map, the PwmMotorMap FMU's defaults (no delay)."""
    from ..declarations import fmu_class

    table = fmu_class(SCRIPTS["esc"]).table()
    return {name: table.variables[table.slots[name]].start for name in MAP}


def open_loop_pwm(vehicle, coefficients, asymmetry=OPEN_LOOP_ASYMMETRY, vbat=FULL_BATTERY):
    """``esc.pwm[i]``, ``esc.vbat`` that command ``ssp/quadrotor_plant.ssd``'s held speeds on the map.

    The hover speed with each rotor's relative offset ``asymmetry`` (:func:`~.repository.quadrotor`'s),
    inverted through :func:`rotorfmu.models.motors.pwm_speed_command` at ``vbat``.
    """
    n = int(get(vehicle)["num_rotors"])
    offsets = list(asymmetry) + [0.0] * (n - len(asymmetry))
    slope = coefficients["k_pwm"] + coefficients["k_pwm_volt"] * vbat
    duty = [(hover_speed(vehicle) * (1.0 + a) - coefficients["omega_0"]) / slope for a in offsets]
    return {**{f"pwm[{i}]": d * PWM_FULL_SCALE for i, d in enumerate(duty, start=1)}, "vbat": vbat}


def pwm_plant(
    vehicle="crazyflie",
    *,
    stop_time=10.0,
    step_size=0.01,
    fmu_dir="../fmus/build",
    ssv_dir="vehicles",
    fitted=None,
):
    """The PWM-driven plant of ``vehicle`` as a :class:`~rotorfmu.cosim.ssd.SystemStructure`.

    Parameters
    ----------
    vehicle : str
        A name in :data:`rotorfmu.parameters.VEHICLES` (its body and motors files of
        ``ssv_dir``); the map is Förster's Crazyflie map unless ``fitted`` binds another.
    stop_time, step_size : float
        DefaultExperiment stop time and base step (OSP annotation), s.
    fmu_dir, ssv_dir : str
        Where the FMUs and the vehicle ``.ssv`` files are, relative to the ``.ssd``.
    fitted : str, optional
        An ``.ssv`` of this system's names (``rotorfmu calibrate --out``), relative to the
        ``.ssd``: bound on every component after its own values, by the prefix
        ``<component>.``, so its values win.
    """
    n = int(get(vehicle)["num_rotors"])
    body_ssv, motors_ssv = (f"{ssv_dir}/{p.name}" for p in ssv_paths(".", vehicle))
    sources = {"esc": (), "motors": (motors_ssv,), "vehicle": (body_ssv,)}
    coefficients = _forster_map()
    drive = open_loop_pwm(vehicle, coefficients)
    values = {"esc": {"num_rotors": n, **coefficients, **drive}, "motors": {}, "vehicle": {}}
    components = [ComponentDescription(name, SCRIPTS[name], values[name], sources[name]) for name in SCRIPTS]
    links = connect(RULES, {c.name: ports(c.fmu) for c in components}, (), n, (), unused_slots=True)
    esc, body = ports(SCRIPTS["esc"]), ports(SCRIPTS["vehicle"])
    recorded = [f"esc.{e}" for e in esc.elements("pwm")[:n] + esc.elements("vbat")]  # the system's open inputs
    recorded += [f"vehicle.{e}" for b in VEHICLE_OUTPUTS for e in body.elements(b)]
    structure = assemble(
        components,
        links,
        recorded=recorded,
        name="crazyflie_pwm",
        system_name="crazyflie_pwm",
        description=(
            f"{vehicle}: PWM motor map, Motors and Multirotor, open loop; inputs esc.pwm[1..{n}] (of 65535) "
            "and esc.vbat (V), held at the hover with quadrotor_plant.ssd's asymmetry"
        ),
        experiment=(0.0, stop_time, step_size),
        fmu_source=lambda d, p: f"{fmu_dir}/{p.identifier}.fmu",
    )
    if fitted is not None:
        from ..cosim.ssd import ParameterBinding

        for component in structure.components:
            component.bindings.append(ParameterBinding(source=fitted, prefix=f"{component.name}."))
    return structure
