"""Wind estimation from navigation sensors: the model the wind UKF runs.

Filter state s = (v, wind): the world velocity and the world wind, 6 numbers. The
attitude q, body rates w and actual rotor speeds are taken as known inputs (mocap and
the motors). The process is the vehicle's own translational dynamics — the same
:func:`.multirotor.body_wrench` the simulation integrates, with parasitic drag c_D and
rotor drag k_d, k_z — and a random walk for the wind:

    v_{k+1}    = v_k + dt (g_W + R F_B(v_B, w, omega) / m),   v_B = R^T (v_k - wind_k)
    wind_{k+1} = wind_k + process noise

In the prediction F_B is averaged over the step with the rotor speeds following the
motors' first-order response from omega_k and d omega/dt_k (time constant tau_m),
omega_i(s) = omega_i + tau_m omega_i' (1 - exp(-s / tau_m)): the means of omega_i and
omega_i^2 over the step replace omega_i and omega_i^2 (:func:`step_averaged_speeds`).
A motor swinging to its limit within a step then does not read as a wind gust.

Measurements: the mocap velocity and the accelerometer's specific force at the centre
of mass, which sees the wind through the drag forces:

    z = (v,  F_B(v_B, w, omega) / m)

Because the rotor drag -omega_i diag(k_d, k_d, k_z) v_i is there, the wind is
observable even on a vehicle without parasitic drag (the Crazyflie).

Within one step q, w and the rotor speeds are held, so the body force is a fixed
quadratic in the body airspeed; :class:`HeldInputForce` gathers its coefficients once
per step (the same sums as :func:`.multirotor.body_wrench`, regrouped), and the 2 x 13
sigma points of a step each cost a handful of multiplications.
"""

import math
from numbers import Real

from . import ukf, vec3
from .linalg import diagonal
from .multirotor import body_wrench
from .rotation import rotation_matrix
from .scalar import exp, sqrt

#: The filter's tuning, chosen on seeds 1000 + i (Hummingbird) before the evaluation seeds were
#: looked at (rotorfmu/estimation/README.md): the defaults of :class:`WindUKF`, of the WindUKF
#: FMU and of ``rotorfmu.estimators.WindUKF``, and the wind study's tuning.
TUNING = {
    "Q_velocity": 1e-4,
    "Q_wind": 2e-3,
    "R_velocity": 5e-5,
    "R_accel": 1e-4,
    "P0_velocity": 1e-2,
    "P0_wind": 4.0,
    "alpha": 0.1,
    "beta": 2.0,
    "kappa": 0.0,
}

STATE_SIZE = 6
MEASUREMENT_SIZE = 6


def velocity_derivative(p, R, v, wind, w, rotor_speeds):
    """dv/dt of the vehicle for a rotation matrix R (world velocity and wind)."""
    body_airspeed = vec3.transpose_matvec(R, vec3.sub(v, wind))
    force_body, _ = body_wrench(p, w, rotor_speeds, body_airspeed)
    force_world = vec3.matvec(R, force_body)
    return tuple((g + f) / p.mass for g, f in zip(p.weight, force_world))


def specific_force(p, R, v, wind, w, rotor_speeds):
    """The accelerometer reading at the centre of mass, body axes: F_B / m."""
    body_airspeed = vec3.transpose_matvec(R, vec3.sub(v, wind))
    force_body, _ = body_wrench(p, w, rotor_speeds, body_airspeed)
    return tuple(f / p.mass for f in force_body)


def step_averaged_speeds(rotor_speeds, rotor_speeds_dot, tau_m, h):
    """Means over [0, h] of omega_i(s) and omega_i(s)^2 under the first-order motor response.

    omega_i(s) = omega_i + a_i E(s), a_i = tau_m omega_i', E(s) = 1 - exp(-s / tau_m):
    mean E = 1 - r (1 - e^-h/tau), mean E^2 = 1 - 2 r (1 - e^-h/tau) + r/2 (1 - e^-2h/tau),
    r = tau_m / h. With no derivatives or tau_m = 0 the speeds are held. On casadi
    symbols tau_m and h are taken to be > 0 (the caller picks the held speeds otherwise).

    Returns
    -------
    means, mean_squares : lists
    """
    numbers = isinstance(tau_m, Real) and isinstance(h, Real)
    if rotor_speeds_dot is None or (numbers and not (tau_m > 0 and h > 0)):
        return list(rotor_speeds), [omega * omega for omega in rotor_speeds]
    r = tau_m / h
    decay = 1.0 - exp(-h / tau_m)
    e1 = 1.0 - r * decay
    e2 = 1.0 - 2.0 * r * decay + 0.5 * r * (1.0 - exp(-2.0 * h / tau_m))
    means, squares = [], []
    for omega, omega_dot in zip(rotor_speeds, rotor_speeds_dot):
        a = tau_m * omega_dot
        means.append(omega + a * e1)
        squares.append(omega * omega + 2.0 * omega * a * e1 + a * a * e2)
    return means, squares


