"""LinearController FMU: a linear controller about an operating point on rotorfmu.linear's state.

The state s is that of ``rotorfmu.linear.linearize``: position, velocity, ZYX Euler
angles (roll, pitch, yaw) of R(q) = Rz(yaw) Ry(pitch) Rx(roll), body rates, and with
``num_states = 12 + num_rotors`` the rotor speeds. With the error e = s - (s0 + t s0_dot)
(the reference moves with a forward-flight trim; the yaw error wrapped to [-pi, pi)):

    cmd_motor_speeds = u0 - K e - Kc xc
    xc[k+1] = Ad xc[k] + Bd e[k]          (num_controller_states of them, 0: static gain)

The controller state xc holds integrals (LQI) or a state estimate (LQG), advanced once
per communication step; ``sample_period`` > 0 requires that step. The command is the
rotor speeds (unclipped; the Motors clip), a direct feedthrough of the state inputs.
The parameters come from ``rotorfmu.linear.LinearStateFeedback`` (any design) or
``rotorfmu.linear.export`` (the hover LQR). See fmus/README.md.
"""

import math

from rotorfmu_fmu_runtime import INPUT, OUTPUT, PARAMETER, TableSlave, integer, matrix, real, vector
from rotorfmu_fmu_runtime.slots import MAX_ROTORS
from rotorfmu_models import checks
from rotorfmu_models.linear_control import MAX_STATES, RIGID, advanced, command, minimal_state, state_error


