"""Wind equations: RotorPy 3.0.0's deterministic profiles, and Dryden statistics against MIL-F-8785C."""

import math
import random

import casadi as ca
import numpy as np
import pytest
from rotorpy.wind.default_winds import ConstantWind, NoWind, SinusoidWind
from rotorpy.wind.default_winds import LadderWind as RotorPyLadderWind
from rotorpy.wind.spatial_winds import WindTunnel
from scipy import signal

from rotorfmu.models import wind


def test_none_and_constant():
    assert wind.no_wind() == tuple(NoWind().update(0.0, np.zeros(3)))
    assert wind.constant_wind(1, -2, 0.5) == tuple(ConstantWind(1, -2, 0.5).update(3.0, np.zeros(3)))


def test_sinusoid_equals_rotorpy(rng):
    A, f, p = np.array([1.0, 2.0, 0.3]), np.array([0.5, 1.3, 0.05]), np.array([0.5, 0.1, -2.0])
    oracle = SinusoidWind(A, f, p)
    for t in rng.uniform(0, 30, size=200):
        np.testing.assert_allclose(
            wind.sinusoid_wind(t, A, f, p), oracle.update(t, np.zeros(3)), rtol=1e-13, atol=1e-13
        )
    s = ca.SX.sym("t")
    fun = ca.Function("w", [s], [ca.vertcat(*wind.sinusoid_wind(s, A, f, p))])
    np.testing.assert_allclose(np.array(fun(1.7)).ravel(), wind.sinusoid_wind(1.7, A, f, p), rtol=1e-15)


@pytest.mark.parametrize("direction", [(1.0, 0.0, 0.0), (1.0, 2.0, -0.5), (0.3, 0.4, 0.0)])
def test_wind_tunnel_equals_rotorpy(direction, rng):
    oracle = WindTunnel(mag=2.5, dir=np.array(direction), radius=0.8)
    for _ in range(300):
        x = rng.uniform(-2, 2, size=3)
        np.testing.assert_allclose(wind.wind_tunnel(x, 2.5, direction, 0.8), oracle.update(0.0, x), rtol=1e-15)


def test_ladder_equals_rotorpy():
    kwargs = dict(
        min=np.array([-1.0, 0.0, 2.0]),
        max=np.array([1.0, 3.0, 2.0]),
        duration=np.array([0.5, 0.73, 1.0]),
        Nstep=np.array([5, 4, 1]),
    )
    oracle = RotorPyLadderWind(**kwargs)
    ours = wind.LadderWind(**{k: v.tolist() for k, v in kwargs.items()})
    for k in range(1, 1200):  # RotorPy's loop: t accumulated, first call at 0.01
        t = k * 0.01
        np.testing.assert_array_equal(ours.update(t), oracle.update(t, np.zeros(3)), err_msg=f"t={t}")


def test_ladder_random_and_checks():
    picks = iter([2, 0, 1, 3, 3, 3])
    ladder = wind.LadderWind(
        min=(0, 0, 0), max=(3, 3, 3), duration=(1, 10, 10), Nstep=(4, 4, 4), random_index=lambda n: next(picks)
    )
    assert ladder.update(0.0) == (2.0, 0.0, 1.0)
    assert ladder.update(1.0) == (3.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="Nstep"):
        wind.LadderWind(Nstep=(0, 1, 1))
    with pytest.raises(ValueError, match="max"):
        wind.LadderWind(min=(1, 0, 0), max=(0, 1, 1))
    assert wind.linspace(-1.0, 1.0, 5) == list(np.linspace(-1.0, 1.0, 5))


