"""RotorPy's Dryden gusts (rotorfmu.wind.dryden_winds) against RotorPy 3.0.0's own, and the mix-up warning."""

import warnings

import numpy as np
import pytest

from rotorfmu.wind.dryden_winds import DrydenGust, DrydenGustLP
from support.rotorpy_gusts import rotorpy_dryden_gust

SIGMA = np.array([30.0, 45.0, 60.0])  # RotorPy's wind example draws U(30, 60)


def series(make, n, seed):
    np.random.seed(seed)
    gust = make()
    return np.array([gust.update(0.01 * k, np.zeros(3)) for k in range(n)])


@pytest.mark.parametrize("dt", [0.01, 0.1])  # 0.1 s: RotorPy's 0.05 s sub-steps
def test_same_draws_give_rotorpys_gusts(dt):
    TheirGust = rotorpy_dryden_gust()  # RotorPy's own class, with or without torch installed

    ours = series(lambda: DrydenGust(dt=dt, avg_wind=[1, -2, 0], sig_wind=SIGMA, altitude=3.0), 2000, 7)
    theirs = series(lambda: TheirGust(dt=dt, avg_wind=np.array([1, -2, 0]), sig_wind=SIGMA, altitude=3.0), 2000, 7)
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-9)


def autocorrelation(x, lag):
    x = x - x.mean(axis=0)
    return (x[:-lag] * x[lag:]).mean(axis=0) / x.var(axis=0)


def test_statistics_match_rotorpys_on_independent_draws():
    """Different seeds: RMS and correlation time of RotorPy's sig_wind meaning (gusts of 1-3 m/s RMS at sigma 30-60)."""
    TheirGust = rotorpy_dryden_gust()  # RotorPy's own class, with or without torch installed

    # at 0.5 m altitude the scale lengths are 0.5 m and 3.9 m: correlation times of 1-8 s, so 1000 s of gusts
    # give the RMS to about 10 %
    n, skip = 100000, 2000
    ours = series(lambda: DrydenGust(dt=0.01, sig_wind=SIGMA, altitude=0.5), n, 1)[skip:]
    theirs = series(lambda: TheirGust(dt=0.01, avg_wind=np.zeros(3), sig_wind=SIGMA, altitude=0.5), n, 2)[skip:]
    rms_ours, rms_theirs = ours.std(axis=0), theirs.std(axis=0)
    print("RMS gust, ours", rms_ours, "RotorPy", rms_theirs)
    assert np.all(rms_theirs < 3.0) and np.all(rms_theirs > 0.1)
    np.testing.assert_allclose(rms_ours, rms_theirs, rtol=0.2)  # about 10 % sampling error each
    for lag in (10, 100):
        np.testing.assert_allclose(autocorrelation(ours, lag), autocorrelation(theirs, lag), atol=0.15)


def test_low_pass_is_rotorpys_documented_filter():
    TheirGust = rotorpy_dryden_gust()  # RotorPy's own class, with or without torch installed

    tau, dt = 0.2, 0.01
    ours = series(lambda: DrydenGustLP(dt=dt, sig_wind=SIGMA, tau=tau), 500, 3)
    np.random.seed(3)
    gust = TheirGust(dt=dt, avg_wind=np.zeros(3), sig_wind=SIGMA)
    previous, expected = gust.update(0, None), []
    for _ in range(500):
        previous = (1 - dt / tau) * previous + dt / tau * gust.update(0, None)
        expected.append(previous)
    np.testing.assert_allclose(ours, expected, atol=1e-9)
    assert ours.std(axis=0).max() < series(lambda: DrydenGust(dt=dt, sig_wind=SIGMA), 500, 3).std(axis=0).max()


def test_rotorpy_sized_sigma_on_the_mil_model_warns():
    from rotorfmu.wind import DrydenGust as MilDryden

    with pytest.warns(UserWarning, match="rotorfmu.wind.dryden_winds.DrydenGust"):
        MilDryden(dt=0.01, sig_wind=[30, 30, 30])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        MilDryden(dt=0.01, sig_wind=[1, 1, 0.5])
        DrydenGust(dt=0.01, sig_wind=SIGMA)


def test_rotorpys_dryden_in_an_environment_is_a_gust_not_a_gale():
    """The issue's case: RotorPy's wind example's sig_wind in RotorPy's meaning; the vehicle holds its hover."""
    from rotorfmu.controllers.quadrotor_control import SE3Control
    from rotorfmu.environments import Environment
    from rotorfmu.trajectories.hover_traj import HoverTraj
    from rotorfmu.vehicles.hummingbird_params import quad_params
    from rotorfmu.vehicles.multirotor import Multirotor

    np.random.seed(0)
    x0 = {
        "x": np.zeros(3),
        "v": np.zeros(3),
        "q": np.array([0, 0, 0, 1.0]),
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(4, 469.2),
    }
    env = Environment(
        vehicle=Multirotor(quad_params, initial_state=x0),
        controller=SE3Control(quad_params),
        trajectory=HoverTraj(),
        sim_rate=100,
        wind_profile=DrydenGust(dt=0.01, avg_wind=[1.0, -0.5, 0], sig_wind=SIGMA),
    )
    results = env.run(t_final=3)
    gust = results["state"]["wind"] - [1.0, -0.5, 0]
    assert results["exit"].name == "TIMEOUT" and 0 < np.abs(gust).max() < 3.0
    assert np.linalg.norm(results["state"]["x"], axis=1).max() < 0.5
