"""``rotorpy.controllers.quadrotor_control``: RotorPy's geometric controller, :class:`rotorfmu.SE3Control`
(the SE3Controller FMU)."""

from ..batch.controller import BatchedSE3Control
from ..frontend.controller import SE3Control

__all__ = ["SE3Control", "BatchedSE3Control"]