def test_scale_lengths_mil_f_8785c():
    L_u, L_v, L_w = wind.dryden_scale_lengths(2.0)
    assert L_w == pytest.approx(2.0, rel=1e-14)
    h = 2.0 / 0.3048
    assert L_u == L_v == pytest.approx(h / (0.177 + 0.000823 * h) ** 1.2 * 0.3048, rel=1e-14)
    assert L_u == pytest.approx(15.4, abs=0.1)  # RotorPy's 15.41 m (it uses 3.281 ft/m)
    assert wind.dryden_scale_lengths(1000.0) == pytest.approx((1750 * 0.3048,) * 3, rel=1e-14)
    mid = wind.dryden_scale_lengths(1500 * 0.3048)
    low, high = wind.dryden_scale_lengths(1000 * 0.3048), wind.dryden_scale_lengths(2000 * 0.3048)
    assert mid == pytest.approx(tuple(0.5 * (a + b) for a, b in zip(low, high)), rel=1e-12)
    with pytest.raises(ValueError, match="altitude"):
        wind.dryden_scale_lengths(0.0)
    su, sv, sw = wind.dryden_low_altitude_intensities(15.0, 2.0)
    assert sw == pytest.approx(1.5) and su == sv == pytest.approx(1.5 / (0.177 + 0.000823 * h) ** 0.4)


def test_psd_integrates_to_the_variance():
    from scipy.integrate import quad

    for component in "uvw":
        total, _ = quad(lambda w, component=component: wind.dryden_psd(component, w, 1.7, 0.8), 0, np.inf, limit=200)
        assert total == pytest.approx(1.7**2, rel=1e-8)


@pytest.mark.parametrize("h_over_T", [1e-6, 1e-3, 0.3, 0.49, 0.51, 2.0, 30.0])
def test_exact_discretisation_is_stationary(h_over_T):
    """Phi P Phi^T + Q_h = P and c Phi^k P c^T = R(k h): the sampled process is the continuous one, exactly."""
    T = 1.3
    h = h_over_T * T
    Phi, L = (np.array(m) for m in wind.second_order_step(T, h))
    P = np.array([[0.5, 0.25], [0.25, 0.25]])
    np.testing.assert_allclose(Phi @ P @ Phi.T + L @ L.T, P, rtol=1e-12, atol=1e-15)
    c = np.array([math.sqrt(3), 1 - math.sqrt(3)])
    for k in range(6):
        lag = np.linalg.matrix_power(Phi, k)
        assert c @ lag @ P @ c == pytest.approx(wind.dryden_autocorrelation("v", k * h, 1.0, T), rel=1e-10, abs=1e-14)
    a, b = wind.first_order_step(T, h)
    assert a * a + b * b == pytest.approx(1.0, rel=1e-15)
    assert a == pytest.approx(wind.dryden_autocorrelation("u", h, 1.0, T), rel=1e-15)
    # Q_h against a brute-force quadrature of exp(A s) B B^T exp(A s)^T (B scaled so q/T = 1).
    from scipy.integrate import quad_vec
    from scipy.linalg import expm

    A = np.array([[-1 / T, 0], [1 / T, -1 / T]])
    B = np.array([[1 / T], [0.0]]) * math.sqrt(T)
    Q, _ = quad_vec(lambda s: expm(A * s) @ B @ B.T @ expm(A * s).T, 0, h, epsabs=1e-16, epsrel=1e-12)
    np.testing.assert_allclose(L @ L.T, Q, rtol=1e-8, atol=1e-18)
    np.testing.assert_allclose(Phi, expm(A * h), rtol=1e-12, atol=1e-15)


def dryden(seed, **kwargs):
    r = random.Random(seed)
    defaults = dict(sigma=(1.5, 0.8, 0.4), airspeed=10.0, altitude=2.0, dt=0.01, noise=lambda: r.gauss(0.0, 1.0))
    defaults.update(kwargs)
    return wind.DrydenTurbulence(**defaults)


def run(model, n):
    out = np.empty((n, 3))
    for k in range(n):
        out[k] = model.gust()
        model.advance()
    return out


def test_long_run_standard_deviation_and_mean():
    model = dryden(7, mean=(2.0, -1.0, 0.3))
    n = 200_000  # 2000 s; T_u = 1.54 s, T_w = 0.2 s
    gusts = run(model, n)
    np.testing.assert_allclose(gusts.std(axis=0), model.sigma, rtol=0.05)
    assert model.wind() == pytest.approx(tuple(np.add(model.mean, model.gust())))


