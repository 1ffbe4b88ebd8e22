"""The repository's system files in ``ssp/``: the quadrotor's rules applied to three sets of components.

``ssp/quadrotor.ssd`` (:func:`closed_loop_quadrotor`) is the default system, the
paper's benchmark flight: the Crazyflie ``vehicle`` and its ``motors`` under RotorPy's
SE(3) ``controller`` tracking a ``trajectory`` (circle of radius 1.5 m at 2.5 m/s),
with a ``wind`` (none) and an ``imu`` and a ``mocap`` at RotorPy's Environment
default noise; 100 Hz, 10 s. ``ssp/quadrotor_plant.ssd`` (:func:`quadrotor`) is the
open-loop plant: ``vehicle`` and ``motors`` with the motor commands held at the hover
speed plus a small left/right asymmetry so the vehicle visibly rolls away.
``ssp/quadrotor_lqr.ssd`` (:func:`lqr_quadrotor`) is the plant under the
LinearController with the LQR hover gain of :mod:`rotorfmu.linear.export`, starting
0.5 m off. Connections come from :data:`rotorfmu.systems.quadrotor.RULES`, connectors
and units from the FMUs; the vehicles' parameters from
:mod:`rotorfmu.parameters.fmu_parameters` through the shared ``ssp/vehicles/*.ssv``.

Run ``python -m rotorfmu.systems`` (formerly ``python -m rotorfmu.cosim.systems``) to
regenerate the stale files, ``--check`` to compare without writing
(:mod:`rotorfmu.systems.regenerate`: numbers to 1e-8 relative, as the LQR gains' last
digits follow the CPU's BLAS); a test checks the committed files the same way.
libcosim applies only a component's first parameter binding and any named "", so the
inline sets after a file are named "".
"""

import math
from pathlib import Path

from ..models.integrators import rk4_substeps
from ..parameters import get
from ..parameters.fmu_parameters import SE3_ATTITUDE_GAINS, indexed
from ..parameters.ssv import hover_speed, ssv_paths, write_vehicle_ssvs
from ..paths import systems_dir
from .assembly import assemble
from .components import ComponentDescription
from .ports import VEHICLE_OUTPUTS, ports
from .quadrotor import DEFAULT_SENSORS, IMU_DEFAULTS, MOCAP_DEFAULTS, SCRIPTS, system_connections

REPOSITORY_SSP = systems_dir()
# Relative command offsets per rotor: rotors 1 and 4 (the left side of RotorPy's
# quad-X) a little faster, so the vehicle rolls right and drifts to -y.
OPEN_LOOP_ASYMMETRY = (1e-4, 0.0, 0.0, 1e-4)
BENCHMARK_RADIUS = 1.5  # m
BENCHMARK_SPEED = 2.5  # m/s


def substeps_for(vehicle, step_size):
    """RK4 sub-steps per communication step under SE(3) control: the front end's rule.

    :func:`rotorfmu.models.integrators.rk4_substeps` with the vehicle's motor time
    constant and its attitude rate gain kd_att as the fastest loop gain.
    """
    p = get(vehicle)
    kd_att = float(p.get("kd_att", SE3_ATTITUDE_GAINS["kd_att"]))
    return rk4_substeps(float(p["tau_m"]), step_size, kd_att)


def _structure(name, components, description, stop_time, step_size, fmu_dir, num_rotors, flags=()):
    scripts = {c.name: c.fmu for c in components}
    # every rotor slot connected: the unused ones read the source's zeros, so no input is left open
    links = system_connections(scripts, flags, num_rotors, [s.name for s in DEFAULT_SENSORS], unused_slots=True)
    vehicle = ports(SCRIPTS["vehicle"])
    exposed = [f"vehicle.{e}" for b in VEHICLE_OUTPUTS for e in vehicle.elements(b)]  # what a run records
    return assemble(
        components,
        links,
        recorded=exposed,
        name=name,
        system_name=name,
        description=description,
        experiment=(0.0, stop_time, step_size),
        fmu_source=lambda d, ports: f"{fmu_dir}/{ports.identifier}.fmu",
    )