class LinearController(TableSlave):
    """Linear state feedback about an operating point, commanding rotor speeds."""

    description = (
        "Linear state feedback u = u0 - K (s - s0) on the state of rotorfmu.linear (position, "
        "velocity, ZYX Euler angles, body rates, optionally rotor speeds), rotor-speed commands"
    )

    VARIABLES = [
        integer("num_rotors", PARAMETER, "number of rotor commands (rows of K used)", start=4, min=3, max=MAX_ROTORS),
        integer("num_states", PARAMETER, "12 (rigid body) or 12 + num_rotors (with rotor speeds)", start=RIGID),
        *matrix(
            real,
            "K",
            MAX_ROTORS,
            MAX_STATES,
            PARAMETER,
            "gain: rotor command i per unit of state j (s = x, v, roll, pitch, yaw, w, rotor speeds)",
            "1",
            start=0.0,
        ),
        *vector(
            real,
            "s0",
            MAX_STATES,
            PARAMETER,
            "operating point in the same state coordinates (SI units)",
            "1",
            start=0.0,
        ),
        *vector(real, "u0", MAX_ROTORS, PARAMETER, "rotor speed command at the operating point", "rad/s", start=0.0),
        *vector(real, "x", 3, INPUT, "position, world", "m"),
        *vector(real, "v", 3, INPUT, "velocity, world", "m/s"),
        *vector(
            real, "q", 4, INPUT, "attitude quaternion (qx, qy, qz, qw), body to world", "1", start=[0.0, 0.0, 0.0, 1.0]
        ),
        *vector(real, "w", 3, INPUT, "body rates", "rad/s"),
        *vector(real, "rotor_speeds", MAX_ROTORS, INPUT, "rotor speed (used if num_states > 12)", "rad/s"),
        *vector(
            real,
            "cmd_motor_speeds",
            MAX_ROTORS,
            OUTPUT,
            "commanded rotor speed",
            "rad/s",
            depends=("x", "v", "q", "w", "rotor_speeds"),
        ),
        # appended (no value reference above moves): the moving reference and the controller state
        *vector(
            real,
            "s0_dot",
            MAX_STATES,
            PARAMETER,
            "rate of the reference: s_ref = s0 + t s0_dot (SI units / s)",
            "1",
            start=0.0,
        ),
        integer("num_controller_states", PARAMETER, "controller states xc (0: static gain)", start=0),
        *matrix(real, "Ad", MAX_STATES, MAX_STATES, PARAMETER, "controller state transition per step", "1", start=0.0),
        *matrix(
            real,
            "Bd",
            MAX_STATES,
            MAX_STATES,
            PARAMETER,
            "controller state per unit of state error, per step",
            "1",
            start=0.0,
        ),
        *matrix(
            real,
            "Kc",
            MAX_ROTORS,
            MAX_STATES,
            PARAMETER,
            "rotor command i per unit of controller state j",
            "1",
            start=0.0,
        ),
        real("sample_period", PARAMETER, "the step xc is designed for (0: any step)", "s", start=0.0),
        *vector(real, "controller_state", MAX_STATES, OUTPUT, "controller state xc", "1"),
    ]

    def check_parameters(self):
        n = self.value("num_rotors")
        m = self.value("num_states")
        if m not in (RIGID, RIGID + n) or m > MAX_STATES:
            raise checks.ParameterError(
                "num_states",
                m,
                f"num_states is {RIGID} or {RIGID} + num_rotors = {RIGID + n} (and at most {MAX_STATES})",
            )
        nc = checks.integer_between("num_controller_states", self.value("num_controller_states"), 0, MAX_STATES)
        for name, rows, cols in (("K", n, m), ("Ad", nc, nc), ("Bd", nc, m), ("Kc", n, nc)):
            values = self.value(name)
            for i in range(rows):
                for j in range(cols):
                    checks.finite(f"{name}[{i + 1},{j + 1}]", values[i * MAX_STATES + j])
        for j, c in enumerate(self.value("s0")[:m], start=1):
            checks.finite(f"s0[{j}]", c)
        for j, c in enumerate(self.value("s0_dot")[:m], start=1):
            checks.finite(f"s0_dot[{j}]", c)
        for i, c in enumerate(self.value("u0")[:n], start=1):
            checks.finite(f"u0[{i}]", c)
        period = self.value("sample_period")
        if not (math.isfinite(period) and period >= 0.0):
            raise checks.ParameterError("sample_period", period, "sample_period is finite and >= 0")

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._t = float(start_time)

    def prepare(self):
        v = self.value
        self.n, self.m = v("num_rotors"), v("num_states")
        self.nc = v("num_controller_states")
        rows = lambda name, r, c: [v(name)[i * MAX_STATES : i * MAX_STATES + c] for i in range(r)]  # noqa: E731
        self.K = rows("K", self.n, self.m)
        self.Ad = rows("Ad", self.nc, self.nc)
        self.Bd = rows("Bd", self.nc, self.m)
        self.Kc = rows("Kc", self.n, self.nc)
        self.s0 = v("s0")[: self.m]
        self.s0_dot = v("s0_dot")[: self.m]
        self.u0 = v("u0")[: self.n]
        self.period = v("sample_period")
        if not hasattr(self, "_t"):
            self._t = 0.0
        s = self.slots
        self.s_in = [s[name] for name in ("x", "v", "q", "w")]
        first = s["rotor_speeds"].start
        self.s_speeds = slice(first, first + self.m - RIGID)
        first = s["cmd_motor_speeds"].start
        self.s_out = slice(first, first + self.n)
        first = s["controller_state"].start
        self.s_xc = slice(first, first + self.nc)

    def internal_state(self):
        return {"time": self._t}

    def restore_internal_state(self, data):
        self._t = float(data["time"])

    def _error(self):
        values = self.values
        x, v, q, w = (values[s] for s in self.s_in)
        return state_error(minimal_state(x, v, q, w, values[self.s_speeds]), self.s0, self.s0_dot, self._t)

    def step(self, t, h):
        if self.period > 0.0 and abs(h - self.period) > 1e-9 * self.period:
            raise ValueError(
                f"the controller state is designed for steps of sample_period = {self.period!r} s, not {h!r} s"
            )
        self._t = t
        if self.nc:
            self.values[self.s_xc] = advanced(self.Ad, self.Bd, self.values[self.s_xc], self._error())
        self._t = t + h

    def update_outputs(self):
        self.values[self.s_out] = command(self.u0, self.K, self.Kc, self._error(), self.values[self.s_xc])