def test_ensemble_statistics_from_the_first_sample():
    """Stationary start: across independent seeds the variance is sigma^2 at t = 0 and later, and the
    autocorrelation follows R(tau); starting from rest (RotorPy's way) the variance builds up."""
    chains, steps = 3000, 60
    data = np.array([run(dryden(seed, airspeed=5.0, dt=0.02), steps) for seed in range(chains)])
    sigma = np.array([1.5, 0.8, 0.4])
    T = np.array(dryden(0, airspeed=5.0).time_constants)
    for k in (0, 30, 59):
        np.testing.assert_allclose(data[:, k].std(axis=0), sigma, rtol=0.05)
    for lag in (1, 5, 20, 50):
        measured = [np.corrcoef(data[:, 0, a], data[:, lag, a])[0, 1] for a in range(3)]
        expected = [wind.dryden_autocorrelation(c, lag * 0.02, 1.0, tc) for c, tc in zip("uvw", T)]
        np.testing.assert_allclose(measured, expected, atol=0.04)
    rest = np.array([run(dryden(seed, airspeed=5.0, dt=0.02, stationary_start=False), 3) for seed in range(300)])
    assert np.all(rest[:, 0] == 0.0) and rest[:, 2, 0].std() < 0.5 * sigma[0]


def test_autocorrelation_and_spectrum_of_a_long_run():
    dt, n = 0.05, 200_000  # 10^4 s
    model = dryden(11, airspeed=8.0, altitude=5.0, dt=dt)
    gusts = run(model, n)
    for axis, component in enumerate("uvw"):
        x = gusts[:, axis]
        s, T = model.sigma[axis], model.time_constants[axis]
        for lag in (1, 4, 10, 25):
            measured = np.mean(x[:-lag] * x[lag:])
            assert measured == pytest.approx(wind.dryden_autocorrelation(component, lag * dt, s, T), abs=0.06 * s * s)
        f, pxx = signal.welch(x, fs=1 / dt, nperseg=4096)  # one-sided, per Hz
        band = (f > 0.01) & (f < 2.0)
        # The exact sampled process' spectrum: the DTFT of R(k dt) (continuous spectrum folded at Nyquist).
        k = np.arange(-4000, 4001)
        R = np.array([wind.dryden_autocorrelation(component, kk * dt, s, T) for kk in k])
        expected = np.array([2 * dt * np.real(np.sum(R * np.exp(-2j * np.pi * fi * k * dt))) for fi in f[band]])
        ratio = pxx[band] / expected
        assert np.median(np.abs(ratio - 1)) < 0.1, component
        # Below Nyquist/4 that is the analytic Phi(omega) (per rad/s -> per Hz: x 2 pi).
        low = f[band] < 2.0
        analytic = np.array([2 * np.pi * wind.dryden_psd(component, 2 * np.pi * fi, s, T) for fi in f[band][low]])
        assert np.median(np.abs(expected[low] / analytic - 1)) < 0.02


def test_heading_rotates_the_horizontal_gust():
    a, b = dryden(3, heading=0.0), dryden(3, heading=math.pi / 2)
    for _ in range(10):
        wa, wb = a.advance(), b.advance()
        assert wb == pytest.approx((-wa[1], wa[0], wa[2]), abs=1e-14)


def test_reproducible_and_restorable():
    a, b = dryden(5), dryden(5)
    assert [a.advance() for _ in range(100)] == [b.advance() for _ in range(100)]
    r = random.Random(9)
    model = dryden(0, noise=lambda: r.gauss(0.0, 1.0))
    for _ in range(10):
        model.advance()
    saved, rng_state = list(model.state), r.getstate()
    first = [model.advance() for _ in range(5)]
    model.state, _ = saved, r.setstate(rng_state)
    assert [model.advance() for _ in range(5)] == first


def test_variable_step_keeps_the_statistics():
    model = dryden(1)
    one = [model.advance(0.01) for _ in range(3)]
    assert len(set(one)) == 3 and model._cached_h == 0.01
    model.advance(0.2)
    assert model._cached_h == 0.2


def test_dryden_checks():
    for kwargs, name in [({"airspeed": 0.0}, "airspeed"), ({"dt": -1.0}, "dt"), ({"sigma": (1, -1, 1)}, "sigma")]:
        with pytest.raises(ValueError, match=name):
            dryden(0, **kwargs)
