"""Fixed-step integration of ``dy/dt = f(t, y)`` with y a flat list of floats."""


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
