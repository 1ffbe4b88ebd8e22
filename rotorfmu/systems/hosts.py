"""The communication step at which a fixed-step Jacobi host flies a system.

rotorfmu's sampled components (SE3Controller, WindUKF, IMU, Mocap, RangeSensor) take
their samples by time at their ``sampling_rate``, whatever the communication step, so
a finer step leaves their samples where they are: a Gauss-Seidel master flies the same
flight at any step that divides the sample period (4.7e-8 m apart over 10 s on the
default system, the vehicle's RK4 grid). A Jacobi master (libcosim, Ecos) reads every
output before any input is set, so each feedthrough connection delays by one
communication step; on the quadrotor's loop (controller -> motors -> vehicle) the
command reaches the motors about one step late, which at 10 ms destabilises the
attitude loop (its delay margin at 100 Hz is 6.1 ms). At a fifth of the
sample period the delay is small against the loop's delay margin and the Jacobi flight
stays within 0.5 mm of the Gauss-Seidel one (docs/architecture.md, "Jacobi hosts").
Only sampled components on a feedback loop count: a sensor whose outputs never reach the
vehicle's inputs cannot destabilise the flight, and it samples at least as often as at the
system's own step (the Jacobi step never exceeds it).
"""

import math

# communication steps per sample period of the fastest sampled component, for Jacobi hosts
JACOBI_STEPS_PER_SAMPLE = 5
# a step within this relative slack of the Jacobi step is that step
_SLACK = 1e-9


def sample_rates(system, parameters=None):
    """``{component: sampling_rate}`` of the components that sample by time.

    Parameters
    ----------
    system : rotorfmu.cosim.system.System
        A loaded system.
    parameters : dict, optional
        ``{"component.variable": value}`` overriding the system's values (``--set``).

    Returns
    -------
    dict
        Samples per second, from the last value bound to each component's
        ``sampling_rate`` parameter, else its FMU's start value.
    """
    parameters = parameters or {}
    rates = {}
    for info in system.components:
        variable = info.variables.get("sampling_rate")
        if variable is None or variable.causality != "parameter":
            continue
        rate = variable.start
        for bound, value, _ in info.values:
            if getattr(bound, "name", bound) == "sampling_rate":
                rate = value
        rate = parameters.get(f"{info.name}.sampling_rate", rate)
        try:
            rate = float(rate)
        except (TypeError, ValueError):
            continue
        if rate > 0:
            rates[info.name] = rate
    return rates


def in_loop(system):
    """Names of the components on a feedback loop: links lead from their outputs back to their inputs.

    Parameters
    ----------
    system : rotorfmu.cosim.system.System
        A loaded system.

    Returns
    -------
    set of str
        On the quadrotor: the vehicle, the motors, the controller and whatever feeds the controller
        from the vehicle (an estimator the controller reads); not a sensor nobody reads.
    """
    after = {info.name: set() for info in system.components}
    for link in system.links:
        after[link.source.name].add(link.target.name)
    looped = set()
    for name in after:
        seen, todo = set(), list(after[name])
        while todo:
            here = todo.pop()
            if here not in seen:
                seen.add(here)
                todo.extend(after[here])
        if name in seen:
            looped.add(name)
    return looped


def loop_rates(system, parameters=None):
    """``{component: sampling_rate}`` of the sampled components on a feedback loop (:func:`in_loop`)."""
    looped = in_loop(system)
    return {name: rate for name, rate in sample_rates(system, parameters).items() if name in looped}


def jacobi_step(system, parameters=None):
    """The largest communication step at which a Jacobi master flies ``system``.

    The system's step divided by the smallest whole number that makes it at most a fifth
    of the sample period of its fastest sampled component on a feedback loop
    (:func:`loop_rates`; so it divides the system's grid); the system's step if nothing on
    a loop samples by time.

    Returns
    -------
    float
        The step, s.
    """
    rates = loop_rates(system, parameters)
    if not rates:
        return system.step_size
    n = math.ceil(system.step_size * max(rates.values()) * JACOBI_STEPS_PER_SAMPLE - _SLACK)
    return system.step_size / max(1, n)


def jacobi_refusal(system, step, parameters=None):
    """Why a Jacobi master cannot fly ``system`` at ``step`` (one line), or None if it can."""
    limit = jacobi_step(system, parameters)
    if step <= limit * (1.0 + _SLACK):
        return None
    rates = loop_rates(system, parameters)
    fastest = max(rates, key=rates.get)
    return (
        f"--algorithm jacobi at step {step:g} s: Jacobi delays each feedthrough connection by one step, too "
        f"much for the loop through {fastest!r} (sampled at {rates[fastest]:g} Hz); use --step {limit:g} or "
        "less (the step rotorfmu pack declares)"
    )
