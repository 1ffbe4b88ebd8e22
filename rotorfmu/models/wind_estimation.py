"""Wind estimation from navigation sensors: the model the wind UKF runs.

Filter state s = (v, wind): the world velocity and the world wind, 6 numbers. The
attitude q, body rates w and actual rotor speeds are taken as known inputs (mocap and
the motors). The process is the vehicle's own translational dynamics — the same
:func:`.multirotor.body_wrench` the simulation integrates, with parasitic drag c_D and
rotor drag k_d, k_z — and a random walk for the wind:

    v_{k+1}    = v_k + dt (g_W + R F_B(v_B, w, omega) / m),   v_B = R^T (v_k - wind_k)
    wind_{k+1} = wind_k + process noise

Measurements: the mocap velocity and the accelerometer's specific force at the centre
of mass, which sees the wind through the drag forces:

    z = (v,  F_B(v_B, w, omega) / m)

Because the rotor drag -omega_i diag(k_d, k_d, k_z) v_i is there, the wind is
observable even on a vehicle without parasitic drag (the Crazyflie).
"""

from . import ukf, vec3
from .linalg import diagonal
from .multirotor import body_wrench
from .rotation import rotation_matrix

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
    """

    def __init__(self, params, dt, Q_velocity=1e-4, Q_wind=2e-3, R_velocity=5e-5, R_accel=1e-4,
                 wind0=(0.0, 0.0, 0.0), P0_velocity=1e-2, P0_wind=4.0, alpha=0.1, beta=2.0, kappa=0.0):
        self.params = params
        self.dt = dt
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

    def _models(self, q, w, rotor_speeds):
        p, dt = self.params, self.dt
        R = rotation_matrix(q)

        def process(s):
            v_dot = velocity_derivative(p, R, s[0:3], s[3:6], w, rotor_speeds)
            return [s[0] + dt * v_dot[0], s[1] + dt * v_dot[1], s[2] + dt * v_dot[2], s[3], s[4], s[5]]

        def measure(s):
            return [s[0], s[1], s[2], *specific_force(p, R, s[0:3], s[3:6], w, rotor_speeds)]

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
        mean, cov, _ = ukf.update(self.sigma, self.mean, self.covariance, points, measure,
                                  [*velocity, *accel], self.R)
        if _finite(mean) and all(_finite(row) for row in cov):
            return mean, cov, repaired
        return list(self.mean), [list(row) for row in self.covariance], True

    def predict(self, mean, covariance, q, w, rotor_speeds):
        """Commit (mean, covariance) and propagate it over dt with the inputs held.

        Returns
        -------
        bool
            True when the covariance had to be repaired.
        """
        process, _ = self._models(q, w, rotor_speeds)
        m, P, _, repaired = ukf.predict(self.sigma, mean, covariance, process, self.Q)
        if _finite(m) and all(_finite(row) for row in P):
            self.mean, self.covariance = m, P
        else:
            self.mean, self.covariance, repaired = list(mean), [list(row) for row in covariance], True
        self.repairs += int(repaired)
        return repaired

    def step(self, q, w, rotor_speeds, velocity, accel):
        """Correct with the measurements at t_k, then predict to t_k + dt.

        Parameters
        ----------
        q, w : attitude quaternion and body rates (mocap)
        rotor_speeds : actual rotor speeds, rad/s
        velocity : mocap world velocity, m/s
        accel : accelerometer specific force, body axes, m/s^2

        Returns
        -------
        bool
            True when the covariance had to be repaired in this step.
        """
        mean, cov, repaired = self.corrected(q, w, rotor_speeds, velocity, accel)
        self.repairs += int(repaired)
        self.corrected_mean = mean
        return self.predict(mean, cov, q, w, rotor_speeds) or repaired


def _finite(values):
    return all(v == v and abs(v) != float("inf") for v in values)