def _plant(vehicle, ssv_dir, x0=None, v0=None, substeps=1, motor_command=None):
    n = int(get(vehicle)["num_rotors"])
    body_ssv, motors_ssv = (f"{ssv_dir}/{p.name}" for p in ssv_paths(".", vehicle))
    initial = {}
    if x0 is not None:
        initial = {**indexed("x0", [float(c) for c in x0]), **indexed("v0", [float(c) for c in v0])}
    if substeps != 1:
        initial["substeps"] = int(substeps)
    motors = indexed("rotor_speeds0", [hover_speed(vehicle)] * n)
    if motor_command is not None:
        motors.update(indexed("cmd_motor_speeds", motor_command))
    return [
        ComponentDescription("vehicle", SCRIPTS["vehicle"], initial, (body_ssv,)),
        ComponentDescription("motors", SCRIPTS["motors"], motors, (motors_ssv,)),
    ]


def quadrotor(
    vehicle="crazyflie",
    *,
    stop_time=10.0,
    step_size=0.01,
    fmu_dir="../fmus/build",
    ssv_dir="vehicles",
    asymmetry=OPEN_LOOP_ASYMMETRY,
):
    """The open-loop quadrotor plant as a :class:`~rotorfmu.cosim.ssd.SystemStructure`.

    Parameters
    ----------
    vehicle : str
        A name in :data:`rotorfmu.parameters.VEHICLES`.
    stop_time, step_size : float
        DefaultExperiment stop time and base step (OSP annotation), s.
    fmu_dir, ssv_dir : str
        Where the FMUs and the vehicle ``.ssv`` files are, relative to the ``.ssd``.
    asymmetry : sequence of float
        Relative offset of each rotor's command from the hover speed.
    """
    n = int(get(vehicle)["num_rotors"])
    offsets = list(asymmetry) + [0.0] * (n - len(asymmetry))
    command = [hover_speed(vehicle) * (1.0 + offsets[i]) for i in range(n)]
    return _structure(
        "quadrotor",
        _plant(vehicle, ssv_dir, motor_command=command),
        f"{vehicle}: Multirotor body and Motors, open loop (motor commands held)",
        stop_time,
        step_size,
        fmu_dir,
        n,
    )


def circle_parameters(radius=BENCHMARK_RADIUS, speed=BENCHMARK_SPEED):
    """The Trajectory FMU's parameters of the benchmark circle: centre 0, in the xy-plane, at ``speed``."""
    freq = speed / (2 * math.pi * radius)
    return {
        "kind": 1,
        **indexed("center", [0.0] * 3),
        **indexed("radius", [radius, radius, 0.0]),
        **indexed("freq", [freq, freq, 0.0]),
        "yaw_bool": False,
    }


def _sensor(rate, densities):
    return {"sampling_rate": float(rate), **{f"{k}[{i}]": float(v) for k, v in densities.items() for i in (1, 2, 3)}}


