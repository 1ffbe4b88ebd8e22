"""AircraftSensors FMU: the book's chapter-7 sensors of a fixed-wing aircraft (rotorfmu_models.aircraft_sensors).

Rate gyros, accelerometers, the static and differential pressure sensors and the
magnetometer sample at ``sampling_rate``, the GPS at ``gps_rate`` (its errors a
Gauss-Markov process, one step per GPS sample), each with the sample-and-hold timing of
``rotorfmu_fmu_runtime.sampling``: at a communication point that takes a sample the
noise of that sample is drawn, the outputs then follow the current inputs plus that
noise and hold until the next sample. Frames as the Aerosonde's: position NED, velocity,
rates and the specific force in the body frame (x forward, y right, z down), ``q`` body
to NED. Inputs are the Aerosonde's outputs of the same names. One ``random.Random``
stream (``rotorfmu_fmu_runtime.noise``) seeded by ``seed``, its state part of the FMU
state. Defaults: the book's sensors (mavsim's ``sensor_parameters.py``; the GPS of the
book's table 7.1). See fmus/README.md.
"""

import math

from rotorfmu_fmu_runtime import INPUT, OUTPUT, PARAMETER, TableSlave, integer, real, vector
from rotorfmu_fmu_runtime.noise import generator, get_state, set_state
from rotorfmu_fmu_runtime.sampling import SampleClock
from rotorfmu_models import checks
from rotorfmu_models.aircraft_sensors import (
    course_sigma,
    differential_pressure,
    gauss_markov,
    ground_velocity,
    indicated_airspeed,
    magnetic_field,
    pressure_altitude,
    static_pressure,
)
from rotorfmu_models.imu import noisy
from rotorfmu_models.rotation import normalized, rotation_matrix

FAST = ("gyro", "accel", "abs_pressure", "diff_pressure", "pressure_altitude", "airspeed", "mag")
GPS = ("gps_position", "gps_Vg", "gps_course")
_SIGMAS = ("gyro_sigma", "accel_sigma", "abs_pressure_sigma", "diff_pressure_sigma", "mag_sigma", "gps_Vg_sigma")


