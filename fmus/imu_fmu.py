"""IMU FMU: accelerometer (specific force) and gyroscope with noise and bias walk.

The equations are ``rotorfmu_models.imu``: the lever arm p_BS and the mounting rotation
R_BS are applied in the body frame, to both sensors (RotorPy mixes frames and does
not rotate the gyro). The IMU samples at ``sampling_rate``
(``rotorfmu_fmu_runtime.sampling``): at a communication point that takes a sample,
each bias walks once per sample that fell due and one white-noise vector is drawn
per sensor; the outputs are then recomputed from the current inputs plus that stored
noise whenever the inputs change, and hold until the next sample. With a seeded
``random.Random`` stream of its own (``rotorfmu_fmu_runtime.noise``) whose state is
part of the FMU state. See fmus/README.md.
"""

from rotorfmu_fmu_runtime import INPUT, OUTPUT, PARAMETER, TableSlave, integer, matrix, real, vector
from rotorfmu_fmu_runtime.noise import generator, get_state, set_state
from rotorfmu_fmu_runtime.sampling import SampleClock
from rotorfmu_models import checks
from rotorfmu_models.imu import angular_rate, bias_walk, noisy, specific_force, white_noise_sigma

ORTHONORMAL_TOLERANCE = 1e-6
ACCEL_INPUTS = ("q", "w", "v_dot", "w_dot")


def check_rotation(name, flat):
    """Require a proper rotation matrix (R^T R = I within tolerance, det = +1), given row by row."""
    R = [flat[0:3], flat[3:6], flat[6:9]]
    for i, c in enumerate(flat):
        checks.finite(f"{name}[{i // 3 + 1},{i % 3 + 1}]", c)
    worst = max(
        abs(sum(R[k][i] * R[k][j] for k in range(3)) - (1.0 if i == j else 0.0)) for i in range(3) for j in range(3)
    )
    det = (
        R[0][0] * (R[1][1] * R[2][2] - R[1][2] * R[2][1])
        - R[0][1] * (R[1][0] * R[2][2] - R[1][2] * R[2][0])
        + R[0][2] * (R[1][0] * R[2][1] - R[1][1] * R[2][0])
    )
    if worst > ORTHONORMAL_TOLERANCE or det < 0:
        raise checks.ParameterError(
            name,
            R,
            f"{name} is a rotation matrix (|{name}^T {name} - I| <= "
            f"{ORTHONORMAL_TOLERANCE:g}, det = +1; here {worst:.3g} and {det:.6g})",
        )
    return R


