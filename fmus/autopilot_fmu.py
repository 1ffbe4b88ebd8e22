"""Autopilot FMU: Beard & McLain's chapter-6 successive-loop-closure autopilot (rotorfmu_models.autopilot).

Inputs are the aircraft's outputs of the same names (Va, altitude, chi, phi, theta, beta,
rates); outputs the surface and throttle commands (feedthrough, saturated to the
limits) and the inner loops' references phi_c, theta_c. The four integrators (course,
sideslip, altitude, airspeed) advance in doStep by the errors at the step's start, the
yaw damper's washout filter exactly for the yaw rate held over the step. The
commands are parameters, with one step each at ``step_time``. Defaults: the gains
``rotorfmu.linear.aircraft.design_autopilot`` designs for the Aerosonde at 25 m/s;
tests compare them.
"""

import math

from rotorfmu_fmu_runtime import INPUT, OUTPUT, PARAMETER, TableSlave, real, vector
from rotorfmu_models.autopilot import GAINS, INTEGRATORS, commands, integrate

# design_autopilot("aerosonde", trim("aerosonde", 25.0)).fmu_parameters(); tests compare them
DESIGN = {
    "roll_kp": 3.0561488300355513, "roll_kd": 0.04317688335539121, "course_kp": 5.09683995922528,
    "course_ki": 2.54841997961264, "sideslip_kp": 0.47561815752122744, "sideslip_ki": 2.3904580881315414,
    "yaw_damper_kr": 0.2, "yaw_damper_p_wo": 0.45,
    "pitch_kp": -13.18252777188267, "pitch_kd": -0.7931145528092455, "altitude_kp": 0.07743682457541419,
    "altitude_ki": 0.03097472983016568, "airspeed_kp": 1.4400429876489242, "airspeed_ki": 1.1059936407426196,
    "elevator_trim": -0.12504361296278219, "aileron_trim": 0.0018374813340363639,
    "rudder_trim": -0.00029293180687536233, "throttle_trim": 0.6767758123888618,
    "theta_trim": 0.05010699815371063, "altitude_zone": 10.0, "roll_max": math.radians(45.0),
    "pitch_max": math.radians(30.0), "elevator_max": math.radians(45.0), "aileron_max": math.radians(45.0),
    "rudder_max": math.radians(45.0),
}  # fmt: skip

_UNITS = {"roll_kp": "1", "roll_kd": "s", "course_kp": "1", "course_ki": "1/s", "sideslip_kp": "1"}
_UNITS.update({"sideslip_ki": "1/s", "pitch_kp": "1", "pitch_kd": "s", "altitude_kp": "rad/m"})
_UNITS.update({"altitude_ki": "rad/(m.s)", "airspeed_kp": "s/m", "airspeed_ki": "1/m", "throttle_trim": "1"})
_UNITS.update({"altitude_zone": "m", "yaw_damper_kr": "s", "yaw_damper_p_wo": "1/s"})
LATER = ("yaw_damper_kr", "yaw_damper_p_wo")  # gains the table gained after its first release
_DESCRIPTIONS = {"_kp": "proportional gain", "_kd": "derivative gain", "_ki": "integral gain"}
# the commands (name, unit, what, start, bounds), each with a step at step_time
COMMANDS = (
    ("airspeed", "m/s", "airspeed", 25.0, {"above": 0.0}),
    ("altitude", "m", "altitude", 100.0, {}),
    ("course", "rad", "course over ground", 0.0, {}),
)
# the measured inputs (name, unit, what, start) before the rates
MEASURED = (
    ("Va", "m/s", "airspeed", 25.0),
    ("altitude", "m", "altitude", 100.0),
    ("chi", "rad", "course over ground", 0.0),
    ("phi", "rad", "roll angle", 0.0),
    ("theta", "rad", "pitch angle", DESIGN["theta_trim"]),
    ("beta", "rad", "sideslip angle", 0.0),
)


