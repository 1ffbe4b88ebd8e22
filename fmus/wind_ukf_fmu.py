"""WindUKF FMU: an unscented Kalman filter for the wind, on the vehicle's own drag model.

Filter state (v, wind) in the world frame (``rotorfmu_models.wind_estimation``). The
filter samples by time at ``sampling_rate`` (``rotorfmu_fmu_runtime.sampling``): at a
communication point t_k that takes a sample the outputs are the estimate corrected with
the measurements at t_k — the mocap velocity and the accelerometer — a direct
feedthrough of the inputs; doStep latches that correction, and the doStep that reaches
the next point taking a sample predicts it over the samples between them (n / f_s) with
the attitude, body rates of t_k held and the rotor speeds following the motors'
first-order response from ``rotor_speeds`` and ``rotor_speeds_dot`` (time constant
``tau_m``; 0 holds them). Between samples the outputs hold; a step far below the sample
period (a host's 1.7e-13 s final step) neither corrects nor predicts.
A covariance that does not factor is repaired by diagonal loading with a logged warning;
a non-finite update is rejected (warning), so no NaN ever leaves the FMU. Outputs:
``wind_estimate[3]``, ``filter_state[6]``, the covariance diagonal ``covariance[6]`` and
the full ``covariance_matrix[i,j]``. See fmus/README.md.
"""

from pythonfmu.enums import Fmi2Status

from rotorfmu_fmu_runtime import INPUT, OUTPUT, PARAMETER, TableSlave, matrix, real, vector
from rotorfmu_fmu_runtime.sampling import SampleClock
from rotorfmu_fmu_runtime.slots import MAX_ROTORS
from rotorfmu_fmu_runtime.vehicle import check_drag, check_vehicle, drag_variables, multirotor_params, vehicle_variables
from rotorfmu_models import checks
from rotorfmu_models.wind_estimation import TUNING as DEFAULT_TUNING
from rotorfmu_models.wind_estimation import WindUKF as WindFilter

MEASUREMENTS = ("q", "w", "v", "accel", "rotor_speeds")
TUNING = ("Q_velocity", "Q_wind", "R_velocity", "R_accel", "P0_velocity", "P0_wind")


