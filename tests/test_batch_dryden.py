"""RotorPy's batched Dryden gusts (``BatchedDrydenGust``, its batched ``DrydenGustLP``) against RotorPy 3.0.0's.

Seeded alike (``torch.manual_seed``), ours draws RotorPy's numbers from torch's generator and
runs the same Tustin filters; RotorPy's arithmetic is float32 for float32 inputs, so the
comparison uses float64 inputs (its sqrt(3) is still a float32: 3e-8 relative). Unseeded
or numpy, the draws are numpy's: the same statistics.
"""

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from rotorfmu.errors import UserError  # noqa: E402
from rotorfmu.wind import dryden_winds as ours  # noqa: E402

AVG = [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]
SIG = [[30.0, 30.0, 30.0], [10.0, 20.0, 30.0], [60.0, 0.0, 5.0], [1.0, 1.0, 1.0]]
ALTITUDE = [2.0, 3.0, 4.0, 10.0]


def _series(module, name, steps=300, seed=7, **options):
    torch.manual_seed(seed)
    wind = getattr(module, name)(
        dt=options.pop("dt", 0.01),
        avg_wind=torch.tensor(AVG, dtype=torch.double),
        sig_wind=torch.tensor(SIG, dtype=torch.double),
        **options,
    )
    return wind, torch.stack([wind.update(0.0, None) for _ in range(steps)]).double().numpy()


@pytest.mark.parametrize("dt", [0.01, 0.1])  # 0.1 s: split into RotorPy's 0.05 s filter steps
def test_seeded_gusts_are_rotorpys(dt):
    from rotorpy.wind import dryden_winds as theirs

    altitude = torch.tensor(ALTITUDE, dtype=torch.double)
    _, a = _series(theirs, "BatchedDrydenGust", dt=dt, altitude=altitude)
    wind, b = _series(ours, "BatchedDrydenGust", dt=dt, altitude=altitude)
    assert b.shape == (300, 4, 3)
    assert np.abs(a - b).max() < 1e-6 * np.abs(a).max()
    assert np.abs(b[:, 2, 1]).max() == 0.0  # vehicle 2's zero gain on y: the mean alone
    assert isinstance(wind.update(0, None), torch.Tensor)


def test_rotorpys_batched_low_pass_ports_under_its_name():
    from rotorpy.wind import dryden_winds as theirs

    altitude = torch.full((4,), 2.0, dtype=torch.double)  # a float altitude: RotorPy's scale lengths are float32
    _, a = _series(theirs, "DrydenGustLP", altitude=altitude, tau=0.1)
    wind, b = _series(ours, "DrydenGustLP", altitude=altitude, tau=0.1)
    assert isinstance(wind, ours.BatchedDrydenGustLP)
    assert np.abs(a - b).max() < 1e-6 * np.abs(a).max()
    assert isinstance(ours.DrydenGustLP(dt=0.01), ours.DrydenGustLP)  # one vehicle: the single one


def test_numpy_draws_have_rotorpys_statistics():
    n = 400
    torch.manual_seed(1)
    from rotorpy.wind.dryden_winds import BatchedDrydenGust

    theirs = BatchedDrydenGust(dt=0.01, avg_wind=torch.zeros(n, 3), sig_wind=torch.full((n, 3), 30.0), altitude=2.0)
    mine = ours.BatchedDrydenGust(dt=0.01, avg_wind=np.zeros((n, 3)), sig_wind=np.full((n, 3), 30.0), seed=5)
    a = np.array([theirs.update(0, None).numpy() for _ in range(200)])
    b = np.array([mine.update(0, None) for _ in range(200)])
    assert isinstance(b[0], np.ndarray)
    # the spread over vehicles at 1 s and 2 s (from rest, so not yet stationary): 400 samples each, ~4 % error
    for k in (99, 199):
        ratio = b[k].std(axis=0) / a[k].std(axis=0)
        assert np.all((ratio > 0.85) & (ratio < 1.15)), ratio
    again = ours.BatchedDrydenGust(dt=0.01, avg_wind=np.zeros((n, 3)), sig_wind=np.full((n, 3), 30.0), seed=5)
    assert np.array_equal(again.update(0, None), b[0])  # a seed repeats


def test_bad_gust_input_names_the_vehicle_and_the_bound():
    sig = np.array(SIG)
    sig[2, 1] = -1.0
    with pytest.raises(UserError, match=r"BatchedDrydenGust vehicle 2: sig_wind = \[60.0, -1.0, 5.0\] violates >= 0"):
        ours.BatchedDrydenGust(avg_wind=np.array(AVG), sig_wind=sig)
    with pytest.raises(UserError, match=r"sig_wind: shape \(3, 3\), expected \(4, 3\) for 4 vehicles"):
        ours.BatchedDrydenGust(avg_wind=np.array(AVG), sig_wind=np.array(SIG[:3]))
    with pytest.raises(UserError, match=r"BatchedDrydenGust vehicle 1: altitude = 0.0 violates > 0"):
        ours.BatchedDrydenGust(avg_wind=np.array(AVG), sig_wind=np.array(SIG), altitude=[2.0, 0.0, 1.0, 1.0])
    with pytest.raises(UserError, match=r"BatchedDrydenGustLP tau"):
        ours.DrydenGustLP(0.01, np.array(AVG), np.array(SIG), 2.0, 0.0)