def _gain(name):
    unit = _UNITS.get(name, "rad")
    text = next((f"{name.split('_')[0]} loop {d}" for k, d in _DESCRIPTIONS.items() if name.endswith(k)), name)
    if name == "yaw_damper_kr":
        text = "yaw damper gain on the washed-out yaw rate"
    elif name == "yaw_damper_p_wo":
        text = "yaw damper washout pole"
    elif name.endswith("_trim"):
        text = f"{name[:-5]} at the trim (feed-forward)"
    elif name.endswith("_max"):
        text = f"limit of |{name[:-4]}|"
    bounds = {"above": 0.0} if name.endswith(("_max", "_p_wo")) or name == "altitude_zone" else {}
    return real(name, PARAMETER, text, unit, start=DESIGN[name], **bounds)


class Autopilot(TableSlave):
    """Roll, course, sideslip, pitch, altitude and airspeed loops of a fixed-wing aircraft."""

    description = (
        "Beard & McLain's successive-loop-closure autopilot: roll, course, sideslip, pitch, altitude and airspeed "
        "loops with saturation and anti-windup"
    )

    VARIABLES = [
        *(_gain(name) for name in GAINS if name not in LATER),
        *(real(f"{n}_command", PARAMETER, f"commanded {what}", u, start=s, **b) for n, u, what, s, b in COMMANDS),
        real("step_time", PARAMETER, "time of the command steps", "s", start=0.0),
        *(real(f"{n}_step", PARAMETER, f"{n} command step at step_time", u, start=0.0) for n, u, *_ in COMMANDS),
        *(real(name, INPUT, what, unit, start=start) for name, unit, what, start in MEASURED),
        *vector(real, "rates", 3, INPUT, "body rates (p, q, r)", "rad/s"),
        *(
            real(name, OUTPUT, f"{name} command", unit, depends=(*(m[0] for m in MEASURED), "rates"))
            for name, unit in (("elevator", "rad"), ("aileron", "rad"), ("rudder", "rad"), ("throttle", "1"))
        ),
        real("phi_c", OUTPUT, "roll angle command of the course loop", "rad", depends=("chi",)),
        real("theta_c", OUTPUT, "pitch angle command of the altitude loop", "rad", depends=("altitude",)),
        real("airspeed_c", OUTPUT, "airspeed command", "m/s"),
        real("altitude_c", OUTPUT, "altitude command", "m"),
        real("course_c", OUTPUT, "course command", "rad"),
        *vector(
            real,
            "integrators",
            len(INTEGRATORS),
            OUTPUT,
            "the autopilot's states: the integrated course (rad.s), sideslip (rad.s), altitude (m.s) and airspeed "
            "(m) errors, the washout's low-passed yaw rate (rad/s)",
            "1",
        ),
        # added after the first release of the table, at its end so that no value reference moves
        *(_gain(name) for name in LATER),
    ]

    def prepare(self):
        self.gains = {name: self.value(name) for name in GAINS}
        s = self.slots
        self.s_measured = [s[m[0]] for m in MEASURED]
        self.s_rates = s["rates"]
        self.s_integrators = s["integrators"]

    def start(self):
        self.values[self.s_integrators] = [0.0] * len(INTEGRATORS)
        self.update_references(self.start_time)

    def reference(self, t):
        """(Va_c, h_c, chi_c) at time t."""
        v = self.value
        stepped = t >= v("step_time")
        return tuple(v(f"{n}_command") + (v(f"{n}_step") if stepped else 0.0) for n, *_ in COMMANDS)

    def update_references(self, t):
        values, s = self.values, self.slots
        values[s["airspeed_c"]], values[s["altitude_c"]], values[s["course_c"]] = self.reference(t)

    def measured(self):
        values = self.values
        return (*(values[vr] for vr in self.s_measured), *values[self.s_rates])

    def step(self, t, h):
        values = self.values
        values[self.s_integrators] = list(
            integrate(self.gains, self.measured(), self.reference(t), values[self.s_integrators], h)
        )
        self.update_references(t + h)

    def update_outputs(self):
        values, s = self.values, self.slots
        out = commands(self.gains, self.measured(), self.reference(self.time), values[self.s_integrators])
        for name, value in zip(("elevator", "aileron", "rudder", "throttle", "phi_c", "theta_c"), out):
            values[s[name]] = value
