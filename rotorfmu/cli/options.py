"""Checks of the options several commands share, run before anything runs."""

from ..errors import UserError


def check_algorithm(algorithm, system, parameters=None, varied=None):
    """Refuse ``--algorithm jacobi`` at a communication step too coarse for ``system``'s loop.

    A Jacobi master delays each feedthrough connection by one step; at a step coarser than
    :func:`rotorfmu.systems.hosts.jacobi_step` the vehicle falls out of the sky (exit 0,
    before this check). ``simulate`` and ``sweep`` both run it.

    Parameters
    ----------
    algorithm : str
        The ``--algorithm`` given; anything but ``"jacobi"`` passes (the master checks the name).
    system : rotorfmu.cosim.system.System
        The loaded system, at the ``--step`` given (its ``step_size``).
    parameters : dict, optional
        ``{"component.variable": value}`` of ``--set``.
    varied : dict, optional
        ``{"component.variable": (start, stop[, n])}`` of ``--vary``: a varied ``sampling_rate``
        counts at its largest value.

    Raises
    ------
    UserError
        One line naming the component, its rate and the ``--step`` that flies.
    """
    from ..systems.hosts import jacobi_refusal

    if algorithm != "jacobi":
        return
    worst = dict(parameters or {})
    for name, spec in (varied or {}).items():
        if name.rsplit(".", 1)[-1] == "sampling_rate":
            worst[name] = max(spec[0], spec[1])
    refusal = jacobi_refusal(system, system.step_size, worst)
    if refusal:
        raise UserError(refusal)
