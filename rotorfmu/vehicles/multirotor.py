"""``rotorpy.vehicles.multirotor``: a re-export of :mod:`rotorfmu.frontend.multirotor` and of
RotorPy's batched classes (:mod:`rotorfmu.batch.vehicle`)."""

from ..batch.vehicle import BatchedMultirotor, BatchedMultirotorParams
from ..frontend.multirotor import Multirotor, quat_dot

__all__ = ["Multirotor", "quat_dot", "BatchedMultirotorParams", "BatchedMultirotor"]
