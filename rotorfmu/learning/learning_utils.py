"""RotorPy's domain randomisation of the vehicle (``rotorpy.learning.learning_utils``).

``randomized_params(nominal, ranges, rng)`` draws, each uniformly in its range and in
RotorPy's order: ``mass``; ``k_eta`` (no lower than what hovers the drawn mass at
``rotor_speed_max / 1.2``, as RotorPy keeps a margin), ``k_m``; ``Ixx``, ``Iyy``, ``Izz``;
``tau_m``; ``motor_noise`` (the ``motor_noise_std`` of ``quad_params``). Keys absent from
``ranges`` keep their nominal values.
"""

import copy

from ..models.multirotor import GRAVITY

#: RotorPy's default ranges for the Crazyflie.
crazyflie_randomizations = {"mass": [0.027, 0.033], "k_eta": [2.1e-8, 2.5e-8]}
KNOWN = ("mass", "k_eta", "k_m", "Ixx", "Iyy", "Izz", "tau_m", "motor_noise")


def randomized_params(nominal, ranges, rng):
    """A copy of ``nominal`` (RotorPy ``quad_params``) with the parameters in ``ranges`` drawn from ``rng``.

    Parameters
    ----------
    nominal : dict
    ranges : dict
        ``{name: [low, high]}`` for names in :data:`KNOWN`.
    rng : numpy.random.Generator

    Raises
    ------
    ValueError
        For an unknown name or a range whose low end is above its high end.
    """
    for name, bounds in ranges.items():
        if name not in KNOWN:
            raise ValueError(f"randomization_ranges: unknown parameter {name!r}; known: {', '.join(KNOWN)}")
        if len(bounds) != 2 or not bounds[0] <= bounds[1]:
            raise ValueError(f"randomization_ranges[{name!r}] = {bounds!r}: expected [low, high] with low <= high")
    params = copy.deepcopy(nominal)
    min_k_eta = 0.0
    if "mass" in ranges:
        params["mass"] = float(rng.uniform(*ranges["mass"]))
        min_k_eta = params["mass"] * GRAVITY / 4 / (params["rotor_speed_max"] / 1.2) ** 2
    if "k_eta" in ranges:
        params["k_eta"] = float(rng.uniform(max(ranges["k_eta"][0], min_k_eta), ranges["k_eta"][1]))
    if "k_m" in ranges:
        params["k_m"] = float(rng.uniform(*ranges["k_m"]))
    for name in ("Ixx", "Iyy", "Izz"):
        if name in ranges:
            params[name] = float(rng.uniform(*ranges[name]))
    if "tau_m" in ranges:
        params["tau_m"] = float(rng.uniform(*ranges["tau_m"]))
    if "motor_noise" in ranges:
        params["motor_noise_std"] = float(rng.uniform(*ranges["motor_noise"]))
    return params
