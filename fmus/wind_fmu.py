"""Wind FMU: RotorPy's wind profiles and MIL-F-8785C Dryden turbulence (seeded).

``kind`` picks none, constant, sinusoid, ladder, Dryden or RotorPy's wind tunnel
(``rotorfmu_models.wind``). For every kind but none the output is ``mean`` plus the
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
from rotorfmu_models.wind import DrydenTurbulence, LadderWind, sinusoid_wind, wind_tunnel

NONE, CONSTANT, SINUSOID, LADDER, DRYDEN, TUNNEL = range(6)


class Wind(TableSlave):
    """Wind velocity in the world frame."""

    description = ("Wind: RotorPy 3.0.0's constant, sinusoid, ladder and wind-tunnel profiles, and Dryden "
                   "turbulence (MIL-F-8785C, exact discretisation, Gaussian, seeded)")

    VARIABLES = [
        integer("kind", PARAMETER, "0 none, 1 constant, 2 sinusoid, 3 ladder, 4 Dryden, 5 wind tunnel", start=NONE, min=NONE, max=TUNNEL),
        *vector(real, "mean", 3, PARAMETER, "mean wind added to the profile (constant: the wind), world", "m/s",
                start=0.0),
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
        *vector(real, "direction", 3, PARAMETER, "wind tunnel: axis of the column through the origin", "1",
                start=[1.0, 0.0, 0.0]),
        real("radius", PARAMETER, "wind tunnel: column radius", "m", start=1.0),
        *vector(real, "x", 3, INPUT, "vehicle position, world (wind tunnel)", "m"),
        *vector(real, "wind", 3, OUTPUT, "wind velocity, world", "m/s", depends=("x",)),
    ]

    def check_parameters(self):
        kind = self.value("kind")
        self.check_each(checks.finite, "mean")
        checks.finite("lead_time", self.value("lead_time"))
        if kind == SINUSOID:
            self.check_each(checks.finite, "amplitudes", "frequencies", "phase")
        elif kind == LADDER:
            self.check_each(checks.finite, "min", "max")
            self.check_each(checks.positive, "duration")
            for i, (low, high) in enumerate(zip(self.value("min"), self.value("max")), start=1):
                if high < low:
                    raise checks.ParameterError(f"max[{i}]", high, f"max[{i}] >= min[{i}] = {low!r}")
            for i, n in enumerate(self.value("nsteps"), start=1):
                checks.integer_between(f"nsteps[{i}]", n, 1, 1000000)
        elif kind == DRYDEN:
            self.check_each(checks.non_negative, "sigma")
            checks.positive("airspeed", self.value("airspeed"))
            checks.positive("altitude", self.value("altitude"))
            checks.finite("heading", self.value("heading"))
        elif kind == TUNNEL:
            checks.finite("mag", self.value("mag"))
            self.check_each(checks.finite, "direction")
            if not any(self.value("direction")):
                raise checks.ParameterError("direction", self.value("direction"), "direction is a nonzero vector")
            checks.non_negative("radius", self.value("radius"))

    def prepare(self):
        v = self.value
        self.kind = v("kind")
        self.mean = tuple(v("mean"))
        self.lead = v("lead_time")
        self.rng = generator("Wind", v("seed"))
        self.s_x, self.s_wind = self.slots["x"], self.slots["wind"]
        self.profile = (0.0, 0.0, 0.0)
        if self.kind == LADDER:
            randint = self.rng.randrange if v("random_flag") else None
            self.ladder = LadderWind(v("min"), v("max"), v("duration"), v("nsteps"), randint)
        elif self.kind == DRYDEN:
            gauss = self.rng.gauss
            self.dryden = DrydenTurbulence(v("sigma"), v("airspeed"), v("altitude"), 0.01, lambda: gauss(0.0, 1.0),
                                           heading=v("heading"))

    def _profile(self, t):
        """The time-dependent part at communication point t (advances ladder and Dryden states)."""
        kind, v = self.kind, self.value
        if kind == SINUSOID:
            return sinusoid_wind(t + self.lead, v("amplitudes"), v("frequencies"), v("phase"))
        if kind == LADDER:
            return self.ladder.update(t + self.lead)
        return (0.0, 0.0, 0.0)

    def start(self):
        t0 = self.start_time
        if self.kind == LADDER and self.lead != 0.0:
            self.ladder.update(t0)  # RotorPy's first call, at t0, starts the ladder's timers
        if self.kind == DRYDEN:
            self.profile = self.dryden.wind()
        else:
            self.profile = self._profile(t0)

    def step(self, t, h):
        if self.kind == DRYDEN:
            self.profile = self.dryden.advance(h)
        else:
            self.profile = self._profile(t + h)

    def update_outputs(self):
        values = self.values
        if self.kind == NONE:
            values[self.s_wind] = [0.0, 0.0, 0.0]
            return
        profile = self.profile
        if self.kind == TUNNEL:
            v = self.value
            profile = wind_tunnel(values[self.s_x], v("mag"), v("direction"), v("radius"))
        values[self.s_wind] = [m + p for m, p in zip(self.mean, profile)]

    def internal_state(self):
        data = {"rng": get_state(self.rng), "profile": list(self.profile)}
        if self.kind == LADDER:
            data["ladder"] = [list(self.ladder.index), list(self.ladder.timer)]
        elif self.kind == DRYDEN:
            data["dryden"] = list(self.dryden.state)
        return data

    def restore_internal_state(self, data):
        set_state(self.rng, data["rng"])
        self.profile = tuple(data["profile"])
        if self.kind == LADDER:
            self.ladder.index, self.ladder.timer = (list(a) for a in data["ladder"])
        elif self.kind == DRYDEN:
            self.dryden.state = list(data["dryden"])