class HeldInputForce:
    """F_B(v_B) / m for body rates and rotor speeds held: body_wrench's force, regrouped.

    With c_i = w x r_i, S = sum omega_i and n rotors:

        F_x / m = -k_d (S v_x + sum omega_i c_ix) / m - |v_B| c_Dx v_x / m
        F_y / m = -k_d (S v_y + sum omega_i c_iy) / m - |v_B| c_Dy v_y / m
        F_z / m = (sum k_eta omega_i^2 - k_z (S v_z + sum omega_i c_iz)
                   + k_h sum ((v_x + c_ix)^2 + (v_y + c_iy)^2)) / m - |v_B| c_Dz v_z / m

    ``squares`` (optional) replaces omega_i^2 in the thrust (a step's mean square).
    """

    def __init__(self, p, w, rotor_speeds, squares=None):
        inv_m = 1.0 / p.mass
        thrust = total = sx = sy = sz = cx = cy = cc = 0.0
        if squares is None:
            squares = [omega * omega for omega in rotor_speeds]
        for r, omega, square in zip(p.rotor_positions, rotor_speeds, squares):
            c = vec3.cross(w, r)
            thrust += p.k_eta * square
            total += omega
            sx += omega * c[0]
            sy += omega * c[1]
            sz += omega * c[2]
            cx += c[0]
            cy += c[1]
            cc += c[0] * c[0] + c[1] * c[1]
        self.aero = p.aero
        if not p.aero:
            self.f0 = (0.0, 0.0, thrust * inv_m)
            return
        self.f0 = (-p.k_d * sx * inv_m, -p.k_d * sy * inv_m, (thrust - p.k_z * sz + p.k_h * cc) * inv_m)
        self.linear = (-p.k_d * total * inv_m, -p.k_d * total * inv_m, -p.k_z * total * inv_m)
        self.lift = (p.k_h * p.num_rotors * inv_m, 2.0 * p.k_h * cx * inv_m, 2.0 * p.k_h * cy * inv_m)
        self.c_D = tuple(c * inv_m for c in p.c_D)

    def __call__(self, vx, vy, vz):
        """(F_x, F_y, F_z) / m at the body airspeed (vx, vy, vz), m/s^2."""
        if not self.aero:
            return self.f0
        f0, k, (kh, khx, khy), c_D = self.f0, self.linear, self.lift, self.c_D
        speed = sqrt(vx * vx + vy * vy + vz * vz)
        return (
            f0[0] + (k[0] - speed * c_D[0]) * vx,
            f0[1] + (k[1] - speed * c_D[1]) * vy,
            f0[2] + (k[2] - speed * c_D[2]) * vz + kh * (vx * vx + vy * vy) + khx * vx + khy * vy,
        )


