"""Seeded random streams for stochastic FMUs, and their JSON-safe state.

Every stochastic FMU has an Integer parameter ``seed``; a master's ``--seed N`` gives
all of them the same N. So that two FMUs given one seed still draw independent noise
(an IMU and a mocap fed the same Gaussian sequence would have correlated errors),
each FMU seeds ``random.Random`` with a string naming its stream, ``"<stream>:<seed>"``
(Python hashes a string seed with SHA-512: the same on every platform and run).
"""

import random


def generator(stream, seed):
    """``random.Random("<stream>:<seed>")``; ``stream`` is the FMU's model identifier."""
    return random.Random(f"{stream}:{int(seed)}")


def get_state(rng):
    """The generator's state as JSON-safe lists."""
    version, internal, gauss_next = rng.getstate()
    return [version, list(internal), gauss_next]


def set_state(rng, state):
    """Restore what :func:`get_state` returned."""
    version, internal, gauss_next = state
    rng.setstate((version, tuple(internal), gauss_next))
