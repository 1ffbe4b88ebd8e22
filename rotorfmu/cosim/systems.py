"""The repository's system files in ``ssp/``, generated from the vehicle parameter sets.

``ssp/quadrotor.ssd`` (:func:`closed_loop_quadrotor`) is the default system, the
paper's benchmark flight: the Crazyflie ``vehicle`` and its ``motors`` under RotorPy's
SE(3) ``controller`` tracking a ``trajectory`` (circle of radius 1.5 m at 2.5 m/s),
with a ``wind`` (none by default) and an ``imu`` and a ``mocap`` at RotorPy's default
noise; 100 Hz, 10 s. ``ssp/quadrotor_plant.ssd`` (:func:`quadrotor`) is the open-loop
plant: the ``vehicle`` (Multirotor) and its ``motors`` (Motors), coupled by rotor
speed and its derivative (see ``docs/architecture.md``), with the motor commands held
at the hover speed plus a small left/right asymmetry so the vehicle visibly rolls
away. ``ssp/quadrotor_lqr.ssd`` (:func:`lqr_quadrotor`) is the plant under the
LinearController with the LQR hover gain of :mod:`rotorfmu.linear.export`, starting
0.5 m off. Run ``python -m rotorfmu.cosim.systems`` to regenerate every file; a test
checks that the committed files equal what this module writes.

libcosim applies only a component's first parameter binding (and any binding whose
parameter set is named ""), so the open-loop command is an inline set with an empty
name: both libcosim and rotorfmu's master then apply the vehicle's motor file and
the command.
"""

import math
from pathlib import Path

from ..models.integrators import rk4_substeps
from ..paths import systems_dir
from ..vehicles import VEHICLES, get
from ..vehicles.ssv import hover_speed, ssv_paths, vehicle_parameter_set, write_vehicle_ssvs
from .ssd import (Component, Connection, Connector, DefaultExperiment, ParameterBinding, SystemStructure,
                  write_ssd)
from .ssv import ParameterSet, write_ssv

REPOSITORY_SSP = systems_dir()
UNITS = {"m": {"m": 1}, "m/s": {"m": 1, "s": -1}, "m/s2": {"m": 1, "s": -2}, "1": {},
         "rad/s": {"rad": 1, "s": -1}, "rad/s2": {"rad": 1, "s": -2}}
# Relative command offsets per rotor: rotors 1 and 4 (the left side of RotorPy's
# quad-X) a little faster, so the vehicle rolls right and drifts to -y.
OPEN_LOOP_ASYMMETRY = (1e-4, 0.0, 0.0, 1e-4)


def _vector(name, n, kind, unit):
    return [Connector(f"{name}[{i}]", kind, "Real", unit) for i in range(1, n + 1)]


def quadrotor(vehicle="crazyflie", *, stop_time=10.0, step_size=0.01, fmu_dir="../fmus/build",
              ssv_dir="vehicles", asymmetry=OPEN_LOOP_ASYMMETRY):
    """The open-loop quadrotor plant as a :class:`~rotorfmu.cosim.ssd.SystemStructure`.

    Parameters
    ----------
    vehicle : str
        A name in :data:`rotorfmu.vehicles.VEHICLES`.
    stop_time, step_size : float
        DefaultExperiment stop time and base step (OSP annotation), s.
    fmu_dir, ssv_dir : str
        Where the FMUs and the vehicle ``.ssv`` files are, relative to the ``.ssd``.
    asymmetry : sequence of float
        Relative offset of each rotor's command from the hover speed.
    """
    n = int(get(vehicle)["num_rotors"])
    hover = hover_speed(vehicle)
    offsets = list(asymmetry) + [0.0] * (n - len(asymmetry))
    body_ssv, motors_ssv = (f"{ssv_dir}/{p.name}" for p in ssv_paths(".", vehicle))
    body = Component("vehicle", f"{fmu_dir}/Multirotor.fmu",
                     _vector("rotor_speeds", n, "input", "rad/s") + _vector("rotor_speeds_dot", n, "input", "rad/s2")
                     + _vector("x", 3, "output", "m") + _vector("v", 3, "output", "m/s")
                     + _vector("q", 4, "output", "1") + _vector("w", 3, "output", "rad/s")
                     + _vector("v_dot", 3, "output", "m/s2") + _vector("w_dot", 3, "output", "rad/s2"),
                     [ParameterBinding(source=body_ssv)])
    command = ParameterSet("")  # the empty name makes libcosim apply it too (module docstring)
    for i in range(n):
        command.add(f"rotor_speeds0[{i + 1}]", hover, "Real")
    for i in range(n):
        command.add(f"cmd_motor_speeds[{i + 1}]", hover * (1.0 + offsets[i]), "Real")
    motors = Component("motors", f"{fmu_dir}/Motors.fmu",
                       _vector("cmd_motor_speeds", n, "input", "rad/s") + _vector("rotor_speeds", n, "output", "rad/s")
                       + _vector("rotor_speeds_dot", n, "output", "rad/s2"),
                       [ParameterBinding(source=motors_ssv), ParameterBinding(values=command)])
    connections = [Connection("motors", f"{name}[{i}]", "vehicle", f"{name}[{i}]")
                   for name in ("rotor_speeds", "rotor_speeds_dot") for i in range(1, n + 1)]
    return SystemStructure("quadrotor", [body, motors], connections,
                           DefaultExperiment(0.0, stop_time, step_size), dict(UNITS), system_name="quadrotor",
                           description=f"{vehicle}: Multirotor body and Motors, open loop (motor commands held)")


