"""The Altimeter, the worked example of a new sensor: its range against geometry computed here."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rotorfmu import Environment, Multirotor, SE3Control
from rotorfmu.errors import UserError
from rotorfmu.models.altimeter import slant_range
from rotorfmu.sensors.altimeter import Altimeter
from rotorfmu.trajectories import ThreeDCircularTraj
from rotorfmu.vehicles import crazyflie


def test_the_range_is_the_height_over_the_cosine_of_the_tilt():
    q = Rotation.from_euler("x", 30, degrees=True).as_quat()  # scalar last, as RotorPy
    assert slant_range((0.0, 0.0, 2.0), tuple(q), 10.0) == pytest.approx(2.0 / np.cos(np.radians(30)), rel=1e-12)
    assert slant_range((0.0, 0.0, 2.0), (0.0, 0.0, 0.0, 1.0), 1.5) == 1.5  # capped
    upside_down = tuple(Rotation.from_euler("x", 180, degrees=True).as_quat())
    assert slant_range((0.0, 0.0, 2.0), upside_down, 4.0) == 4.0


def test_an_environment_flies_the_altimeter_and_records_its_range():
    env = Environment(Multirotor(crazyflie), SE3Control(crazyflie), ThreeDCircularTraj(), sensors=[Altimeter(4.0)])
    results = env.run(t_final=2, time_grid="exact")
    x, q = results["state"]["x"], results["state"]["q"]
    r33 = Rotation.from_quat(q).as_matrix()[:, 2, 2]
    expected = np.minimum(x[:, 2] / r33, 4.0)
    assert np.ptp(x[:, 2]) > 0.5  # the circle climbs: the range changes
    np.testing.assert_allclose(results["altimeter"]["range"], expected, rtol=1e-12, atol=1e-15)


def test_a_bad_range_is_refused_by_name():
    with pytest.raises(UserError, match="Altimeter max_range"):
        Altimeter(max_range=-1)