class AircraftSensors(TableSlave):
    """Rate gyros, accelerometers, static and differential pressure, magnetometer and GPS, Beard & McLain chapter 7."""

    description = (
        "Aircraft sensors of Beard & McLain, Small Unmanned Aircraft (2nd ed.), chapter 7: rate gyros, "
        "accelerometers, static and differential pressure, magnetometer, GPS (Gauss-Markov); NED and body "
        "frames, own sampling rates, seeded"
    )

    VARIABLES = [
        real("sampling_rate", PARAMETER, "samples per second of all but the GPS", "Hz", start=100.0, above=0.0),
        real("gps_rate", PARAMETER, "GPS samples per second", "Hz", start=1.0, above=0.0),
        integer("seed", PARAMETER, "seed of the noise generator", start=0),
        real("gyro_sigma", PARAMETER, "rate-gyro white noise, each axis", "rad/s", start=math.radians(0.13), min=0.0),
        *vector(real, "gyro_bias", 3, PARAMETER, "rate-gyro biases", "rad/s", start=0.0),
        real("accel_sigma", PARAMETER, "accelerometer white noise, each axis", "m/s2", start=0.0025 * 9.81, min=0.0),
        real("abs_pressure_sigma", PARAMETER, "static-pressure white noise", "Pa", start=10.0, min=0.0),
        real("abs_pressure_bias", PARAMETER, "static-pressure bias", "Pa", start=0.0),
        real("diff_pressure_sigma", PARAMETER, "differential-pressure white noise", "Pa", start=2.0, min=0.0),
        real("diff_pressure_bias", PARAMETER, "differential-pressure bias", "Pa", start=0.0),
        real(
            "mag_sigma",
            PARAMETER,
            "magnetometer white noise, each axis of the unit field",
            "1",
            start=math.radians(0.03),
            min=0.0,
        ),
        real("mag_inclination", PARAMETER, "inclination of the magnetic field", "rad", start=math.radians(66.0)),
        real("mag_declination", PARAMETER, "declination of the magnetic field", "rad", start=math.radians(12.5)),
        *vector(
            real,
            "gps_sigma",
            3,
            PARAMETER,
            "GPS error noise (north, east, altitude)",
            "m",
            start=[0.21, 0.21, 0.4],
            min=0.0,
        ),
        real("gps_k", PARAMETER, "inverse time constant of the GPS errors", "1/s", start=1.0 / 1100.0, min=0.0),
        real("gps_Vg_sigma", PARAMETER, "GPS ground-speed white noise", "m/s", start=0.05, min=0.0),
        real("rho", PARAMETER, "air density", "kg/m3", start=1.2682, above=0.0),
        real("gravity", PARAMETER, "gravity", "m/s2", start=9.81, above=0.0),
        *vector(real, "position", 3, INPUT, "position (north, east, down)", "m", start=[0.0, 0.0, -100.0]),
        *vector(real, "velocity", 3, INPUT, "velocity (u, v, w), body", "m/s", start=[25.0, 0.0, 0.0]),
        *vector(real, "q", 4, INPUT, "attitude quaternion (qx, qy, qz, qw), body to NED", "1", start=[0, 0, 0, 1]),
        *vector(real, "rates", 3, INPUT, "body rates (p, q, r)", "rad/s"),
        real("Va", INPUT, "airspeed", "m/s", start=25.0),
        *vector(real, "specific_force", 3, INPUT, "aerodynamic and propulsive force over the mass, body", "m/s2"),
        *vector(real, "gyro", 3, OUTPUT, "rate gyros, body", "rad/s", depends=("rates",)),
        *vector(real, "accel", 3, OUTPUT, "accelerometers: specific force, body", "m/s2", depends=("specific_force",)),
        real("abs_pressure", OUTPUT, "static pressure below the ground's", "Pa", depends=("position",)),
        real("diff_pressure", OUTPUT, "differential (dynamic) pressure", "Pa", depends=("Va",)),
        real("pressure_altitude", OUTPUT, "altitude of the static pressure", "m", depends=("position",)),
        real("airspeed", OUTPUT, "airspeed of the differential pressure", "m/s", depends=("Va",)),
        *vector(real, "mag", 3, OUTPUT, "magnetometer: unit magnetic field, body", "1", depends=("q",)),
        *vector(real, "gps_position", 3, OUTPUT, "GPS (north, east, altitude)", "m", depends=("position",)),
        real("gps_Vg", OUTPUT, "GPS horizontal ground speed", "m/s", depends=("velocity", "q")),
        real("gps_course", OUTPUT, "GPS course over the ground", "rad", depends=("velocity", "q")),
    ]

    def check_parameters(self):
        self.check_each(checks.finite, "gyro_bias", "abs_pressure_bias", "diff_pressure_bias")
        self.check_each(checks.finite, "mag_inclination", "mag_declination")

    def prepare(self):
        v = self.value
        self.sigma = {name: v(name) for name in _SIGMAS}
        self.gyro_bias = tuple(v("gyro_bias"))
        self.gps_sigma, self.gps_k = tuple(v("gps_sigma")), v("gps_k")
        self.gps_period = 1.0 / v("gps_rate")
        self.rho, self.gravity = v("rho"), v("gravity")
        self.field = magnetic_field(v("mag_inclination"), v("mag_declination"))
        self.rng = generator("AircraftSensors", v("seed"))
        self.clock = SampleClock(self.start_time, v("sampling_rate"))
        self.gps_clock = SampleClock(self.start_time, v("gps_rate"))

    def _gauss(self):
        return self.rng.gauss(0.0, 1.0)

    def _draw(self):
        self.noise = [self._gauss() for _ in range(11)]  # gyro 3, accel 3, abs, diff, mag 3

    def _gps_sample(self):
        self.nu = gauss_markov(self.nu, self.gps_k, self.gps_period, self.gps_sigma, self._gauss)
        self.gps_noise = [self._gauss(), self._gauss()]  # Vg, course

    def start(self):
        self.clock.start()
        self.gps_clock.start()
        self._draw()
        self.nu = (0.0, 0.0, 0.0)
        self._gps_sample()

    def step(self, t, h):
        self.update_outputs()  # the samples of t, from the inputs of t, hold until the next ones
        if self.clock.due(t + h):
            self._draw()
        for _ in range(self.gps_clock.due(t + h)):
            self._gps_sample()

    def update_outputs(self):
        if self.clock.live:
            self._fast_outputs()
        if self.gps_clock.live:
            self._gps_outputs()

    def _fast_outputs(self):
        v, values, s, sigma = self.value, self.values, self.slots, self.sigma
        n = iter(self.noise).__next__
        R = rotation_matrix(normalized(v("q")))
        values[s["gyro"]] = noisy(v("rates"), self.gyro_bias, (sigma["gyro_sigma"],) * 3, n)
        values[s["accel"]] = noisy(v("specific_force"), (0.0,) * 3, (sigma["accel_sigma"],) * 3, n)
        altitude = -v("position")[2]
        p_abs = static_pressure(altitude, self.rho, self.gravity) + v("abs_pressure_bias")
        p_abs += sigma["abs_pressure_sigma"] * n()
        p_diff = differential_pressure(v("Va"), self.rho) + v("diff_pressure_bias")
        p_diff += sigma["diff_pressure_sigma"] * n()
        values[s["abs_pressure"]], values[s["diff_pressure"]] = p_abs, p_diff
        values[s["pressure_altitude"]] = pressure_altitude(p_abs, self.rho, self.gravity)
        values[s["airspeed"]] = indicated_airspeed(p_diff, self.rho)
        body_field = tuple(sum(R[k][i] * self.field[k] for k in range(3)) for i in range(3))  # R^T m_i
        values[s["mag"]] = noisy(body_field, (0.0,) * 3, (sigma["mag_sigma"],) * 3, n)

    def _gps_outputs(self):
        v, values, s = self.value, self.values, self.slots
        north, east, down = v("position")
        values[s["gps_position"]] = [north + self.nu[0], east + self.nu[1], -down + self.nu[2]]
        Vg, chi = ground_velocity(rotation_matrix(normalized(v("q"))), v("velocity"))
        sigma_Vg = self.sigma["gps_Vg_sigma"]
        values[s["gps_Vg"]] = Vg + sigma_Vg * self.gps_noise[0]
        values[s["gps_course"]] = chi + course_sigma(sigma_Vg, Vg) * self.gps_noise[1]

    def internal_state(self):
        return {
            "rng": get_state(self.rng),
            "clocks": [self.clock.state(), self.gps_clock.state()],
            "noise": list(self.noise),
            "gps": [list(self.nu), list(self.gps_noise)],
        }

    def restore_internal_state(self, data):
        set_state(self.rng, data["rng"])
        self.clock.restore(data["clocks"][0])
        self.gps_clock.restore(data["clocks"][1])
        self.noise = list(data["noise"])
        self.nu, self.gps_noise = tuple(data["gps"][0]), list(data["gps"][1])