class WindUKF(TableSlave):
    """Wind estimator: UKF on (v, wind) with parasitic and rotor drag in its process model."""

    description = (
        "Unscented Kalman filter for the world wind from mocap velocity, attitude and rates, "
        "the accelerometer and the rotor speeds, on the vehicle's drag model (c_D, k_d, k_z, k_h)"
    )

    VARIABLES = [
        *vehicle_variables(),
        *drag_variables(" (as the filter believes)"),
        real(
            "tau_m",
            PARAMETER,
            "motor time constant for the rotor speeds inside a prediction step (0: held)",
            "s",
            start=0.0,
            min=0.0,
        ),
        real(
            "Q_velocity",
            PARAMETER,
            "process noise variance per step, each velocity component",
            "m2/s2",
            start=DEFAULT_TUNING["Q_velocity"],
            above=0.0,
        ),
        real(
            "Q_wind",
            PARAMETER,
            "process noise variance per step, each wind component",
            "m2/s2",
            start=DEFAULT_TUNING["Q_wind"],
            above=0.0,
        ),
        real(
            "R_velocity",
            PARAMETER,
            "measurement noise variance, mocap velocity",
            "m2/s2",
            start=DEFAULT_TUNING["R_velocity"],
            above=0.0,
        ),
        real(
            "R_accel",
            PARAMETER,
            "measurement noise variance, accelerometer",
            "m2/s4",
            start=DEFAULT_TUNING["R_accel"],
            above=0.0,
        ),
        *vector(real, "wind0", 3, PARAMETER, "initial wind estimate, world", "m/s", start=0.0),
        real(
            "P0_velocity",
            PARAMETER,
            "initial variance of each velocity component",
            "m2/s2",
            start=DEFAULT_TUNING["P0_velocity"],
            above=0.0,
        ),
        real(
            "P0_wind",
            PARAMETER,
            "initial variance of each wind component",
            "m2/s2",
            start=DEFAULT_TUNING["P0_wind"],
            above=0.0,
        ),
        real("alpha", PARAMETER, "sigma-point spread", "1", start=DEFAULT_TUNING["alpha"], above=0.0),
        real("beta", PARAMETER, "prior-distribution parameter (2 for Gaussian)", "1", start=DEFAULT_TUNING["beta"]),
        real("kappa", PARAMETER, "secondary sigma-point spread", "1", start=DEFAULT_TUNING["kappa"]),
        real("sampling_rate", PARAMETER, "filter samples per second", "Hz", start=100.0, above=0.0),
        *vector(real, "q", 4, INPUT, "attitude quaternion (qx, qy, qz, qw), measured", "1", start=[0.0, 0.0, 0.0, 1.0]),
        *vector(real, "w", 3, INPUT, "body rates, measured", "rad/s"),
        *vector(real, "v", 3, INPUT, "velocity, world, measured", "m/s"),
        *vector(real, "accel", 3, INPUT, "accelerometer specific force, body axes", "m/s2", start=[0.0, 0.0, 9.81]),
        *vector(real, "rotor_speeds", MAX_ROTORS, INPUT, "actual rotor speed", "rad/s"),
        *vector(real, "rotor_speeds_dot", MAX_ROTORS, INPUT, "rotor acceleration (the prediction only)", "rad/s2"),
        *vector(real, "wind_estimate", 3, OUTPUT, "estimated wind, world", "m/s", depends=MEASUREMENTS),
        *vector(real, "filter_state", 6, OUTPUT, "filter state (v, wind), world", "m/s", depends=MEASUREMENTS),
        *vector(real, "covariance", 6, OUTPUT, "diagonal of the filter covariance", "m2/s2", depends=MEASUREMENTS),
        *matrix(
            real, "covariance_matrix", 6, 6, OUTPUT, "filter covariance of (v, wind)", "m2/s2", depends=MEASUREMENTS
        ),
    ]

    def check_parameters(self):
        check_vehicle(self.value)
        check_drag(self.value)
        self.check_each(checks.finite, "wind0")
        checks.finite("beta", self.value("beta"))
        n = 6
        if self.value("alpha") ** 2 * (n + self.value("kappa")) <= 0:
            raise checks.ParameterError("kappa", self.value("kappa"), "alpha^2 (6 + kappa) > 0")

    def prepare(self):
        self.params = multirotor_params(self.value)
        n = self.n = self.params.num_rotors
        s = self.slots
        self.s_in = [s[name] for name in ("q", "w", "v", "accel")]
        first = s["rotor_speeds"].start
        self.s_speeds = slice(first, first + n)
        first = s["rotor_speeds_dot"].start
        self.s_speeds_dot = slice(first, first + n)
        self.s_wind, self.s_state, self.s_cov = s["wind_estimate"], s["filter_state"], s["covariance"]
        self.s_matrix = s["covariance_matrix"]
        self.posterior = None
        self.rate = self.value("sampling_rate")
        self.clock = SampleClock(self.start_time, self.rate)
        self.sample = None  # the latched correction and the rotor accelerations of its point

    def start(self):
        v = self.value
        self.filter = WindFilter(
            self.params,
            dt=0.01,
            Q_velocity=v("Q_velocity"),
            Q_wind=v("Q_wind"),
            R_velocity=v("R_velocity"),
            R_accel=v("R_accel"),
            wind0=v("wind0"),
            P0_velocity=v("P0_velocity"),
            P0_wind=v("P0_wind"),
            alpha=v("alpha"),
            beta=v("beta"),
            kappa=v("kappa"),
            tau_m=v("tau_m"),
        )
        self.clock.start()
        self.sample = None

    def _measurements(self):
        values = self.values
        return [values[s] for s in self.s_in] + [values[self.s_speeds]]

    def update_outputs(self):
        if not self.clock.live:
            return
        q, w, velocity, accel, speeds = measurements = self._measurements()
        mean, cov, repaired = self.filter.corrected(q, w, speeds, velocity, accel)
        if repaired:
            self.log(
                "WindUKF: covariance repaired or a non-finite update rejected in the correction", Fmi2Status.warning
            )
        self.posterior = (measurements, mean, cov)
        values = self.values
        values[self.s_state] = mean
        values[self.s_wind] = mean[3:6]
        values[self.s_cov] = [cov[i][i] for i in range(6)]
        values[self.s_matrix] = [c for row in cov for c in row]

    def step(self, t, h):
        if self.clock.live:
            if self.posterior is None or self.posterior[0] != self._measurements():
                self.update_outputs()
            self.sample = (self.posterior, list(self.values[self.s_speeds_dot]))
            self.posterior = None
        samples = self.clock.due(t + h)
        if samples and self.sample is not None:
            ((q, w, _, _, speeds), mean, cov), speeds_dot = self.sample
            self.filter.dt = samples / self.rate
            if self.filter.predict(mean, cov, q, w, speeds, speeds_dot):
                self.log(f"WindUKF: covariance repaired in the prediction at t = {t!r}", Fmi2Status.warning)
            self.sample = None

    def internal_state(self):
        return {
            "mean": self.filter.mean,
            "covariance": self.filter.covariance,
            "repairs": self.filter.repairs,
            "clock": self.clock.state(),
            "sample": self.sample,
        }

    def restore_internal_state(self, data):
        self.start()
        self.filter.mean = list(data["mean"])
        self.filter.covariance = [list(row) for row in data["covariance"]]
        self.filter.repairs = data["repairs"]
        self.clock.restore(data["clock"])
        self.sample = data["sample"]
