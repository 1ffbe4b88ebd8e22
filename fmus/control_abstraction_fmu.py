"""ControlAbstraction FMU: RotorPy's vehicle-side low-level loops, any command -> motor speeds.

A RotorPy ``Multirotor`` accepts a command at one of seven levels and turns it into
commanded rotor speeds itself (``rotorfmu_models.control_abstractions``). This FMU
does that between a controller and the Motors FMU, so a controller may command
thrust and moments, body rates, an attitude, a velocity or an acceleration. Output
``motor_speeds_command`` (unclipped; the Motors clip) is a direct feedthrough of the
state and the command. See fmus/README.md.
"""

from rotorfmu_fmu_runtime import INPUT, OUTPUT, PARAMETER, TableSlave, integer, real, vector
from rotorfmu_fmu_runtime.slots import MAX_ROTORS
from rotorfmu_fmu_runtime.vehicle import allocation, check_vehicle, inertia, vehicle_variables
from rotorfmu_models.control_abstractions import MODES, VehicleControlParams, cmd_motor_speeds

COMMANDS = ("cmd_motor_speeds", "cmd_motor_thrusts", "cmd_thrust", "cmd_moment", "cmd_q", "cmd_w", "cmd_v", "cmd_acc")
GAINS = ("k_w", "k_v", "kp_att", "kd_att")


class ControlAbstraction(TableSlave):
    """Commanded rotor speeds from a command at any of RotorPy's control abstractions."""

    description = (
        "RotorPy 3.0.0's control abstractions (cmd_motor_speeds, cmd_motor_thrusts, cmd_ctbm, "
        "cmd_ctbr, cmd_ctatt, cmd_vel, cmd_acc) mapped to commanded rotor speeds"
    )

    VARIABLES = [
        integer(
            "control_abstraction",
            PARAMETER,
            "0 cmd_motor_speeds, 1 cmd_motor_thrusts, 2 cmd_ctbm, 3 cmd_ctbr, 4 cmd_ctatt, 5 cmd_vel, 6 cmd_acc",
            start=0,
            min=0,
            max=len(MODES) - 1,
        ),
        *vehicle_variables(),
        real("k_w", PARAMETER, "body-rate gain of cmd_ctbr", "1/s", start=1.0, min=0.0),
        real("k_v", PARAMETER, "velocity gain of cmd_vel", "1/s", start=10.0, min=0.0),
        real("kp_att", PARAMETER, "attitude gain of cmd_ctatt, cmd_vel, cmd_acc", "1/s2", start=3000.0, min=0.0),
        real("kd_att", PARAMETER, "body-rate damping of cmd_ctatt, cmd_vel, cmd_acc", "1/s", start=360.0, min=0.0),
        *vector(real, "x", 3, INPUT, "position, world (not used by any abstraction)", "m"),
        *vector(real, "v", 3, INPUT, "velocity, world", "m/s"),
        *vector(
            real, "q", 4, INPUT, "attitude quaternion (qx, qy, qz, qw), body to world", "1", start=[0.0, 0.0, 0.0, 1.0]
        ),
        *vector(real, "w", 3, INPUT, "body rates", "rad/s"),
        *vector(real, "cmd_motor_speeds", MAX_ROTORS, INPUT, "command: rotor speeds", "rad/s"),
        *vector(real, "cmd_motor_thrusts", MAX_ROTORS, INPUT, "command: rotor thrusts", "N"),
        real("cmd_thrust", INPUT, "command: collective thrust", "N"),
        *vector(real, "cmd_moment", 3, INPUT, "command: body moment", "N.m"),
        *vector(
            real, "cmd_q", 4, INPUT, "command: attitude quaternion (qx, qy, qz, qw)", "1", start=[0.0, 0.0, 0.0, 1.0]
        ),
        *vector(real, "cmd_w", 3, INPUT, "command: body rates", "rad/s"),
        *vector(real, "cmd_v", 3, INPUT, "command: velocity, world", "m/s"),
        *vector(real, "cmd_acc", 3, INPUT, "command: acceleration, world", "m/s2"),
        *vector(
            real,
            "motor_speeds_command",
            MAX_ROTORS,
            OUTPUT,
            "commanded rotor speed (unclipped)",
            "rad/s",
            depends=("v", "q", "w") + COMMANDS,
        ),
    ]

    def check_parameters(self):
        check_vehicle(self.value)

    def prepare(self):
        v = self.value
        self.mode = MODES[v("control_abstraction")]
        self.params = VehicleControlParams(
            v("mass"),
            inertia(v),
            v("k_eta"),
            allocation(v),
            k_w=v("k_w"),
            k_v=v("k_v"),
            kp_att=v("kp_att"),
            kd_att=v("kd_att"),
            gravity=v("g"),
        )
        self.n = v("num_rotors")
        s = self.slots
        self.s_state = [s[name] for name in ("v", "q", "w")]
        self.s_cmd = {name: s[name] for name in COMMANDS}
        for name in ("cmd_motor_speeds", "cmd_motor_thrusts"):
            self.s_cmd[name] = slice(s[name].start, s[name].start + self.n)
        first = s["motor_speeds_command"].start
        self.s_out = slice(first, first + self.n)

    def step(self, t, h):
        pass

    def update_outputs(self):
        values = self.values
        v, q, w = (values[s] for s in self.s_state)
        control = {name: values[s] for name, s in self.s_cmd.items()}
        values[self.s_out] = cmd_motor_speeds(self.mode, self.params, v, q, w, control)
