"""Trajectory FMU: RotorPy's reference trajectories as flat outputs of time.

``kind`` picks hover, 3-D circle, 2-D Lissajous, constant speed or minimum snap: entry
``kind`` of the registry ``rotorfmu_models.kinds.TRAJECTORIES`` checks the parameters it
reads and makes the trajectory (``rotorfmu_models.trajectories``,
``rotorfmu_models.minsnap``). No inputs: the outputs at a communication point t are the flat
outputs at t (evaluated at initialisation and at the end of every doStep). The yaw
derivatives are the true ones (RotorPy's yaw_ddot is wrong). See fmus/README.md.
"""

from rotorfmu_fmu_runtime import OUTPUT, PARAMETER, TableSlave, boolean, integer, matrix, real, vector
from rotorfmu_models.kinds import TRAJECTORIES, numbered
from rotorfmu_models.trajectories import FLAT_LAYOUT, ForwardYaw

MAX_WAYPOINTS = 32
TWO_PI = 6.283185307179586

OUTPUTS = FLAT_LAYOUT  # name, size, unit of each flat output


def _outputs():
    out = []
    for name, n, unit in OUTPUTS:
        what = f"flat output {name}"
        out += [real(name, OUTPUT, what, unit)] if n == 1 else vector(real, name, n, OUTPUT, what + ", world", unit)
    return out


class Trajectory(TableSlave):
    """Reference trajectory: position, four derivatives, yaw and two derivatives."""

    description = (
        "Reference trajectories of RotorPy 3.0.0 (hover, circle, Lissajous, constant speed, "
        "minimum snap through waypoints) as flat outputs, with correct yaw derivatives"
    )

    VARIABLES = [
        integer("kind", PARAMETER, numbered(TRAJECTORIES), start=0, min=0, max=len(TRAJECTORIES) - 1),
        # hover
        *vector(real, "x0", 3, PARAMETER, "hover: position to hold", "m", start=0.0),
        # circle
        *vector(real, "center", 3, PARAMETER, "circle: centre c", "m", start=0.0),
        *vector(real, "radius", 3, PARAMETER, "circle: radius per axis", "m", start=1.0),
        *vector(real, "freq", 3, PARAMETER, "circle: frequency per axis", "Hz", start=0.2),
        boolean("yaw_bool", PARAMETER, "circle and Lissajous: sinusoidal yaw instead of 0", start=False),
        # Lissajous
        real("A", PARAMETER, "Lissajous: amplitude on x", "m", start=1.0),
        real("B", PARAMETER, "Lissajous: amplitude on y", "m", start=1.0),
        real("a", PARAMETER, "Lissajous: angular frequency on x", "rad/s", start=1.0),
        real("b", PARAMETER, "Lissajous: angular frequency on y", "rad/s", start=1.0),
        real("delta", PARAMETER, "Lissajous: phase of x", "rad", start=0.0),
        real("x_offset", PARAMETER, "Lissajous: centre x", "m", start=0.0),
        real("y_offset", PARAMETER, "Lissajous: centre y", "m", start=0.0),
        real("height", PARAMETER, "Lissajous: height", "m", start=0.0),
        # constant speed
        *vector(real, "init_pos", 3, PARAMETER, "constant speed: start", "m", start=0.0),
        real("dist", PARAMETER, "constant speed: distance", "m", start=1.0),
        real("speed", PARAMETER, "constant speed: speed", "m/s", start=1.0),
        integer("axis", PARAMETER, "constant speed: axis (0 x, 1 y, 2 z; RotorPy's numbering)", start=0),
        # minimum snap
        integer("num_waypoints", PARAMETER, "minimum snap: waypoints used (rows 1..num_waypoints)", start=2),
        *matrix(
            real,
            "waypoints",
            MAX_WAYPOINTS,
            3,
            PARAMETER,
            "minimum snap: waypoint",
            "m",
            start=[(0.0, 0.0, 0.0), (1.0, 0.0, 0.0)] + [(0.0, 0.0, 0.0)] * (MAX_WAYPOINTS - 2),
        ),
        *vector(real, "yaw_angles", MAX_WAYPOINTS, PARAMETER, "minimum snap: yaw at the waypoint", "rad", start=0.0),
        real("v_avg", PARAMETER, "minimum snap: average speed (segment time = length / v_avg)", "m/s", start=1.0),
        *vector(real, "v_start", 3, PARAMETER, "minimum snap: velocity at the first waypoint", "m/s", start=0.0),
        *vector(real, "v_end", 3, PARAMETER, "minimum snap: velocity at the last waypoint", "m/s", start=0.0),
        real(
            "v_max", PARAMETER, "minimum snap: bound on each velocity component at segment midpoints", "m/s", start=3.0
        ),
        real(
            "yaw_rate_max", PARAMETER, "minimum snap: bound on the yaw rate at segment midpoints", "rad/s", start=TWO_PI
        ),
        *_outputs(),
        # added after the first release of the table, at its end so that no value reference moves
        integer(
            "yaw_mode",
            PARAMETER,
            "0 the kind's own yaw; face the direction of travel: 1 with RotorPy's "
            "backward-difference yaw rate (yaw_traj='forward'), 2 with the exact yaw rate and acceleration",
            start=0,
            min=0,
            max=2,
        ),
        real(
            "yaw_speed_threshold",
            PARAMETER,
            "forward yaw: below this horizontal speed the heading is held",
            "m/s",
            start=1e-2,
            min=0.0,
        ),
    ]

    def check_parameters(self):
        TRAJECTORIES[self.value("kind")].check(self.value)

    def prepare(self):
        v = self.value
        self.trajectory = TRAJECTORIES[v("kind")].make(v)
        mode = v("yaw_mode")
        self.forward = ForwardYaw(v("yaw_speed_threshold"), exact=mode == 2) if mode else None
        s = self.slots
        self.s_out = [s[name] for name, _, _ in OUTPUTS]

    def _write(self, t):
        flat = self.trajectory.evaluate(t)
        if self.forward is not None:
            flat = self.forward.apply(flat, t)
        values = self.values
        for slot, value in zip(self.s_out, flat):
            values[slot] = value

    def start(self):
        self._write(self.start_time)

    def step(self, t, h):
        self._write(t + h)

    def internal_state(self):
        return {"heading": self.forward.heading, "previous": self.forward.previous} if self.forward else None

    def restore_internal_state(self, data):
        if self.forward is not None:
            self.forward.heading = data["heading"]
            self.forward.previous = tuple(data["previous"]) if data["previous"] is not None else None