class IMU(TableSlave):
    """Accelerometer and gyroscope at a lever arm, sampled, with white noise and bias walk."""

    description = (
        "IMU: specific force and body rate in the sensor frame (mounting rotation and lever arm "
        "applied consistently), white noise, bias random walk, own sampling rate, seeded"
    )

    VARIABLES = [
        real("sampling_rate", PARAMETER, "samples per second", "Hz", start=100.0, above=0.0),
        *vector(
            real,
            "accel_noise_density",
            3,
            PARAMETER,
            "accelerometer white-noise density",
            "m/(s2.sqrt(Hz))",
            start=0.038**2,
            min=0.0,
        ),
        *vector(
            real,
            "accel_random_walk",
            3,
            PARAMETER,
            "accelerometer bias random-walk density",
            "m/(s3.sqrt(Hz))",
            start=0.0,
            min=0.0,
        ),
        *vector(real, "accel_bias0", 3, PARAMETER, "accelerometer bias at t0", "m/s2", start=0.0),
        *vector(
            real,
            "gyro_noise_density",
            3,
            PARAMETER,
            "gyroscope white-noise density",
            "rad/(s.sqrt(Hz))",
            start=0.01**2,
            min=0.0,
        ),
        *vector(
            real,
            "gyro_random_walk",
            3,
            PARAMETER,
            "gyroscope bias random-walk density",
            "rad/(s2.sqrt(Hz))",
            start=0.0,
            min=0.0,
        ),
        *vector(real, "gyro_bias0", 3, PARAMETER, "gyroscope bias at t0", "rad/s", start=0.0),
        *matrix(
            real,
            "R_BS",
            3,
            3,
            PARAMETER,
            "sensor axes in body coordinates (columns)",
            "1",
            start=[(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)],
        ),
        *vector(real, "p_BS", 3, PARAMETER, "sensor position in the body frame", "m", start=0.0),
        *vector(real, "gravity", 3, PARAMETER, "gravity, world", "m/s2", start=[0.0, 0.0, -9.81]),
        integer("seed", PARAMETER, "seed of the noise generator", start=0),
        *vector(
            real, "q", 4, INPUT, "attitude quaternion (qx, qy, qz, qw), body to world", "1", start=[0.0, 0.0, 0.0, 1.0]
        ),
        *vector(real, "w", 3, INPUT, "body rates", "rad/s"),
        *vector(real, "v_dot", 3, INPUT, "acceleration of the centre of mass, world", "m/s2"),
        *vector(real, "w_dot", 3, INPUT, "angular acceleration, body", "rad/s2"),
        *vector(real, "accel", 3, OUTPUT, "accelerometer: specific force, sensor frame", "m/s2", depends=ACCEL_INPUTS),
        *vector(real, "gyro", 3, OUTPUT, "gyroscope: body rate, sensor frame", "rad/s", depends=("w",)),
        *vector(
            real,
            "accel_true",
            3,
            OUTPUT,
            "specific force without noise and bias, sensor frame",
            "m/s2",
            depends=ACCEL_INPUTS,
        ),
        *vector(
            real, "gyro_true", 3, OUTPUT, "body rate without noise and bias, sensor frame", "rad/s", depends=("w",)
        ),
    ]

    def check_parameters(self):
        self.check_each(checks.finite, "accel_bias0", "gyro_bias0", "p_BS", "gravity")
        check_rotation("R_BS", self.value("R_BS"))

    def prepare(self):
        v = self.value
        rate = v("sampling_rate")
        self.rate = rate
        self.R_BS = check_rotation("R_BS", v("R_BS"))
        self.p_BS = tuple(v("p_BS"))
        self.gravity = tuple(v("gravity"))
        self.sigma_a = [white_noise_sigma(d, rate) for d in v("accel_noise_density")]
        self.sigma_g = [white_noise_sigma(d, rate) for d in v("gyro_noise_density")]
        self.walk_a, self.walk_g = v("accel_random_walk"), v("gyro_random_walk")
        self.rng = generator("IMU", v("seed"))
        self.clock = SampleClock(self.start_time, rate)
        s = self.slots
        self.s_in = [s[name] for name in ACCEL_INPUTS]
        self.s_out = [s[name] for name in ("accel", "gyro", "accel_true", "gyro_true")]

    def _gauss(self):
        return self.rng.gauss(0.0, 1.0)

    def _draw(self):
        self.noise = [self._gauss() for _ in range(6)]

    def start(self):
        self.bias_a, self.bias_g = tuple(self.value("accel_bias0")), tuple(self.value("gyro_bias0"))
        self.clock.start()
        self._draw()

    def step(self, t, h):
        if self.clock.live:
            self.update_outputs()  # the sample of t, from the inputs of t, holds until the next one
        new = self.clock.due(t + h)
        for _ in range(new):
            self.bias_a = bias_walk(self.bias_a, self.walk_a, self.rate, self._gauss)
            self.bias_g = bias_walk(self.bias_g, self.walk_g, self.rate, self._gauss)
        if new:
            self._draw()

    def update_outputs(self):
        if not self.clock.live:
            return
        values = self.values
        q, w, v_dot, w_dot = (values[s] for s in self.s_in)
        a_true = specific_force(q, w, v_dot, w_dot, self.p_BS, self.R_BS, self.gravity)
        g_true = angular_rate(w, self.R_BS)
        n = iter(self.noise).__next__
        s_accel, s_gyro, s_accel_true, s_gyro_true = self.s_out
        values[s_accel] = noisy(a_true, self.bias_a, self.sigma_a, n)
        values[s_gyro] = noisy(g_true, self.bias_g, self.sigma_g, n)
        values[s_accel_true] = a_true
        values[s_gyro_true] = g_true

    def internal_state(self):
        return {
            "rng": get_state(self.rng),
            "clock": self.clock.state(),
            "noise": list(self.noise),
            "bias": [list(self.bias_a), list(self.bias_g)],
        }

    def restore_internal_state(self, data):
        set_state(self.rng, data["rng"])
        self.clock.restore(data["clock"])
        self.noise = list(data["noise"])
        self.bias_a, self.bias_g = (tuple(b) for b in data["bias"])
