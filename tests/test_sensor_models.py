"""IMU and motion-capture equations against RotorPy 3.0.0 (where it is right) and kinematics."""

import numpy as np
import pytest
from rotorpy.sensors.imu import Imu as RotorPyImu
from scipy.spatial.transform import Rotation

from rotorfmu.models import imu, mocap

IDENTITY = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
GRAVITY = (0.0, 0.0, -9.81)


def test_hover_reads_plus_g():
    force = imu.specific_force((0, 0, 0, 1), (0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 0), IDENTITY, GRAVITY)
    assert force == (0, 0, 9.81)


def test_noise_free_imu_equals_rotorpy_at_the_centre_of_mass(rng):
    oracle = RotorPyImu(sampling_rate=100)
    for _ in range(100):
        q = Rotation.random(random_state=rng.integers(1 << 31)).as_quat()
        w, w_dot, v_dot = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3) * 5
        expected = oracle.measurement({"q": q, "w": w}, {"vdot": v_dot, "wdot": w_dot}, with_noise=False)
        accel = imu.specific_force(q, w, v_dot, w_dot, (0, 0, 0), IDENTITY, GRAVITY)
        np.testing.assert_allclose(accel, expected["accel"], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(imu.angular_rate(w, IDENTITY), expected["gyro"], rtol=0, atol=0)


def test_lever_arm_and_mounting_follow_rigid_body_kinematics():
    """The accelerometer at an offset point reads that point's acceleration minus gravity, in sensor axes."""
    p_BS = np.array([0.05, -0.02, 0.01])
    R_BS = Rotation.from_euler("zyx", [0.3, -0.2, 0.1]).as_matrix()
    w0, alpha = np.array([0.4, -0.3, 0.8]), np.array([1.0, 0.5, -2.0])
    a_com = np.array([0.3, -1.0, 2.0])

    def attitude(t):  # constant angular acceleration about body axes, integrated as a rotation vector for small t
        return Rotation.from_rotvec(w0 * t + 0.5 * alpha * t * t)

    def sensor_position(t):
        return 0.5 * a_com * t * t + attitude(t).apply(p_BS)

    # At t = 0 the body rates are w0 and their derivative is alpha (rotation vector expansion at t = 0).
    h = 1e-4
    acc_point = (sensor_position(h) - 2 * sensor_position(0.0) + sensor_position(-h)) / h**2
    expected = R_BS.T @ (acc_point - np.array(GRAVITY))
    ours = imu.specific_force((0, 0, 0, 1), w0, a_com, alpha, p_BS, tuple(map(tuple, R_BS)), GRAVITY)
    np.testing.assert_allclose(ours, expected, atol=2e-6)
    np.testing.assert_allclose(imu.angular_rate(w0, tuple(map(tuple, R_BS))), R_BS.T @ w0, atol=1e-15)


def test_white_noise_sigma_matches_rotorpy_default():
    """RotorPy's default accelerometer noise at 100 Hz: 0.038^2 sqrt(50) = 0.0102 m/s^2."""
    assert imu.white_noise_sigma(0.038**2, 100.0) == pytest.approx(0.038**2 * np.sqrt(50.0), rel=1e-15)


def test_bias_random_walk_variance_grows_linearly():
    gen = np.random.default_rng(1)
    finals = []
    for _ in range(400):
        draws = iter(gen.standard_normal(300))
        bias = (0.0, 0.0, 0.0)
        for _ in range(100):
            bias = imu.bias_walk(bias, (0.2, 0.2, 0.2), 100.0, draws.__next__)
        finals.append(bias)
    # after 1 s the std is W sqrt(t) = 0.2
    assert np.std(finals) == pytest.approx(0.2, rel=0.1)


def test_mocap_attitude_noise_is_a_proper_small_rotation():
    gen = np.random.default_rng(2)
    q = Rotation.from_euler("z", 0.7).as_quat()
    angles = []
    for _ in range(2000):
        noisy = mocap.perturb_attitude(q, (0.01, 0.01, 0.01), gen.standard_normal)
        assert np.linalg.norm(noisy) == pytest.approx(1.0, abs=1e-12)
        angles.append((Rotation.from_quat(q).inv() * Rotation.from_quat(noisy)).as_rotvec())
    np.testing.assert_allclose(np.std(angles, axis=0), 0.01, rtol=0.1)
    np.testing.assert_allclose(np.mean(angles, axis=0), 0.0, atol=1e-3)


def test_spikes_have_the_given_probability():
    gen = np.random.default_rng(3)
    hits = sum(mocap.spike(0.1, 5.0, gen.random) != (0.0, 0.0, 0.0) for _ in range(20000))
    assert hits / 20000 == pytest.approx(0.1, abs=0.01)
