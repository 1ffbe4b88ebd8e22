"""The system an Environment runs: kept for its old import path; the code is :mod:`rotorfmu.systems.quadrotor`."""

from ..systems.ports import FLAT_OUTPUTS
from ..systems.quadrotor import (
    _SYSTEMS,
    SCRIPTS,
    Layout,
    cached_system,
    column_index,
    command_sizes,
    connections,
    fmu_paths,
    recorded,
    structure,
)

FLAT_VECTORS = FLAT_OUTPUTS.bases[:5]
FLAT_SCALARS = FLAT_OUTPUTS.bases[5:]
STATE = (("x", 3), ("v", 3), ("q", 4), ("w", 3))
IMU_OUTPUTS = ("accel", "gyro", "accel_true", "gyro_true")
MOCAP_OUTPUTS = (("x_measured", 3), ("v_measured", 3), ("q_measured", 4), ("w_measured", 3))

__all__ = [
    "SCRIPTS",
    "Layout",
    "cached_system",
    "column_index",
    "command_sizes",
    "connections",
    "fmu_paths",
    "recorded",
    "structure",
    "_SYSTEMS",
    "FLAT_VECTORS",
    "FLAT_SCALARS",
    "STATE",
    "IMU_OUTPUTS",
    "MOCAP_OUTPUTS",
]
