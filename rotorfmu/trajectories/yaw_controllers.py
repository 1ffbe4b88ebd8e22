"""``rotorpy.trajectories.yaw_controllers``: facing the direction of travel,
:class:`rotorfmu.trajectories.ForwardYaw`."""

from . import ForwardYaw

__all__ = ["ForwardYaw"]