def test_gusts_blow_in_simulate_batch():
    from rotorfmu.controllers.quadrotor_control import BatchedSE3Control
    from rotorfmu.sensors.imu import BatchedImu
    from rotorfmu.simulate import simulate_batch
    from rotorfmu.trajectories.hover_traj import BatchedHoverTraj
    from rotorfmu.vehicles.crazyflie_params import quad_params
    from rotorfmu.vehicles.multirotor import BatchedMultirotor, BatchedMultirotorParams
    from rotorfmu.world import World

    n = 2
    params = BatchedMultirotorParams([quad_params] * n, n, "cpu")
    x0 = {
        "x": np.array([[0.0, 0, 1], [1, 0, 1]]),
        "v": np.zeros((n, 3)),
        "q": np.tile([0, 0, 0, 1.0], (n, 1)),
        "w": np.zeros((n, 3)),
        "wind": np.zeros((n, 3)),
        "rotor_speeds": np.full((n, 4), 1788.53),
    }
    gust = dict(dt=0.01, avg_wind=np.array([[2.0, 0, 0], [0, 0, 0]]), sig_wind=np.full((n, 3), 30.0), seed=4)
    result = simulate_batch(
        World.empty([-10, 10, -10, 10, -10, 10]),
        x0,
        BatchedMultirotor(params, n, x0, "cpu"),
        BatchedSE3Control(params, n, "cpu"),
        BatchedHoverTraj(n, x0=x0["x"]),
        ours.BatchedDrydenGust(**gust),
        BatchedImu(n),
        np.full(n, 0.5),
        0.01,
        0.25,
        terminate=False,
    )
    wind = result[1]["wind"]
    expected = ours.BatchedDrydenGust(**gust)
    # as in RotorPy, sample k holds the wind of the step after it: the first update is sample 0
    np.testing.assert_allclose(wind[0], expected.update(0, None), rtol=0, atol=1e-12)
    np.testing.assert_allclose(wind[1], expected.update(0, None), rtol=0, atol=1e-12)
    assert wind[:, 0, 0].mean() > 1.5 and np.ptp(wind[:, 1, 2]) > 0  # vehicle 0 in its 2 m/s mean, both gusty
    assert np.ptp(result[1]["x"][:, 0, 0]) > np.ptp(result[1]["x"][:, 1, 0])  # the mean wind pushes vehicle 0


def test_rotorpys_dryden_utilities_port():
    from rotorpy.wind import dryden_utils as theirs

    from rotorfmu.wind import dryden_utils as mine

    np.random.seed(11)  # one vehicle: numpy's global generator, as RotorPy's
    a = theirs.DrydenWind(1.0, 0.0, 0.5, 30.0, 20.0, 10.0, altitude=3.0)
    a = np.array([a.getWind(0.12) for _ in range(50)])  # 0.12 s: three filter steps each
    np.random.seed(11)
    b = mine.DrydenWind(1.0, 0.0, 0.5, 30.0, 20.0, 10.0, altitude=3.0)
    b = np.array([b.getWind(0.12) for _ in range(50)])
    assert np.abs(a - b).max() < 1e-9 * np.abs(a).max()
    length = torch.tensor([5.0, 15.0], dtype=torch.double)
    sigma = torch.tensor([30.0, 1.0], dtype=torch.double)
    series = []
    for module in (theirs, mine):
        torch.manual_seed(2)
        model = module.BatchedGustModel(1.0, length, sigma, dt=0.02, batch_size=2)
        series.append(torch.stack([model.integrate(0.05) for _ in range(40)]).double().numpy())
    assert np.abs(series[0] - series[1]).max() < 1e-6 * np.abs(series[0]).max()
    torch.manual_seed(4)
    avg, sig = torch.tensor(AVG, dtype=torch.double), torch.tensor(SIG, dtype=torch.double)
    altitude = torch.tensor(ALTITUDE, dtype=torch.double)
    a = torch.stack([theirs.BatchedDrydenWind(avg, sig, altitude).get_wind(0.01) for _ in range(1)])
    torch.manual_seed(4)
    b = torch.stack([mine.BatchedDrydenWind(avg, sig, altitude).get_wind(0.01) for _ in range(1)])
    assert np.abs(a.numpy() - b.numpy()).max() < 1e-7 * np.abs(a.numpy()).max()  # RotorPy's sqrt(3) is float32
