"""Wind FMU: RotorPy's wind profiles and MIL-F-8785C Dryden turbulence (seeded).

``kind`` picks none, constant, sinusoid, ladder, Dryden or RotorPy's wind tunnel: entry
``kind`` of the registry ``rotorfmu_models.kinds.WINDS`` checks the parameters it reads
and makes the profile (one class per kind, ``rotorfmu_models.wind``), which this FMU
steps. For every kind but none the output is ``mean`` plus the
profile. The profile is evaluated at the communication point plus ``lead_time``
(0 by default; 1/sim_rate reproduces RotorPy's loop, which samples the wind for the
step [t_k, t_k+1] at t_k+1). The tunnel depends on the position input, so ``wind``
is a direct feedthrough of ``x``. Dryden gusts and the random ladder draw from a
``random.Random`` stream of its own (``rotorfmu_fmu_runtime.noise``) whose
state is part of the FMU state. See fmus/README.md.
"""

from rotorfmu_fmu_runtime import INPUT, OUTPUT, PARAMETER, TableSlave, boolean, integer, real, vector
from rotorfmu_fmu_runtime.noise import generator, get_state, set_state
from rotorfmu_models import checks
from rotorfmu_models.kinds import WINDS, numbered


class Wind(TableSlave):
    """Wind velocity in the world frame."""

    description = (
        "Wind: RotorPy 3.0.0's constant, sinusoid, ladder and wind-tunnel profiles, and Dryden "
        "turbulence (MIL-F-8785C, exact discretisation, Gaussian, seeded)"
    )

    VARIABLES = [
        integer("kind", PARAMETER, numbered(WINDS), start=0, min=0, max=len(WINDS) - 1),
        *vector(
            real, "mean", 3, PARAMETER, "mean wind added to the profile (constant: the wind), world", "m/s", start=0.0
        ),
        real("lead_time", PARAMETER, "the profile is evaluated at the communication point plus this", "s", start=0.0),
        integer("seed", PARAMETER, "seed of the random generator (Dryden, random ladder)", start=0),
        # sinusoid
        *vector(real, "amplitudes", 3, PARAMETER, "sinusoid: amplitude per axis", "m/s", start=1.0),
        *vector(real, "frequencies", 3, PARAMETER, "sinusoid: frequency per axis", "Hz", start=1.0),
        *vector(real, "phase", 3, PARAMETER, "sinusoid: phase per axis (time shift)", "s", start=0.0),
        # ladder
        *vector(real, "min", 3, PARAMETER, "ladder: lowest level per axis", "m/s", start=-1.0),
        *vector(real, "max", 3, PARAMETER, "ladder: highest level per axis", "m/s", start=1.0),
        *vector(real, "duration", 3, PARAMETER, "ladder: time on each level", "s", start=1.0),
        *vector(integer, "nsteps", 3, PARAMETER, "ladder: number of levels per axis", start=5),
        boolean("random_flag", PARAMETER, "ladder: jump to random levels instead of the next", start=False),
        # Dryden
        *vector(real, "sigma", 3, PARAMETER, "Dryden: RMS gust (longitudinal, lateral, vertical)", "m/s", start=1.0),
        real("airspeed", PARAMETER, "Dryden: airspeed V through the turbulence field", "m/s", start=1.0),
        real("altitude", PARAMETER, "Dryden: altitude (sets the scale lengths)", "m", start=2.0),
        real("heading", PARAMETER, "Dryden: direction of the longitudinal axis from world x", "rad", start=0.0),
        # wind tunnel
        real("mag", PARAMETER, "wind tunnel: wind speed in the column", "m/s", start=1.0),
        *vector(
            real,
            "direction",
            3,
            PARAMETER,
            "wind tunnel: axis of the column through the origin",
            "1",
            start=[1.0, 0.0, 0.0],
        ),
        real("radius", PARAMETER, "wind tunnel: column radius", "m", start=1.0),
        *vector(real, "x", 3, INPUT, "vehicle position, world (wind tunnel)", "m"),
        *vector(real, "wind", 3, OUTPUT, "wind velocity, world", "m/s", depends=("x",)),
    ]

    def check_parameters(self):
        self.check_each(checks.finite, "mean")
        checks.finite("lead_time", self.value("lead_time"))
        WINDS[self.value("kind")].check(self.value)

    def prepare(self):
        v = self.value
        self.mean = tuple(v("mean"))
        self.lead = v("lead_time")
        self.rng = generator("Wind", v("seed"))
        self.profile = WINDS[v("kind")].make(v, self.rng)
        self.s_x, self.s_wind = self.slots["x"], self.slots["wind"]

    def start(self):
        self.profile.start(self.start_time, self.lead)

    def step(self, t, h):
        self.profile.advance(t, h, self.lead)

    def update_outputs(self):
        values = self.values
        wind = self.profile.at(values[self.s_x])
        values[self.s_wind] = [m + w for m, w in zip(self.mean, wind)] if self.profile.adds_mean else list(wind)

    def internal_state(self):
        return {"rng": get_state(self.rng), "profile": self.profile.state()}

    def restore_internal_state(self, data):
        set_state(self.rng, data["rng"])
        self.profile.restore(data["profile"])
