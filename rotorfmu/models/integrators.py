"""Fixed-step integration of ``dy/dt = f(t, y)`` with y a flat list of floats."""

import math


def rk4_step(f, t, y, h):
    """One classical Runge-Kutta step of length h from (t, y); returns y(t + h)."""
    k1 = f(t, y)
    k2 = f(t + 0.5 * h, [yi + 0.5 * h * ki for yi, ki in zip(y, k1)])
    k3 = f(t + 0.5 * h, [yi + 0.5 * h * ki for yi, ki in zip(y, k2)])
    k4 = f(t + h, [yi + h * ki for yi, ki in zip(y, k3)])
    return [yi + h / 6.0 * (a + 2.0 * b + 2.0 * c + d) for yi, a, b, c, d in zip(y, k1, k2, k3, k4)]


def rk4(f, t, y, h, substeps=1):
    """Integrate from t to t + h in ``substeps`` equal RK4 steps."""
    dt = h / substeps
    for k in range(substeps):
        y = rk4_step(f, t + k * dt, y, dt)
    return y


def rk4_substeps(tau_m, step, loop_rate=0.0):
    """RK4 sub-steps of the Multirotor FMU per communication step: max(ceil(2 step / tau_m), ceil(step loop_rate)).

    At least two sub-steps per motor time constant, so the rotor speed's exponential is
    resolved (the Hummingbird, tau_m = 5 ms, at 100 Hz: 4 sub-steps, 4e-6 m from
    RotorPy where 2 gave 6e-5 m); and at least one per 1/loop_rate for the fastest gain
    of the feedback (1/s): a sampled loop with gain x step near or above 1 amplifies
    integration errors, and RK4's error falls 16-fold per halving of the sub-step.

    Parameters
    ----------
    tau_m : float
        Motor time constant, s.
    step : float
        Communication step, s.
    loop_rate : float
        Fastest feedback gain, 1/s (e.g. the SE(3) controller's kd_att).
    """
    return max(1, math.ceil(2.0 * step / tau_m - 1e-9), math.ceil(step * loop_rate - 1e-9))
