"""Mocap FMU: motion capture of position, velocity, attitude and body rates, with noise.

The equations are ``rotorfmu_models.mocap`` (RotorPy's ``MotionCapture``): additive
white noise of density N scaled by sqrt(f_s / 2), the attitude perturbed by a small
random body-frame rotation, and optional velocity and rate spikes. Sampling as the
IMU (``rotorfmu_fmu_runtime.sampling``): noise and spikes are drawn once per sample,
the outputs follow the inputs plus that stored noise and hold between samples.
A seeded stream of its own (``rotorfmu_fmu_runtime.noise``), its state part of the
FMU state. See fmus/README.md.
"""

from rotorfmu_fmu_runtime import INPUT, OUTPUT, PARAMETER, TableSlave, boolean, integer, real, vector
from rotorfmu_fmu_runtime.noise import generator, get_state, set_state
from rotorfmu_fmu_runtime.sampling import SampleClock
from rotorfmu_models.imu import white_noise_sigma
from rotorfmu_models.mocap import perturb_attitude, spike

DENSITIES = ("pos_noise_density", "vel_noise_density", "att_noise_density", "rate_noise_density")


class Mocap(TableSlave):
    """Noisy external measurement of the full rigid-body state."""

    description = (
        "Motion capture: position, velocity, attitude and body rates with white noise and "
        "optional spikes (RotorPy 3.0.0's MotionCapture), own sampling rate, seeded"
    )

    VARIABLES = [
        real("sampling_rate", PARAMETER, "samples per second", "Hz", start=100.0, above=0.0),
        *vector(real, "pos_noise_density", 3, PARAMETER, "position noise density", "m/sqrt(Hz)", start=0.0005, min=0.0),
        *vector(
            real, "vel_noise_density", 3, PARAMETER, "velocity noise density", "m/(s.sqrt(Hz))", start=0.0010, min=0.0
        ),
        *vector(
            real,
            "att_noise_density",
            3,
            PARAMETER,
            "attitude noise density (body rotation vector)",
            "rad/sqrt(Hz)",
            start=0.0005,
            min=0.0,
        ),
        *vector(
            real,
            "rate_noise_density",
            3,
            PARAMETER,
            "body-rate noise density",
            "rad/(s.sqrt(Hz))",
            start=0.0005,
            min=0.0,
        ),
        boolean("with_artifacts", PARAMETER, "add occasional velocity and rate spikes", start=False),
        real(
            "vel_artifact_prob",
            PARAMETER,
            "probability of a velocity spike per sample",
            "1",
            start=0.001,
            min=0.0,
            max=1.0,
        ),
        real("vel_artifact_max", PARAMETER, "largest velocity spike per axis", "m/s", start=5.0, min=0.0),
        real(
            "rate_artifact_prob",
            PARAMETER,
            "probability of a rate spike per sample",
            "1",
            start=0.0002,
            min=0.0,
            max=1.0,
        ),
        real("rate_artifact_max", PARAMETER, "largest rate spike per axis", "rad/s", start=1.0, min=0.0),
        integer("seed", PARAMETER, "seed of the noise generator", start=0),
        *vector(real, "x", 3, INPUT, "position, world", "m"),
        *vector(real, "v", 3, INPUT, "velocity, world", "m/s"),
        *vector(
            real, "q", 4, INPUT, "attitude quaternion (qx, qy, qz, qw), body to world", "1", start=[0.0, 0.0, 0.0, 1.0]
        ),
        *vector(real, "w", 3, INPUT, "body rates", "rad/s"),
        *vector(real, "x_measured", 3, OUTPUT, "measured position, world", "m", depends=("x",)),
        *vector(real, "v_measured", 3, OUTPUT, "measured velocity, world", "m/s", depends=("v",)),
        *vector(
            real,
            "q_measured",
            4,
            OUTPUT,
            "measured attitude (qx, qy, qz, qw), qw >= 0",
            "1",
            depends=("q",),
            start=[0.0, 0.0, 0.0, 1.0],
        ),
        *vector(real, "w_measured", 3, OUTPUT, "measured body rates", "rad/s", depends=("w",)),
    ]

    def prepare(self):
        v = self.value
        rate = v("sampling_rate")
        self.sigma = [[white_noise_sigma(d, rate) for d in v(name)] for name in DENSITIES]
        self.artifacts = v("with_artifacts")
        self.rng = generator("Mocap", v("seed"))
        self.clock = SampleClock(self.start_time, rate)
        s = self.slots
        self.s_in = [s[name] for name in ("x", "v", "q", "w")]
        self.s_out = [s[name] for name in ("x_measured", "v_measured", "q_measured", "w_measured")]

    def _draw(self):
        gauss = self.rng.gauss
        self.noise = [gauss(0.0, 1.0) for _ in range(12)]
        if self.artifacts:
            v = self.value
            self.spikes = [
                list(spike(v("vel_artifact_prob"), v("vel_artifact_max"), self.rng.random)),
                list(spike(v("rate_artifact_prob"), v("rate_artifact_max"), self.rng.random)),
            ]
        else:
            self.spikes = [[0.0] * 3, [0.0] * 3]

    def start(self):
        self.clock.start()
        self._draw()

    def step(self, t, h):
        if self.clock.live:
            self.update_outputs()  # the sample of t, from the inputs of t, holds until the next one
        if self.clock.due(t + h):
            self._draw()

    def update_outputs(self):
        if not self.clock.live:
            return
        values = self.values
        x, v, q, w = (values[s] for s in self.s_in)
        n = self.noise
        (s_x, s_v, s_att, s_w), (v_spike, w_spike) = self.sigma, self.spikes
        s_xm, s_vm, s_qm, s_wm = self.s_out
        values[s_xm] = [a + s * e for a, s, e in zip(x, s_x, n[0:3])]
        values[s_vm] = [a + s * e + p for a, s, e, p in zip(v, s_v, n[3:6], v_spike)]
        values[s_qm] = perturb_attitude(q, s_att, iter(n[6:9]).__next__)
        values[s_wm] = [a + s * e + p for a, s, e, p in zip(w, s_w, n[9:12], w_spike)]

    def internal_state(self):
        return {
            "rng": get_state(self.rng),
            "clock": self.clock.state(),
            "noise": list(self.noise),
            "spikes": self.spikes,
        }

    def restore_internal_state(self, data):
        set_state(self.rng, data["rng"])
        self.clock.restore(data["clock"])
        self.noise = list(data["noise"])
        self.spikes = [list(s) for s in data["spikes"]]
