"""Flight logs: read a real flight's CSV into SI arrays, checked row by row.

A log is a table of rows at the logger's rate. :data:`NANOBENCH` maps the columns of
the NanoBench dataset (Ullah & Baca 2026, arXiv 2603.09908: Crazyflie 2.1, Vicon and
the onboard log on one 100 Hz grid) to the fields of :class:`FlightLog`; another
format is another :class:`ColumnMap` (column names and the scale to SI units).

Checks, each a :class:`~rotorfmu.errors.UserError` naming the column and the row
(data rows counted from 1): a missing column, a value that is not a finite number,
time that does not increase, PWM outside [0, full scale], a battery voltage outside
(0, 60] V, an attitude quaternion whose norm is not 1 (to 1 %), and the units: the
accelerometer must read about 1 g at rest (between 0.8 and 1.2 g).
"""

import gzip
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import UserError

GRAVITY = 9.81  # m/s^2, the Crazyflie firmware's "1 g"
CLEARANCE = 0.1  # m above the resting height: airborne
REST_ROWS = 20  # fewest motors-off rows before takeoff to estimate the mocap-to-body tilt


@dataclass(frozen=True)
class ColumnMap:
    """Where each field of a flight log is, and its scale to SI units.

    Attributes
    ----------
    time : str
        Time column, seconds (any origin).
    position, velocity, rates : tuple of 3 str
        Motion capture position (m), velocity (m/s) and angular velocity (rad/s),
        world frame.
    attitude : tuple of 4 str
        Motion capture attitude quaternion (x, y, z, w), body to world.
    accel, gyro : tuple of 3 str
        IMU specific force (body frame) and angular rate (rad/s).
    pwm : tuple of str
        Motor duty cycles, one per rotor, in the order of the vehicle's rotors.
    battery : str
        Battery voltage, V.
    accel_scale : float
        Multiplies the accelerometer columns to m/s^2 (9.81 for a log in g).
    pwm_full_scale : float
        The PWM value of a 100 % duty cycle (65535 for the Crazyflie).
    rates_frame : {"world", "body"}
        The frame of the ``rates`` columns.
    """

    time: str
    position: tuple
    attitude: tuple
    velocity: tuple
    rates: tuple
    accel: tuple
    gyro: tuple
    pwm: tuple
    battery: str
    accel_scale: float = 1.0
    pwm_full_scale: float = 1.0
    rates_frame: str = "world"

    def columns(self):
        """Every column name the map reads, in field order."""
        names = [self.time, *self.position, *self.attitude, *self.velocity, *self.rates]
        return names + [*self.accel, *self.gyro, *self.pwm, self.battery]


NANOBENCH = ColumnMap(
    time="t",
    position=("px", "py", "pz"),
    attitude=("qx", "qy", "qz", "qw"),
    velocity=("vx", "vy", "vz"),
    rates=("wx_vicon", "wy_vicon", "wz_vicon"),
    accel=("imu_acc_x", "imu_acc_y", "imu_acc_z"),
    gyro=("imu_gyro_x", "imu_gyro_y", "imu_gyro_z"),
    pwm=("motor_motor_m1", "motor_motor_m2", "motor_motor_m3", "motor_motor_m4"),
    battery="pwr_pm_vbat",
    accel_scale=GRAVITY,
    pwm_full_scale=65535.0,
)
FORMATS = {"nanobench": NANOBENCH}


