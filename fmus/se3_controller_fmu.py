"""SE3Controller FMU: RotorPy 3.0.0's geometric tracking controller, for up to 8 rotors.

Inputs are the vehicle state and the flat outputs of the reference. The controller samples
by time at ``sampling_rate`` (RotorPy's loop rate, 100 Hz): at a communication point that
takes a sample every output is a direct feedthrough of the inputs, recomputed when read
after an input changed (``rotorfmu_models.se3_control.se3_command``); doStep latches that
sample, and the outputs hold it until the next point that takes one
(``rotorfmu_fmu_runtime.sampling``), whatever the communication step. Defaults: the
Crazyflie with RotorPy 3.0.0's gains. See fmus/README.md.
"""

from rotorfmu_fmu_runtime import INPUT, OUTPUT, PARAMETER, TableSlave, real, vector
from rotorfmu_fmu_runtime.sampling import SampleClock
from rotorfmu_fmu_runtime.slots import MAX_ROTORS
from rotorfmu_fmu_runtime.vehicle import allocation, check_vehicle, inertia, vehicle_variables
from rotorfmu_models.se3_control import FLAT_USED, ControllerParams, SE3Gains, se3_command
from rotorfmu_models.trajectories import FLAT_LAYOUT

STATE = ("x", "v", "q", "w")
POSITION_LOOP = ("x", "v", "flat_x", "flat_x_dot", "flat_x_ddot")
ALL = STATE + tuple(f"flat_{name}" for name in FLAT_USED)
FLAT = tuple((name, n) for name, n, _ in FLAT_LAYOUT)
GAINS = ("kp_pos", "kd_pos", "kp_att", "kd_att")


def _flat_inputs():
    out = []
    for name, n, unit in FLAT_LAYOUT:
        what = f"reference {name} (flat output)"
        if n == 1:
            out.append(real(f"flat_{name}", INPUT, what, unit))
        else:
            out += vector(real, f"flat_{name}", n, INPUT, what + ", world", unit)
    return out


class SE3Controller(TableSlave):
    """Geometric SE(3) tracking controller (Lee, Leok, McClamroch) as RotorPy writes it."""

    description = (
        "RotorPy 3.0.0's SE(3) controller: position PD with feed-forward acceleration, "
        "geometric attitude PD, allocation to up to 8 rotor speeds"
    )

    VARIABLES = [
        *vehicle_variables(),
        *vector(real, "kp_pos", 3, PARAMETER, "position gain", "1/s2", start=[6.5, 6.5, 15.0], min=0.0),
        *vector(real, "kd_pos", 3, PARAMETER, "velocity gain", "1/s", start=[4.0, 4.0, 9.0], min=0.0),
        real("kp_att", PARAMETER, "attitude gain (times the inertia)", "1/s2", start=310.0, min=0.0),
        real("kd_att", PARAMETER, "body-rate gain (times the inertia)", "1/s", start=57.0, min=0.0),
        real("sampling_rate", PARAMETER, "control updates per second", "Hz", start=100.0, above=0.0),
        *vector(real, "x", 3, INPUT, "position, world", "m"),
        *vector(real, "v", 3, INPUT, "velocity, world", "m/s"),
        *vector(
            real, "q", 4, INPUT, "attitude quaternion (qx, qy, qz, qw), body to world", "1", start=[0.0, 0.0, 0.0, 1.0]
        ),
        *vector(real, "w", 3, INPUT, "body rates", "rad/s"),
        *_flat_inputs(),
        *vector(
            real,
            "cmd_motor_speeds",
            MAX_ROTORS,
            OUTPUT,
            "commanded rotor speed sgn(f) sqrt(|f|/k_eta)",
            "rad/s",
            depends=ALL,
        ),
        *vector(real, "cmd_motor_thrusts", MAX_ROTORS, OUTPUT, "commanded rotor thrust", "N", depends=ALL),
        real("cmd_thrust", OUTPUT, "collective thrust command F_des . R e3", "N", depends=POSITION_LOOP + ("q",)),
        *vector(real, "cmd_moment", 3, OUTPUT, "body moment command", "N.m", depends=ALL),
        *vector(
            real,
            "cmd_q",
            4,
            OUTPUT,
            "desired attitude quaternion (qx, qy, qz, qw)",
            "1",
            depends=POSITION_LOOP + ("flat_yaw",),
        ),
        *vector(
            real,
            "cmd_w",
            3,
            OUTPUT,
            "body-rate command -kp_att e_R - kd_att e_w, RotorPy's cmd_w (its cmd_ctbr mode takes it as "
            "body rates; by its gains it is an angular acceleration)",
            "rad/s",
            depends=ALL,
        ),
        *vector(
            real,
            "cmd_v",
            3,
            OUTPUT,
            "velocity command -0.1 kp_pos (x - x_d) + x_dot_d",
            "m/s",
            depends=("x", "flat_x", "flat_x_dot"),
        ),
        *vector(real, "cmd_acc", 3, OUTPUT, "acceleration command F_des / m", "m/s2", depends=POSITION_LOOP),
    ]

    def check_parameters(self):
        check_vehicle(self.value)

    def prepare(self):
        v = self.value
        self.params = ControllerParams(v("mass"), inertia(v), v("k_eta"), allocation(v), gravity=v("g"))
        self.gains = SE3Gains(v("kp_pos"), v("kd_pos"), v("kp_att"), v("kd_att"))
        self.n = v("num_rotors")
        self.clock = SampleClock(self.start_time, v("sampling_rate"))
        s = self.slots
        self.s_state = [s[name] for name in STATE]
        self.s_flat = {name: s[f"flat_{name}"] for name, _ in FLAT}
        self.s_out = {name: s[name] for name in ("cmd_thrust", "cmd_moment", "cmd_q", "cmd_w", "cmd_v", "cmd_acc")}
        first = s["cmd_motor_speeds"].start
        self.s_speeds = slice(first, first + self.n)
        first = s["cmd_motor_thrusts"].start
        self.s_thrusts = slice(first, first + self.n)

    def start(self):
        self.clock.start()

    def step(self, t, h):
        if self.clock.live:
            self.update_outputs()  # the sample of t, from the inputs of t, holds until the next one
        self.clock.due(t + h)

    def update_outputs(self):
        if not self.clock.live:
            return
        values = self.values
        x, v, q, w = (values[s] for s in self.s_state)
        flat = {name: values[s] for name, s in self.s_flat.items()}
        cmd = se3_command(self.params, self.gains, x, v, q, w, flat)
        out = self.s_out
        values[self.s_speeds] = cmd.cmd_motor_speeds
        values[self.s_thrusts] = cmd.cmd_motor_thrusts
        values[out["cmd_thrust"]] = cmd.cmd_thrust
        values[out["cmd_moment"]] = cmd.cmd_moment
        values[out["cmd_q"]] = cmd.cmd_q
        values[out["cmd_w"]] = cmd.cmd_w
        values[out["cmd_v"]] = cmd.cmd_v
        values[out["cmd_acc"]] = cmd.cmd_acc

    def internal_state(self):
        return {"clock": self.clock.state()}

    def restore_internal_state(self, data):
        self.clock.restore(data["clock"])
