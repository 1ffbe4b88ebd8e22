"""LinearController FMU: state feedback u = u0 - K (s - s0) on rotorfmu.linear's state.

The state s is that of ``rotorfmu.linear.linearize``: position, velocity, ZYX Euler
angles (roll, pitch, yaw) of R(q) = Rz(yaw) Ry(pitch) Rx(roll), body rates, and with
``num_states = 12 + num_rotors`` the rotor speeds. The yaw error is wrapped to
[-pi, pi). The command is the rotor speeds (unclipped; the Motors clip), a direct
feedthrough of the state inputs. K, s0 and u0 come from a design such as
``rotorfmu.linear.export``. See fmus/README.md.
"""

import math

from rotorfmu_fmu_runtime import INPUT, OUTPUT, PARAMETER, TableSlave, integer, matrix, real, vector
from rotorfmu_fmu_runtime.slots import MAX_ROTORS
from rotorfmu_models import checks
from rotorfmu_models.rotation import euler_zyx_from_matrix, rotation_matrix

MAX_STATES = 16
RIGID = 12
YAW = 8
TWO_PI = 2.0 * math.pi


class LinearController(TableSlave):
    """Linear state feedback about an operating point, commanding rotor speeds."""

    description = ("Linear state feedback u = u0 - K (s - s0) on the state of rotorfmu.linear (position, "
                   "velocity, ZYX Euler angles, body rates, optionally rotor speeds), rotor-speed commands")

    VARIABLES = [
        integer("num_rotors", PARAMETER, "number of rotor commands (rows of K used)", start=4, min=3, max=MAX_ROTORS),
        integer("num_states", PARAMETER, "12 (rigid body) or 12 + num_rotors (with rotor speeds)", start=RIGID),
        *matrix(real, "K", MAX_ROTORS, MAX_STATES, PARAMETER,
                "gain: rotor command i per unit of state j (s = x, v, roll, pitch, yaw, w, rotor speeds)", "1",
                start=0.0),
        *vector(real, "s0", MAX_STATES, PARAMETER, "operating point in the same state coordinates (SI units)", "1",
                start=0.0),
        *vector(real, "u0", MAX_ROTORS, PARAMETER, "rotor speed command at the operating point", "rad/s",
                start=0.0),
        *vector(real, "x", 3, INPUT, "position, world", "m"),
        *vector(real, "v", 3, INPUT, "velocity, world", "m/s"),
        *vector(real, "q", 4, INPUT, "attitude quaternion (qx, qy, qz, qw), body to world", "1",
                start=[0.0, 0.0, 0.0, 1.0]),
        *vector(real, "w", 3, INPUT, "body rates", "rad/s"),
        *vector(real, "rotor_speeds", MAX_ROTORS, INPUT, "rotor speed (used if num_states > 12)", "rad/s"),
        *vector(real, "cmd_motor_speeds", MAX_ROTORS, OUTPUT, "commanded rotor speed", "rad/s",
                depends=("x", "v", "q", "w", "rotor_speeds")),
    ]

    def check_parameters(self):
        n = self.value("num_rotors")
        m = self.value("num_states")
        if m not in (RIGID, RIGID + n) or m > MAX_STATES:
            raise checks.ParameterError("num_states", m, f"num_states is {RIGID} or {RIGID} + num_rotors = {RIGID + n}"
                                                         f" (and at most {MAX_STATES})")
        K = self.value("K")
        for i in range(n):
            for j in range(m):
                checks.finite(f"K[{i + 1},{j + 1}]", K[i * MAX_STATES + j])
        for j, c in enumerate(self.value("s0")[:m], start=1):
            checks.finite(f"s0[{j}]", c)
        for i, c in enumerate(self.value("u0")[:n], start=1):
            checks.finite(f"u0[{i}]", c)

    def prepare(self):
        v = self.value
        self.n, self.m = v("num_rotors"), v("num_states")
        K = v("K")
        self.K = [K[i * MAX_STATES:i * MAX_STATES + self.m] for i in range(self.n)]
        self.s0 = v("s0")[:self.m]
        self.u0 = v("u0")[:self.n]
        s = self.slots
        self.s_in = [s[name] for name in ("x", "v", "q", "w")]
        first = s["rotor_speeds"].start
        self.s_speeds = slice(first, first + self.m - RIGID)
        first = s["cmd_motor_speeds"].start
        self.s_out = slice(first, first + self.n)

    def step(self, t, h):
        pass

    def update_outputs(self):
        values = self.values
        x, v, q, w = (values[s] for s in self.s_in)
        yaw, pitch, roll = euler_zyx_from_matrix(rotation_matrix(q))
        state = x + v + [roll, pitch, yaw] + w + values[self.s_speeds]
        error = [a - b for a, b in zip(state, self.s0)]
        error[YAW] = (error[YAW] + math.pi) % TWO_PI - math.pi
        values[self.s_out] = [u - sum(k * e for k, e in zip(row, error)) for u, row in zip(self.u0, self.K)]
