"""Altimeter FMU: the range to the ground along the body -z axis (rotorfmu_models.altimeter)."""

from rotorfmu_fmu_runtime import INPUT, OUTPUT, PARAMETER, TableSlave, real, vector
from rotorfmu_models import checks
from rotorfmu_models.altimeter import slant_range


class Altimeter(TableSlave):
    """Range finder pointing along the body -z axis."""

    description = "Altimeter: distance to the ground plane along the body -z axis"

    VARIABLES = [
        real("max_range", PARAMETER, "largest range reported", "m", start=4.0),
        *vector(real, "x", 3, INPUT, "position, world", "m"),
        *vector(
            real, "q", 4, INPUT, "attitude quaternion (qx, qy, qz, qw), body to world", "1", start=[0.0, 0.0, 0.0, 1.0]
        ),
        real("range", OUTPUT, "distance to z = 0 along the body -z axis", "m", depends=("x", "q")),
    ]

    def check_parameters(self):
        checks.positive("max_range", self.value("max_range"))

    def step(self, t, h):
        pass

    def update_outputs(self):
        self.values[self.slots["range"]] = slant_range(self.value("x"), self.value("q"), self.value("max_range"))