@dataclass
class FlightLog:
    """One real flight in SI units, rows on the log's time grid.

    Attributes
    ----------
    name : str
    time : ndarray (N,)
        Seconds from the log's first row.
    position, velocity : ndarray (N, 3)
        World frame, from motion capture.
    attitude : ndarray (N, 4)
        Body to world (x, y, z, w): the motion-capture attitude turned by ``tilt``, so
        that body z is the IMU's (and the thrust's) axis.
    body_rates : ndarray (N, 3)
        The body rates, rad/s: the gyroscope less its mean at rest before takeoff
        (motion capture differentiates the attitude and is noisier).
    mocap_rates : ndarray (N, 3)
        Motion-capture angular velocity in the body frame, rad/s.
    accel, gyro : ndarray (N, 3)
        IMU specific force (m/s^2) and rate (rad/s), body frame.
    pwm : ndarray (N, n)
        Duty cycles in [0, 1].
    battery_voltage : ndarray (N,)
    tilt : ndarray (3, 3)
        Rotation from the motion-capture body frame to the IMU's, found from the rest
        before takeoff (the identity without one).
    """

    name: str
    time: np.ndarray
    position: np.ndarray
    attitude: np.ndarray
    velocity: np.ndarray
    body_rates: np.ndarray
    accel: np.ndarray
    gyro: np.ndarray
    pwm: np.ndarray
    battery_voltage: np.ndarray
    mocap_rates: np.ndarray
    tilt: np.ndarray = field(default_factory=lambda: np.eye(3))

    def __len__(self):
        return len(self.time)

    @property
    def motors_on(self):
        """Rows with every motor's PWM above 0."""
        return np.all(self.pwm > 0.0, axis=1)

    @property
    def flying(self):
        """Rows with every motor on and the vehicle ``CLEARANCE`` above its resting height.

        Takeoff and touchdown are left out: the ground's contact forces (up to 10 g in
        the accelerometer at touchdown) are not part of the flight model.
        """
        ground = float(np.min(self.position[: max(1, self._rest_end()), 2]))
        return self.motors_on & (self.position[:, 2] > ground + CLEARANCE)

    def rotation_matrices(self):
        """R (N, 3, 3), body to world, of the attitude."""
        return rotation_matrices(self.attitude)

    def body_velocity(self):
        """R^T v (N, 3): the velocity in the body frame."""
        return np.einsum("nji,nj->ni", self.rotation_matrices(), self.velocity)

    def _rest_end(self):
        on = self.motors_on
        return int(np.argmax(on)) if on.any() else len(self)

    def decimated(self, every):
        """The log keeping every ``every``-th row (for quick fits)."""
        return self.rows(slice(None, None, int(every)))

    def rows(self, pick):
        """The log of the rows ``pick`` selects (a slice or an index array)."""
        fields = (
            "time",
            "position",
            "attitude",
            "velocity",
            "body_rates",
            "accel",
            "gyro",
            "pwm",
            "battery_voltage",
            "mocap_rates",
        )
        return FlightLog(self.name, **{k: getattr(self, k)[pick] for k in fields}, tilt=self.tilt)


def rotation_matrices(q):
    """Rotation matrices (N, 3, 3) of unit quaternions (N, 4) in (x, y, z, w) order."""
    x, y, z, w = (q[:, i] for i in range(4))
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=1),
        ],
        axis=1,
    )


def quaternions(R):
    """Unit quaternions (N, 4), (x, y, z, w) with w >= 0, of rotation matrices (N, 3, 3)."""
    from scipy.spatial.transform import Rotation

    q = Rotation.from_matrix(R).as_quat()
    return q * np.where(q[:, 3:4] < 0, -1.0, 1.0)


def _read_table(path):
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        raise UserError(f"{path}: no such flight log")
    try:
        opener = gzip.open if path.suffix == ".gz" else open
        with opener(path, "rt") as stream:
            return pd.read_csv(stream)
    except (OSError, UnicodeDecodeError, ValueError) as error:
        raise UserError(f"{path}: not a CSV flight log ({' '.join(str(error).split())})") from None


def _column(table, name, path):
    if name not in table.columns:
        raise UserError(f"{path}: column {name!r} missing")
    import pandas as pd

    values = table[name].to_numpy()
    numbers = pd.to_numeric(table[name], errors="coerce").to_numpy(dtype=float)
    bad = ~np.isfinite(numbers)
    if bad.any():
        row = int(np.argmax(bad))
        raise UserError(f"{path}: column {name!r}, row {row + 1}: {values[row]!r} is not a finite number")
    return numbers


def _columns(table, names, path):
    return np.stack([_column(table, name, path) for name in names], axis=1)


def _first(mask):
    return int(np.argmax(mask))


