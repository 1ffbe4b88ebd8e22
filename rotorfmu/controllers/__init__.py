"""``rotorpy.controllers``: controllers: RotorPy's SE(3) controller in :mod:`.quadrotor_control`."""
