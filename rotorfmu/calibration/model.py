"""The flight model the calibration fits: the FMUs' equations, on casadi symbols.

For every log row k the model predicts what the vehicle's IMU reads, from the logged
PWM u_i, battery voltage V, attitude, body velocity and body rates:

    commanded speed   w_c,i = omega_0 + u_i (k_pwm + k_pwm_volt V)       (models.motors.pwm_speed_command)
    rotor speed       w_i(t_k): the exact first-order lag of time constant tau_m
                      to the commands held between rows and delayed by pwm_delay
                      (models.motors.motor_step), summed over the last ``TAPS`` rows
    body wrench       models.multirotor.body_wrench with the rotors about the centre of
                      mass (the rotor positions minus the offset (com_x, com_y, com_z):
                      with the rotors above the centre of mass, their H-force k_d
                      pitches the nose up in forward flight)
    motion            v_dot, w_dot from models.multirotor.rigid_body_derivative
    accelerometer     models.imu.specific_force + the bias (accel_bias_x, _y, _z)

and over the next ``WINDOW`` rows the change of the body rates, the integral of w_dot,
against the gyroscope's. The parameters are few and physical (:data:`PARAMETERS`, with
bounds); the vehicle's mass, thrust coefficient k_eta, yaw inertia Izz and arm length
are held: the accelerometer sees forces over mass and the gyroscope moments over
inertia, so one of each pair sets the scale (RotorPy's Crazyflie values).
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..models import vec3
from ..models.imu import specific_force
from ..models.motors import pwm_speed_command
from ..models.multirotor import GRAVITY, MultirotorParams, rigid_body_derivative
from ..models.rotation import rotation_matrix

TAPS = 30  # rows of PWM history the rotor speed remembers (0.3 s at 100 Hz; tau_m <= 0.1 s)
WINDOW = 10  # rows over which the body-rate change is compared (0.1 s at 100 Hz)
RATE_WEIGHT = 1.0  # rad/s of body-rate change weigh as 1 m/s^2 of specific force


@dataclass(frozen=True)
class Parameter:
    """One fitted parameter: its name, unit, start value, bounds and typical size."""

    name: str
    unit: str
    start: float
    lower: float
    upper: float
    scale: float
    description: str


# Start values, the "before" of a fit: RotorPy 3.0.0's Crazyflie (rotorfmu.parameters.crazyflie_params)
# with Forster's PWM map (w = 0.04076521 PWM + 380.8359 rad/s, full scale 65535, no
# voltage term).
PARAMETERS = (
    Parameter("omega_0", "rad/s", 380.8359, -1000.0, 2000.0, 100.0, "rotor speed offset of the PWM map"),
    Parameter("k_pwm", "rad/s", 0.04076521 * 65535, 0.0, 10000.0, 1000.0, "rotor speed per duty cycle at 0 V"),
    Parameter("k_pwm_volt", "rad/(s.V)", 0.0, -3000.0, 3000.0, 100.0, "rotor speed per duty cycle and volt"),
    Parameter("tau_m", "s", 0.072, 0.005, 0.1, 0.01, "motor time constant"),
    Parameter("pwm_delay", "s", 0.0, 0.0, 0.06, 0.01, "transport delay of the logged PWM and voltage"),
    Parameter("k_d", "N.s2/(m.rad)", 10.2506e-07, 0.0, 1e-4, 1e-6, "rotor drag (H-force), horizontal"),
    Parameter("k_z", "N.s2/(m.rad)", 7.553e-07, 0.0, 1e-4, 1e-6, "rotor drag, vertical"),
    Parameter("c_Dxy", "N.s2/m2", 0.0, 0.0, 0.1, 1e-3, "parasitic drag, body x and y"),
    Parameter("c_Dz", "N.s2/m2", 0.0, 0.0, 0.1, 1e-3, "parasitic drag, body z"),
    Parameter("accel_bias_x", "m/s2", 0.0, -1.0, 1.0, 0.1, "accelerometer bias, x"),
    Parameter("accel_bias_y", "m/s2", 0.0, -1.0, 1.0, 0.1, "accelerometer bias, y"),
    Parameter("accel_bias_z", "m/s2", 0.0, -2.0, 2.0, 0.1, "accelerometer bias, z"),
    Parameter("com_x", "m", 0.0, -0.01, 0.01, 1e-3, "centre of mass offset from the rotors' centre, x"),
    Parameter("com_y", "m", 0.0, -0.01, 0.01, 1e-3, "centre of mass offset from the rotors' centre, y"),
    Parameter("com_z", "m", 0.0, -0.03, 0.01, 1e-3, "centre of mass height above the rotor plane (below: < 0)"),
    Parameter("Ixx", "kg.m2", 1.43e-5, 5e-6, 1e-4, 1e-5, "moment of inertia, x"),
    Parameter("Iyy", "kg.m2", 1.43e-5, 5e-6, 1e-4, 1e-5, "moment of inertia, y"),
    Parameter("k_m", "N.m.s2/rad2", 7.8e-10, 0.0, 1e-8, 1e-10, "yaw moment coefficient"),
)
NAMES = tuple(p.name for p in PARAMETERS)


@dataclass(frozen=True)
class Vehicle:
    """What the calibration holds: mass, thrust coefficient, yaw inertia and the rotor layout.

    ``rotor_pos`` and ``rotor_directions`` are in the order of the log's PWM columns.
    """

    mass: float
    k_eta: float
    Izz: float
    rotor_pos: tuple
    rotor_directions: tuple

    @property
    def num_rotors(self):
        return len(self.rotor_pos)


def crazyflie():
    """The Crazyflie 2.x with its motors in Bitcraze's order M1..M4 (front right, then clockwise from above).

    Mass, k_eta, Izz and arm are RotorPy's (``rotorfmu.parameters.crazyflie_params``); M1 and M3
    turn the other way from M2 and M4 (their reaction moment is -z for d = -1).
    """
    from ..parameters import crazyflie_params

    p = crazyflie_params.quad_params
    a = 0.043 * 0.5**0.5
    return Vehicle(
        mass=p["mass"],
        k_eta=p["k_eta"],
        Izz=p["Izz"],
        rotor_pos=((a, -a, 0.0), (-a, -a, 0.0), (-a, a, 0.0), (a, a, 0.0)),
        rotor_directions=(-1.0, 1.0, -1.0, 1.0),
    )


VEHICLES = {"crazyflie": crazyflie}


def multirotor_params(vehicle, theta):
    """The :class:`~rotorfmu.models.multirotor.MultirotorParams` of fitted values ``theta`` (by name)."""
    p = object.__new__(MultirotorParams)
    p.mass = vehicle.mass
    p.inertia = ((theta["Ixx"], 0.0, 0.0), (0.0, theta["Iyy"], 0.0), (0.0, 0.0, vehicle.Izz))
    p.inertia_inverse = ((1.0 / theta["Ixx"], 0.0, 0.0), (0.0, 1.0 / theta["Iyy"], 0.0), (0.0, 0.0, 1.0 / vehicle.Izz))
    offset = (theta["com_x"], theta["com_y"], theta["com_z"])
    p.rotor_positions = tuple(vec3.sub(r, offset) for r in vehicle.rotor_pos)
    p.rotor_directions = tuple(vehicle.rotor_directions)
    p.num_rotors = vehicle.num_rotors
    p.k_eta, p.k_m = vehicle.k_eta, theta["k_m"]
    p.k_d, p.k_z, p.k_h, p.k_flap = theta["k_d"], theta["k_z"], 0.0, 0.0
    p.c_D = (theta["c_Dxy"], theta["c_Dxy"], theta["c_Dz"])
    p.aero = True
    p.gravity = GRAVITY
    p.weight = (0.0, 0.0, -p.mass * GRAVITY)
    return p


def command_function(vehicle):
    """casadi Function ``(theta, drive) -> commanded rotor speeds (n)``; ``drive`` = (u_1..u_n, V) of one row."""
    n = vehicle.num_rotors
    theta_sym = ca.SX.sym("theta", len(PARAMETERS))
    theta = {name: theta_sym[i] for i, name in enumerate(NAMES)}
    drive = ca.SX.sym("drive", n + 1)
    commands = [
        pwm_speed_command(drive[i], drive[n], theta["omega_0"], theta["k_pwm"], theta["k_pwm_volt"]) for i in range(n)
    ]
    return ca.Function("commands", [theta_sym, drive], [ca.vertcat(*commands)], ["theta", "drive"], ["commands"])


def dynamics_function(vehicle):
    """casadi Function ``(theta, rotor_speeds, state) -> (accel[3], w_dot[3])`` of one row.

    ``state`` is q (4), the body velocity (3) and the body rates (3).
    """
    n = vehicle.num_rotors
    theta_sym = ca.SX.sym("theta", len(PARAMETERS))
    theta = {name: theta_sym[i] for i, name in enumerate(NAMES)}
    speeds_sym = ca.SX.sym("rotor_speeds", n)
    state = ca.SX.sym("state", 10)
    q = [state[i] for i in range(4)]
    v_body = [state[4 + i] for i in range(3)]
    w_body = [state[7 + i] for i in range(3)]
    speeds = [speeds_sym[i] for i in range(n)]
    p = multirotor_params(vehicle, theta)
    velocity = vec3.matvec(rotation_matrix(q), v_body)
    _, v_dot, _, w_dot = rigid_body_derivative(p, velocity, q, w_body, speeds, (0.0, 0.0, 0.0))
    accel = specific_force(q, w_body, v_dot, w_dot, (0.0, 0.0, 0.0), _IDENTITY, (0.0, 0.0, -GRAVITY))
    accel = vec3.add(accel, (theta["accel_bias_x"], theta["accel_bias_y"], theta["accel_bias_z"]))
    return ca.Function(
        "dynamics",
        [theta_sym, speeds_sym, state],
        [ca.vertcat(*accel), ca.vertcat(*w_dot)],
        ["theta", "rotor_speeds", "state"],
        ["accel", "w_dot"],
    )


_IDENTITY = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def elapsed_times(time):
    """e[j, k] = t_k - t_(k-j) for j = 0..TAPS (rows before the log: far in the past), shape (TAPS + 1, N)."""
    n_rows = len(time)
    index = np.arange(n_rows)[None, :] - np.arange(TAPS + 1)[:, None]
    elapsed = time[None, :] - np.where(index >= 0, time[np.clip(index, 0, None)], -np.inf)
    return np.minimum(elapsed, 1e3)


def rotor_speeds(commands, elapsed, tau_m, delay=0.0):
    """The lagged rotor speeds (n, N) from the commands (n, N) of each row (casadi MX or numpy).

    The command of row k-j, held over [t_(k-j) + d, t_(k-j+1) + d] (d the transport
    delay ``pwm_delay``), reaches t_k with weight exp(-e'_(j-1)/tau) - exp(-e'_j/tau),
    e'_j = max(e_j - d, 0); the speed before row k-TAPS is taken as settled to its
    command (the exact first-order response of ``models.motors.motor_step``, unrolled
    over the rows).
    """
    n_rows = elapsed.shape[1]
    decay = ca.exp(-ca.fmax(ca.DM(elapsed) - delay, 0.0) / tau_m)
    speeds = 0
    for j in range(1, TAPS + 2):
        lag = min(j, TAPS)
        shifted = ca.horzcat(ca.DM.zeros(commands.shape[0], j), commands[:, : n_rows - j]) if j < n_rows else 0
        weight = decay[j - 1, :] - decay[j, :] if j <= TAPS else decay[lag, :]
        speeds = speeds + shifted * ca.repmat(weight, commands.shape[0], 1)
    return speeds


def drive_data(log):
    """(n + 1, N): the duty cycles and the battery voltage of each row."""
    return np.concatenate([log.pwm, log.battery_voltage[:, None]], axis=1).T


def state_data(log):
    """(10, N): q, the body velocity and the body rates of each row."""
    return np.concatenate([log.attitude, log.body_velocity(), log.body_rates], axis=1).T


def predict(vehicle, values, log):
    """Model's accelerometer (N, 3), w_dot (N, 3) and rotor speeds (N, n) on every row of ``log``."""
    theta = np.array([values[name] for name in NAMES])
    commands = command_function(vehicle).map(len(log))(theta, drive_data(log))
    speeds = rotor_speeds(ca.DM(commands), elapsed_times(log.time), values["tau_m"], values["pwm_delay"])
    accel, w_dot = dynamics_function(vehicle).map(len(log))(theta, speeds, state_data(log))
    return np.array(accel).T, np.array(w_dot).T, np.array(speeds).T


def start_vector():
    """The start values of :data:`PARAMETERS`."""
    return np.array([p.start for p in PARAMETERS])


def as_dict(values):
    """``{name: value}`` of a parameter vector."""
    return {name: float(v) for name, v in zip(NAMES, values)}