class WindUKF:
    """Unscented Kalman filter for (v, wind) with the vehicle's drag model.

    Parameters
    ----------
    params : MultirotorParams
        The vehicle as the filter believes it to be (e.g. with calibrated drag).
    dt : float
        Filter period, s.
    Q_velocity, Q_wind : float
        Process noise variances per step for each velocity and wind component.
    R_velocity, R_accel : float
        Measurement noise variances of the mocap velocity and the accelerometer.
    wind0 : 3-sequence
        Initial wind estimate, m/s; P0_wind its variance.
    alpha, beta, kappa : float
        Sigma-point spread parameters.
    tau_m : float
        Motor time constant, s, for the rotor speeds inside a prediction step (0: held).
    """

    def __init__(
        self,
        params,
        dt,
        Q_velocity=TUNING["Q_velocity"],
        Q_wind=TUNING["Q_wind"],
        R_velocity=TUNING["R_velocity"],
        R_accel=TUNING["R_accel"],
        wind0=(0.0, 0.0, 0.0),
        P0_velocity=TUNING["P0_velocity"],
        P0_wind=TUNING["P0_wind"],
        alpha=TUNING["alpha"],
        beta=TUNING["beta"],
        kappa=TUNING["kappa"],
        tau_m=0.0,
    ):
        self.params = params
        self.dt = dt
        self.tau_m = float(tau_m)
        self.sigma = ukf.SigmaPoints(STATE_SIZE, alpha, beta, kappa)
        self.Q = diagonal([Q_velocity] * 3 + [Q_wind] * 3)
        self.R = diagonal([R_velocity] * 3 + [R_accel] * 3)
        self.mean = [0.0, 0.0, 0.0] + [float(c) for c in wind0]
        self.covariance = diagonal([P0_velocity] * 3 + [P0_wind] * 3)
        self.repairs = 0

    @property
    def wind(self):
        """The wind estimate (world frame), m/s."""
        return tuple(self.mean[3:6])

    @property
    def variances(self):
        """The covariance diagonal (v then wind)."""
        return [self.covariance[i][i] for i in range(STATE_SIZE)]

    def _models(self, q, w, rotor_speeds, rotor_speeds_dot=None):
        dt = self.dt
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rotation_matrix(q)
        force = HeldInputForce(self.params, w, rotor_speeds)
        if rotor_speeds_dot is None:
            step_force = force
        else:
            step_force = HeldInputForce(
                self.params, w, *step_averaged_speeds(rotor_speeds, rotor_speeds_dot, self.tau_m, dt)
            )
        gx, gy, gz = (g / self.params.mass for g in self.params.weight)

        def body_airspeed(s):
            ax, ay, az = s[0] - s[3], s[1] - s[4], s[2] - s[5]
            return r00 * ax + r10 * ay + r20 * az, r01 * ax + r11 * ay + r21 * az, r02 * ax + r12 * ay + r22 * az

        def process(s):
            fx, fy, fz = step_force(*body_airspeed(s))
            return [
                s[0] + dt * (gx + r00 * fx + r01 * fy + r02 * fz),
                s[1] + dt * (gy + r10 * fx + r11 * fy + r12 * fz),
                s[2] + dt * (gz + r20 * fx + r21 * fy + r22 * fz),
                s[3],
                s[4],
                s[5],
            ]

        def measure(s):
            return [s[0], s[1], s[2], *force(*body_airspeed(s))]

        return process, measure

    def corrected(self, q, w, rotor_speeds, velocity, accel):
        """The estimate after the measurements at this instant, without committing it.

        Returns
        -------
        mean, covariance, repaired
            ``repaired`` is True when the covariance had to be repaired or the update
            was rejected for a non-finite result (the prior is then returned).
        """
        _, measure = self._models(q, w, rotor_speeds)
        points, repaired = self.sigma.points(self.mean, self.covariance)
        mean, cov, _ = ukf.update(self.sigma, self.mean, self.covariance, points, measure, [*velocity, *accel], self.R)
        if _finite(mean) and all(_finite(row) for row in cov):
            return mean, cov, repaired
        return list(self.mean), [list(row) for row in self.covariance], True

    def predict(self, mean, covariance, q, w, rotor_speeds, rotor_speeds_dot=None):
        """Commit (mean, covariance) and propagate it over dt.

        q and w are held; the rotor speeds follow the motor response from
        ``rotor_speeds_dot`` (:func:`step_averaged_speeds`), or are held without it.

        Returns
        -------
        bool
            True when the covariance had to be repaired.
        """
        process, _ = self._models(q, w, rotor_speeds, rotor_speeds_dot)
        m, P, _, repaired = ukf.predict(self.sigma, mean, covariance, process, self.Q)
        if _finite(m) and all(_finite(row) for row in P):
            self.mean, self.covariance = m, P
        else:
            self.mean, self.covariance, repaired = list(mean), [list(row) for row in covariance], True
        self.repairs += int(repaired)
        return repaired

    def step(self, q, w, rotor_speeds, velocity, accel, rotor_speeds_dot=None):
        """Correct with the measurements at t_k, then predict to t_k + dt.

        Parameters
        ----------
        q, w : attitude quaternion and body rates (mocap)
        rotor_speeds : actual rotor speeds, rad/s
        velocity : mocap world velocity, m/s
        accel : accelerometer specific force, body axes, m/s^2
        rotor_speeds_dot : rotor accelerations, rad/s^2, optional

        Returns
        -------
        bool
            True when the covariance had to be repaired in this step.
        """
        mean, cov, repaired = self.corrected(q, w, rotor_speeds, velocity, accel)
        self.repairs += int(repaired)
        self.corrected_mean = mean
        return self.predict(mean, cov, q, w, rotor_speeds, rotor_speeds_dot) or repaired


def _finite(values):
    return all(map(math.isfinite, values))
