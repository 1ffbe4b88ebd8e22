"""Rotor slots: FMUs have room for MAX_ROTORS rotors, ``num_rotors`` of them used.

Slots 1..num_rotors hold the active rotors (direction +1 or -1); the remaining slots
must be empty (direction 0, position zero), so that a rotor count which does not match
the geometry is caught instead of silently dropping or inventing a rotor.
"""

from .errors import ParameterError

if __package__ and __package__.startswith("rotorfmu."):
    from ..models.checks import MAX_ROTORS
else:
    from rotorfmu_models.checks import MAX_ROTORS

__all__ = ["MAX_ROTORS", "check_rotor_slots"]


def check_rotor_slots(num_rotors, positions, directions):
    """Check that ``num_rotors`` matches the filled slots.

    Parameters
    ----------
    num_rotors : int
        The declared rotor count (its range is checked by the caller).
    positions : sequence of MAX_ROTORS 3-sequences
        ``rotor_pos[i,1..3]``.
    directions : sequence of MAX_ROTORS ints
        ``rotor_directions[i]``.

    Raises
    ------
    ParameterError
        Naming ``num_rotors``, its value and the slot that disagrees.
    """
    for i, (r, d) in enumerate(zip(positions, directions), start=1):
        if i <= num_rotors and d not in (1, -1):
            raise ParameterError(
                "num_rotors",
                num_rotors,
                f"num_rotors matches the rotor geometry (rotor {i} is active, so "
                f"rotor_directions[{i}] must be +1 or -1, not {d!r})",
            )
        if i > num_rotors and (d != 0 or any(c != 0 for c in r)):
            what = f"rotor_directions[{i}] = {d!r}" if d != 0 else f"rotor_pos[{i},:] = {list(r)!r}"
            raise ParameterError(
                "num_rotors",
                num_rotors,
                f"num_rotors matches the rotor geometry (slot {i} is unused, so it needs "
                f"direction 0 and position 0, but {what})",
            )