# --- the closed loop -------------------------------------------------------------------

CLOSED_LOOP_UNITS = {**UNITS, "m/s3": {"m": 1, "s": -3}, "m/s4": {"m": 1, "s": -4}, "rad": {"rad": 1}}
CONTROLLER_REALS = ("mass", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz", "k_eta", "k_m")
# RotorPy 3.0.0's SE3Control: quad_params.get("kp_att", 310), quad_params.get("kd_att", 57)
SE3_ATTITUDE_GAINS = {"kp_att": 310.0, "kd_att": 57.0}
BENCHMARK_RADIUS = 1.5   # m
BENCHMARK_SPEED = 2.5    # m/s
FLAT_OUTPUTS = (("x", 3, "m"), ("x_dot", 3, "m/s"), ("x_ddot", 3, "m/s2"), ("x_dddot", 3, "m/s3"),
                ("x_ddddot", 3, "m/s4"), ("yaw", 1, "rad"), ("yaw_dot", 1, "rad/s"), ("yaw_ddot", 1, "rad/s2"))
STATE = (("x", 3, "m"), ("v", 3, "m/s"), ("q", 4, "1"), ("w", 3, "rad/s"))
# RotorPy's Environment defaults: Imu noise densities, MotionCapture's mocap_params
IMU_DEFAULTS = {"accel_noise_density": 0.038 ** 2, "gyro_noise_density": 0.01 ** 2}
MOCAP_DEFAULTS = {"pos_noise_density": 0.0005, "vel_noise_density": 0.0010, "att_noise_density": 0.0005,
                  "rate_noise_density": 0.0005}


def controller_parameter_set(vehicle, name=None):
    """The SE3Controller FMU's vehicle parameters of ``vehicle``: mass, inertia, rotors, k_eta, k_m, kp_att, kd_att.

    The attitude gains come from the vehicle dict as RotorPy 3.0.0 takes them
    (default 310 and 57).

    Returns
    -------
    rotorfmu.cosim.ssv.ParameterSet
    """
    p = get(vehicle)
    body = vehicle_parameter_set(vehicle).parameters
    result = ParameterSet(name or f"{vehicle}_controller")
    keep = set(CONTROLLER_REALS) | {"num_rotors"}
    for parameter in body:
        if parameter.name in keep or parameter.name.startswith(("rotor_pos[", "rotor_directions[")):
            result.add(parameter.name, parameter.value, parameter.type)
    for key, default in SE3_ATTITUDE_GAINS.items():
        result.add(key, float(p.get(key, default)), "Real")
    return result


def _connectors(spec, kind, prefix=""):
    out = []
    for name, n, unit in spec:
        if n == 1:
            out.append(Connector(prefix + name, kind, "Real", unit))
        else:
            out += _vector(prefix + name, n, kind, unit)
    return out


def _connect(source, target, spec, target_prefix=""):
    out = []
    for name, n, _ in spec:
        names = [name] if n == 1 else [f"{name}[{i}]" for i in range(1, n + 1)]
        out += [Connection(source, e, target, target_prefix + e) for e in names]
    return out


def substeps_for(vehicle, step_size):
    """RK4 sub-steps per communication step under SE(3) control: the front end's rule.

    :func:`rotorfmu.models.integrators.rk4_substeps` with the vehicle's motor time
    constant and its attitude rate gain kd_att as the fastest loop gain (the Crazyflie 1,
    the Hummingbird and the Crazyflie brushless 4).
    """
    p = get(vehicle)
    kd_att = float(p.get("kd_att", SE3_ATTITUDE_GAINS["kd_att"]))
    return rk4_substeps(float(p["tau_m"]), step_size, kd_att)


def _initial_state(x0, v0, substeps=1):
    values = ParameterSet("")  # applied by libcosim too, after the vehicle's file (module docstring)
    for name, vector in (("x0", x0), ("v0", v0)):
        for i, c in enumerate(vector, start=1):
            values.add(f"{name}[{i}]", float(c), "Real")
    if substeps != 1:
        values.add("substeps", int(substeps), "Integer")
    return values


def _hover_start(vehicle, n):
    values = ParameterSet("")
    for i in range(n):
        values.add(f"rotor_speeds0[{i + 1}]", hover_speed(vehicle), "Real")
    return values


def _plant_components(vehicle, n, fmu_dir, ssv_dir, x0, v0, step_size, extra_vehicle_inputs=()):
    body_ssv, motors_ssv = (f"{ssv_dir}/{p.name}" for p in ssv_paths(".", vehicle))
    body = Component("vehicle", f"{fmu_dir}/Multirotor.fmu",
                     _vector("rotor_speeds", n, "input", "rad/s") + _vector("rotor_speeds_dot", n, "input", "rad/s2")
                     + list(extra_vehicle_inputs) + _connectors(STATE, "output")
                     + _vector("v_dot", 3, "output", "m/s2") + _vector("w_dot", 3, "output", "rad/s2"),
                     [ParameterBinding(source=body_ssv),
                      ParameterBinding(values=_initial_state(x0, v0, substeps_for(vehicle, step_size)))])
    motors = Component("motors", f"{fmu_dir}/Motors.fmu",
                       _vector("cmd_motor_speeds", n, "input", "rad/s") + _vector("rotor_speeds", n, "output", "rad/s")
                       + _vector("rotor_speeds_dot", n, "output", "rad/s2"),
                       [ParameterBinding(source=motors_ssv), ParameterBinding(values=_hover_start(vehicle, n))])
    connections = [Connection("motors", f"{name}[{i}]", "vehicle", f"{name}[{i}]")
                   for name in ("rotor_speeds", "rotor_speeds_dot") for i in range(1, n + 1)]
    connections += [Connection("controller", f"cmd_motor_speeds[{i}]", "motors", f"cmd_motor_speeds[{i}]")
                    for i in range(1, n + 1)]
    return [body, motors], connections


def circle_parameters(radius=BENCHMARK_RADIUS, speed=BENCHMARK_SPEED):
    """The Trajectory FMU's parameters of the benchmark circle: centre 0, in the xy-plane, at ``speed``."""
    freq = speed / (2 * math.pi * radius)
    p = ParameterSet("circle").add("kind", 1, "Integer")
    for i, (r, f) in enumerate(((radius, freq), (radius, freq), (0.0, 0.0)), start=1):
        p.add(f"center[{i}]", 0.0, "Real")
        p.add(f"radius[{i}]", r, "Real")
        p.add(f"freq[{i}]", f, "Real")
    return p.add("yaw_bool", False, "Boolean")


def _sensor_set(name, rate, densities):
    p = ParameterSet(name).add("sampling_rate", float(rate), "Real")
    for key, value in densities.items():
        for i in range(1, 4):
            p.add(f"{key}[{i}]", float(value), "Real")
    return p


def closed_loop_quadrotor(vehicle="crazyflie", *, stop_time=10.0, step_size=0.01, fmu_dir="../fmus/build",
                          ssv_dir="vehicles", radius=BENCHMARK_RADIUS, speed=BENCHMARK_SPEED):
    """The default system: SE(3) control of ``vehicle`` on a circle, with wind, IMU and mocap.

    Components ``vehicle``, ``motors``, ``controller``, ``trajectory``, ``wind``,
    ``imu``, ``mocap`` wired as ``docs/architecture.md`` says. The vehicle starts on the
    circle at (radius, 0, 0) with its velocity (0, speed, 0) and hover rotor speeds;
    no wind (kind 0); IMU and mocap at RotorPy's Environment default noise, sampled at
    the communication rate. The vehicle takes :func:`substeps_for` RK4 sub-steps.

    Parameters
    ----------
    vehicle : str
        A name in :data:`rotorfmu.vehicles.VEHICLES`.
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
    wind_in = _vector("wind", 3, "input", "m/s")
    (body, motors), connections = _plant_components(vehicle, n, fmu_dir, ssv_dir, (radius, 0.0, 0.0),
                                                    (0.0, speed, 0.0), step_size, wind_in)
    controller = Component("controller", f"{fmu_dir}/SE3Controller.fmu",
                           _connectors(STATE, "input") + _connectors(FLAT_OUTPUTS, "input", "flat_")
                           + _vector("cmd_motor_speeds", n, "output", "rad/s"),
                           [ParameterBinding(source=f"{ssv_dir}/{vehicle}_controller.ssv")])
    trajectory = Component("trajectory", f"{fmu_dir}/Trajectory.fmu", _connectors(FLAT_OUTPUTS, "output"),
                           [ParameterBinding(values=circle_parameters(radius, speed))])
    wind = Component("wind", f"{fmu_dir}/Wind.fmu",
                     _vector("x", 3, "input", "m") + _vector("wind", 3, "output", "m/s"),
                     [ParameterBinding(values=ParameterSet("no_wind").add("kind", 0, "Integer"))])
    accel = (("q", 4, "1"), ("w", 3, "rad/s"), ("v_dot", 3, "m/s2"), ("w_dot", 3, "rad/s2"))
    imu = Component("imu", f"{fmu_dir}/IMU.fmu", _connectors(accel, "input"),
                    [ParameterBinding(values=_sensor_set("imu", rate, IMU_DEFAULTS))])
    mocap = Component("mocap", f"{fmu_dir}/Mocap.fmu", _connectors(STATE, "input"),
                      [ParameterBinding(values=_sensor_set("mocap", rate, MOCAP_DEFAULTS))])
    connections += _connect("trajectory", "controller", FLAT_OUTPUTS, "flat_")
    connections += _connect("vehicle", "controller", STATE)
    connections += _connect("wind", "vehicle", (("wind", 3, "m/s"),)) + _connect("vehicle", "wind", (("x", 3, "m"),))
    connections += _connect("vehicle", "imu", accel) + _connect("vehicle", "mocap", STATE)
    circle = f"circle r = {radius:g} m at {speed:g} m/s"
    return SystemStructure("quadrotor", [body, motors, controller, trajectory, wind, imu, mocap], connections,
                           DefaultExperiment(0.0, stop_time, step_size), dict(CLOSED_LOOP_UNITS),
                           system_name="quadrotor",
                           description=f"{vehicle}: SE(3) control on a {circle}, wind, IMU and mocap")


def lqr_quadrotor(vehicle="crazyflie", design=None, *, offset=(0.5, 0.0, 0.0), stop_time=5.0, step_size=0.01,
                  fmu_dir="../fmus/build", ssv_dir="vehicles", gain_ssv="quadrotor_lqr.ssv"):
    """The plant under the LinearController (LQR hover gain), starting ``offset`` from the hover point.

    Parameters
    ----------
    vehicle : str
        A name in :data:`rotorfmu.vehicles.VEHICLES`.
    design : rotorfmu.linear.export.LinearControllerDesign, optional
        Only its shape is used here (num_rotors, whether rotor speeds are fed back);
        default :func:`rotorfmu.linear.export.hover_lqr` of ``vehicle``.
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
    (body, motors), connections = _plant_components(vehicle, n, fmu_dir, ssv_dir, x0, design.s0[3:6], step_size)
    inputs = _connectors(STATE, "input") + (_vector("rotor_speeds", n, "input", "rad/s") if m > 12 else [])
    controller = Component("controller", f"{fmu_dir}/LinearController.fmu",
                           inputs + _vector("cmd_motor_speeds", n, "output", "rad/s"),
                           [ParameterBinding(source=gain_ssv)])
    connections += _connect("vehicle", "controller", STATE)
    if m > 12:
        connections += [Connection("motors", f"rotor_speeds[{i}]", "controller", f"rotor_speeds[{i}]")
                        for i in range(1, n + 1)]
    return SystemStructure("quadrotor_lqr", [body, motors, controller], connections,
                           DefaultExperiment(0.0, stop_time, step_size), dict(UNITS), system_name="quadrotor_lqr",
                           description=f"{vehicle}: LQR hover state feedback ({m} states) from a "
                                       f"{math.hypot(*offset):g} m offset")


def write_repository_systems(ssp_dir=REPOSITORY_SSP):
    """Write the ``.ssd`` systems, ``quadrotor_lqr.ssv`` and ``vehicles/*.ssv`` into ``ssp_dir``; return the paths."""
    from ..linear.export import hover_lqr, parameter_set

    ssp_dir = Path(ssp_dir)
    written = write_vehicle_ssvs(ssp_dir / "vehicles")
    for name in VEHICLES:
        path = ssp_dir / "vehicles" / f"{name}_controller.ssv"
        write_ssv(controller_parameter_set(name), path)
        written.append(path)
    design = hover_lqr("crazyflie")
    write_ssv(parameter_set(design, "crazyflie_lqr"), ssp_dir / "quadrotor_lqr.ssv")
    systems = {"quadrotor.ssd": closed_loop_quadrotor(), "quadrotor_plant.ssd": quadrotor(),
               "quadrotor_lqr.ssd": lqr_quadrotor("crazyflie", design)}
    for name, structure in systems.items():
        write_ssd(structure, ssp_dir / name)
    return [ssp_dir / name for name in systems] + [ssp_dir / "quadrotor_lqr.ssv"] + written


if __name__ == "__main__":
    for path in write_repository_systems():
        print(path)