def read_log(path, columns=NANOBENCH, name=None):
    """Read and check one flight log.

    Parameters
    ----------
    path : path-like
        A CSV file, optionally gzipped (``.csv.gz``).
    columns : ColumnMap or str
        The format: a :class:`ColumnMap` or a key of :data:`FORMATS`.
    name : str, optional
        Default: the file name without its suffixes.

    Returns
    -------
    FlightLog

    Raises
    ------
    rotorfmu.errors.UserError
        On the first bad column or row (see the module text).
    """
    if isinstance(columns, str):
        if columns not in FORMATS:
            raise UserError(f"unknown log format {columns!r}; choose one of {', '.join(FORMATS)}")
        columns = FORMATS[columns]
    path = Path(path)
    table = _read_table(path)
    for column in columns.columns():
        if column not in table.columns:
            raise UserError(f"{path}: column {column!r} missing")
    if len(table) < 2:
        raise UserError(f"{path}: {len(table)} rows; a flight log needs at least 2")
    t = _column(table, columns.time, path)
    steps = np.diff(t)
    if np.any(steps <= 0):
        row = _first(steps <= 0) + 1
        raise UserError(f"{path}: column {columns.time!r}, row {row + 1}: time {t[row]!r} does not increase")
    raw_pwm = _columns(table, columns.pwm, path)
    bad = (raw_pwm < 0) | (raw_pwm > columns.pwm_full_scale)
    if bad.any():
        row, motor = np.argwhere(bad)[0]
        raise UserError(
            f"{path}: column {columns.pwm[motor]!r}, row {row + 1}: PWM {raw_pwm[row, motor]:g} "
            f"outside [0, {columns.pwm_full_scale:g}]"
        )
    battery = _column(table, columns.battery, path)
    bad = (battery <= 0) | (battery > 60)
    if bad.any():
        row = _first(bad)
        raise UserError(f"{path}: column {columns.battery!r}, row {row + 1}: {battery[row]:g} V outside (0, 60] V")
    q = _columns(table, columns.attitude, path)
    norm = np.linalg.norm(q, axis=1)
    bad = np.abs(norm - 1.0) > 0.01
    if bad.any():
        row = _first(bad)
        raise UserError(
            f"{path}: column {columns.attitude[0]!r}, row {row + 1}: attitude quaternion of norm {norm[row]:.4g}, not 1"
        )
    q = q / norm[:, None]
    accel = _columns(table, columns.accel, path) * columns.accel_scale
    pwm = raw_pwm / columns.pwm_full_scale
    rest = ~np.all(pwm > 0, axis=1)
    check = rest if rest.any() else np.ones(len(t), bool)
    level = float(np.median(np.linalg.norm(accel[check], axis=1))) / GRAVITY
    if not 0.8 <= level <= 1.2:
        raise UserError(
            f"{path}: column {columns.accel[2]!r}: the accelerometer reads {level:.3g} g at rest, not 1 g "
            f"(accel_scale = {columns.accel_scale:g} to m/s^2)"
        )
    R = rotation_matrices(q)
    rates = _columns(table, columns.rates, path)
    if columns.rates_frame == "world":
        rates = np.einsum("nji,nj->ni", R, rates)
    log = FlightLog(
        name=name or path.name.split(".")[0],
        time=t - t[0],
        position=_columns(table, columns.position, path),
        attitude=q,
        velocity=_columns(table, columns.velocity, path),
        body_rates=None,
        mocap_rates=rates,
        accel=accel,
        gyro=_columns(table, columns.gyro, path),
        pwm=pwm,
        battery_voltage=battery,
    )
    return align_to_imu(log)


def rest_tilt(log):
    """The rotation (3, 3) that takes the motion-capture body frame to the IMU's.

    Found from the rows at rest before takeoff (every motor off): there the
    accelerometer reads gravity, so the shortest rotation that turns the
    motion-capture "up" (R^T e3) onto the measured one is the tilt between the two
    frames; its heading part cannot be seen and is taken as 0. Without
    ``REST_ROWS`` such rows, the identity.
    """
    end = log._rest_end()
    if end < REST_ROWS:
        return np.eye(3)
    R = rotation_matrices(log.attitude[:end])
    up_mocap = np.einsum("nji,j->ni", R, np.array([0.0, 0.0, 1.0])).mean(axis=0)
    up_imu = log.accel[:end].mean(axis=0)
    a, b = up_mocap / np.linalg.norm(up_mocap), up_imu / np.linalg.norm(up_imu)
    axis = np.cross(a, b)
    s, c = np.linalg.norm(axis), float(a @ b)
    if s < 1e-12:
        return np.eye(3)
    k = axis / s
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * K + (1 - c) * K @ K  # Rodrigues: turns a onto b


def align_to_imu(log):
    """The log with its attitude and motion-capture rates in the IMU's frame (:func:`rest_tilt`).

    With T the tilt (v_imu = T v_mocap), the body-to-world rotation becomes R T^T.
    """
    T = rest_tilt(log)
    R = np.einsum("nij,kj->nik", rotation_matrices(log.attitude), T)
    log.attitude = quaternions(R)
    log.mocap_rates = log.mocap_rates @ T.T
    log.tilt = T
    end = log._rest_end()
    log.body_rates = log.gyro - (log.gyro[:end].mean(axis=0) if end > 0 else 0.0)
    return log


def read_logs(paths, columns=NANOBENCH):
    """:func:`read_log` of each path."""
    return [read_log(p, columns) for p in paths]
