"""``rotorpy.vehicles.multirotor``: a re-export of :mod:`rotorfmu.frontend.multirotor`."""

from ..frontend.multirotor import Multirotor, quat_dot

# RotorPy's batched classes (rotorfmu.batch): a batch of vehicles, each on its own FMUs
from ..batch.vehicle import BatchedMultirotor, BatchedMultirotorParams  # noqa: E402

__all__ = ["Multirotor", "quat_dot", "BatchedMultirotorParams", "BatchedMultirotor"]