def closed_loop_quadrotor(
    vehicle="crazyflie",
    *,
    stop_time=10.0,
    step_size=0.01,
    fmu_dir="../fmus/build",
    ssv_dir="vehicles",
    radius=BENCHMARK_RADIUS,
    speed=BENCHMARK_SPEED,
):
    """The default system: SE(3) control of ``vehicle`` on a circle, with wind, IMU and mocap.

    The vehicle starts on the circle at (radius, 0, 0) with its velocity (0, speed, 0)
    and hover rotor speeds; no wind (kind 0); IMU and mocap at RotorPy's Environment
    default noise and the controller, each sampled at the communication rate (1 / step_size,
    whatever step a host takes). The vehicle takes
    :func:`substeps_for` RK4 sub-steps.

    Parameters
    ----------
    vehicle : str
        A name in :data:`rotorfmu.parameters.VEHICLES`.
    stop_time, step_size : float
        DefaultExperiment stop time and base step, s.
    fmu_dir, ssv_dir : str
        Where the FMUs and the vehicle ``.ssv`` files are, relative to the ``.ssd``.
    radius, speed : float
        The circle, m and m/s.

    Returns
    -------
    rotorfmu.cosim.ssd.SystemStructure
    """
    n = int(get(vehicle)["num_rotors"])
    rate = 1.0 / step_size
    components = _plant(vehicle, ssv_dir, (radius, 0.0, 0.0), (0.0, speed, 0.0), substeps_for(vehicle, step_size))
    components += [
        ComponentDescription(
            "controller", SCRIPTS["controller"], {"sampling_rate": rate}, (f"{ssv_dir}/{vehicle}_controller.ssv",)
        ),
        ComponentDescription("trajectory", SCRIPTS["trajectory"], circle_parameters(radius, speed)),
        ComponentDescription("wind", SCRIPTS["wind"], {"kind": 0}),
        ComponentDescription("imu", SCRIPTS["imu"], _sensor(rate, IMU_DEFAULTS)),
        ComponentDescription("mocap", SCRIPTS["mocap"], _sensor(rate, MOCAP_DEFAULTS)),
    ]
    circle = f"circle r = {radius:g} m at {speed:g} m/s"
    return _structure(
        "quadrotor",
        components,
        f"{vehicle}: SE(3) control on a {circle}, wind, IMU and mocap",
        stop_time,
        step_size,
        fmu_dir,
        n,
    )


def lqr_quadrotor(
    vehicle="crazyflie",
    design=None,
    *,
    offset=(0.5, 0.0, 0.0),
    stop_time=5.0,
    step_size=0.01,
    fmu_dir="../fmus/build",
    ssv_dir="vehicles",
    gain_ssv="quadrotor_lqr.ssv",
):
    """The plant under the LinearController (LQR hover gain), starting ``offset`` from the hover point.

    Parameters
    ----------
    vehicle : str
        A name in :data:`rotorfmu.parameters.VEHICLES`.
    design : rotorfmu.linear.export.LinearControllerDesign, optional
        Its operating point and shape are used here; default
        :func:`rotorfmu.linear.export.hover_lqr` of ``vehicle``.
    offset : 3-sequence
        Initial position relative to the operating point, m.
    gain_ssv : str
        The LinearController's parameter file, relative to the ``.ssd``.
    """
    if design is None:
        from ..linear.export import hover_lqr

        design = hover_lqr(vehicle)
    n, m = design.K.shape
    x0 = [float(a + b) for a, b in zip(design.s0[:3], offset)]
    components = _plant(vehicle, ssv_dir, x0, design.s0[3:6], substeps_for(vehicle, step_size))
    components.append(ComponentDescription("controller", "linear_controller", {}, (gain_ssv,)))
    return _structure(
        "quadrotor_lqr",
        components,
        f"{vehicle}: LQR hover state feedback ({m} states) from a {math.hypot(*offset):g} m offset",
        stop_time,
        step_size,
        fmu_dir,
        n,
    )


def write_repository_systems(ssp_dir=REPOSITORY_SSP):
    """Write the ``.ssd`` systems, ``quadrotor_lqr.ssv`` and ``vehicles/*.ssv`` into ``ssp_dir``; return the paths."""
    from ..cosim.ssd import write_ssd
    from ..cosim.ssv import write_ssv
    from ..linear.export import hover_lqr, parameter_set

    ssp_dir = Path(ssp_dir)
    written = write_vehicle_ssvs(ssp_dir / "vehicles")
    design = hover_lqr("crazyflie")
    write_ssv(parameter_set(design, "crazyflie_lqr"), ssp_dir / "quadrotor_lqr.ssv")
    systems = {
        "quadrotor.ssd": closed_loop_quadrotor(),
        "quadrotor_plant.ssd": quadrotor(),
        "quadrotor_lqr.ssd": lqr_quadrotor("crazyflie", design),
    }
    from .aircraft import aerosonde
    from .pwm import pwm_plant

    systems["aerosonde.ssd"] = aerosonde()
    systems["crazyflie_pwm.ssd"] = pwm_plant()
    for name, structure in systems.items():
        write_ssd(structure, ssp_dir / name)
    return [ssp_dir / name for name in systems] + [ssp_dir / "quadrotor_lqr.ssv"] + written
