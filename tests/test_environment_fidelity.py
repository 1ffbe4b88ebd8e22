"""RotorPy 3.0.0 as the oracle: one scenario, written once against a module namespace,
run with rotorpy's classes and with rotorfmu's (a script ported by its imports).

RotorPy integrates with RK45 at rtol 1e-8, atol 1e-10; positions must agree within
1e-4 m at every common sample (rotorpy's time is accumulated, ours exactly k/rate).
At rtol 1e-10, atol 1e-12 RotorPy's flights move by at most 4e-9 m on every case here
(7e-7 m on the brushless hover, whose sampled attitude loop chatters), far below the
tolerance, and take 1.7 to 3 times as long.
"""

import types

import numpy as np
import pytest

TOLERANCE = 1e-4  # m
CIRCLE_FREQ = 2.5 / (2 * np.pi * 1.5)


def rotorpy_namespace():
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.environments import Environment
    from rotorpy.sensors.external_mocap import MotionCapture
    from rotorpy.sensors.imu import Imu
    from rotorpy.trajectories.circular_traj import ThreeDCircularTraj
    from rotorpy.trajectories.hover_traj import HoverTraj
    from rotorpy.trajectories.lissajous_traj import TwoDLissajous
    from rotorpy.trajectories.minsnap import MinSnap
    from rotorpy.trajectories.speed_traj import ConstantSpeed
    from rotorpy.vehicles.crazyflie_params import quad_params as crazyflie
    from rotorpy.vehicles.crazyfliebrushless_params import quad_params as crazyflie_brushless
    from rotorpy.vehicles.hummingbird_params import quad_params as hummingbird
    from rotorpy.vehicles.multirotor import Multirotor
    from rotorpy.wind.default_winds import ConstantWind, NoWind, SinusoidWind

    return types.SimpleNamespace(**locals())


def rotorfmu_namespace():
    from rotorfmu import Environment, Multirotor, SE3Control
    from rotorfmu.sensors import Imu, MotionCapture
    from rotorfmu.trajectories import ConstantSpeed, HoverTraj, MinSnap, ThreeDCircularTraj, TwoDLissajous
    from rotorfmu.vehicles import crazyflie, crazyflie_brushless, hummingbird
    from rotorfmu.wind import ConstantWind, NoWind, SinusoidWind

    return types.SimpleNamespace(**locals())


def scenario(
    ns,
    vehicle="crazyflie",
    trajectory="circle",
    wind=None,
    control_abstraction="cmd_motor_speeds",
    use_mocap=False,
    t_final=10.0,
    x0=None,
    v0=None,
    sim_rate=100,
    environment_options=None,
    enable_ground=False,
    omega0=None,
):
    """The script a user writes; ``ns`` supplies every class (rotorpy's or rotorfmu's)."""
    quad_params = getattr(ns, vehicle)
    hover = np.sqrt(quad_params["mass"] * 9.81 / (quad_params["num_rotors"] * quad_params["k_eta"]))
    trajectories = {
        "circle": lambda: ns.ThreeDCircularTraj(
            center=np.array([0, 0, 0]), radius=np.array([1.5, 1.5, 0]), freq=np.array([CIRCLE_FREQ, CIRCLE_FREQ, 0])
        ),
        "hover": lambda: ns.HoverTraj(x0=np.array([0.3, -0.2, 0.5])),
        "lissajous": lambda: ns.TwoDLissajous(A=1, B=0.5, a=1.2, b=2.4, delta=0.3, height=1.0),
        "lissajous with yaw": lambda: ns.TwoDLissajous(A=1, B=0.5, a=1.2, b=2.4, height=1.0, yaw_bool=True),
        "circle with yaw": lambda: ns.ThreeDCircularTraj(
            center=np.array([0, 0, 1]), radius=np.array([1, 1, 0.3]), freq=np.array([0.2, 0.2, 0.1]), yaw_bool=True
        ),
        "minsnap": lambda: ns.MinSnap(
            points=np.array([[0, 0, 0], [1, 0, 0.5], [1, 1, 1], [0, 1, 0.5]]),
            yaw_angles=np.array([0, 0.3, -0.2, 0.5]),
            v_avg=1.0,
            verbose=False,
        ),
        "constant_speed": lambda: ns.ConstantSpeed(init_pos=np.array([0, 0, 0]), dist=2, speed=1.5, axis=1),
        "climb": lambda: ns.HoverTraj(x0=np.array([0.5, 0, 1])),
        "circle facing forward": lambda: ns.ThreeDCircularTraj(
            center=np.array([0, 0, 0]),
            radius=np.array([1.5, 1.5, 0]),
            freq=np.array([CIRCLE_FREQ, CIRCLE_FREQ, 0]),
            yaw_traj="forward",
        ),
        "lissajous facing forward": lambda: ns.TwoDLissajous(A=1, B=0.5, a=1.2, b=2.4, height=1.0, yaw_traj="forward"),
        "below ground": lambda: ns.HoverTraj(x0=np.array([0.3, 0, -0.5])),
    }
    traj = trajectories[trajectory]()
    start = traj.update(0.0)
    x0 = start["x"] if x0 is None else x0
    v0 = start["x_dot"] if v0 is None else v0
    initial_state = {
        "x": np.array(x0, dtype=float),
        "v": np.array(v0, dtype=float),
        "q": np.array([0, 0, 0, 1]),
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(4, omega0 or hover),
    }
    vehicle_obj = ns.Multirotor(
        quad_params,
        initial_state=initial_state,
        control_abstraction=control_abstraction,
        aero=True,
        enable_ground=enable_ground,
        integrator_kwargs={"method": "RK45", "rtol": 1e-8, "atol": 1e-10},  # rotorfmu's RK4 ignores it
    )
    quiet = {
        "pos_noise_density": np.zeros(3),
        "vel_noise_density": np.zeros(3),
        "att_noise_density": np.zeros(3),
        "rate_noise_density": np.zeros(3),
        "vel_artifact_max": 5,
        "vel_artifact_prob": 0.001,
        "rate_artifact_max": 1,
        "rate_artifact_prob": 0.0002,
    }
    env = ns.Environment(
        vehicle=vehicle_obj,
        controller=ns.SE3Control(quad_params),
        trajectory=traj,
        wind_profile=wind_profile(ns, wind),
        mocap=ns.MotionCapture(sampling_rate=sim_rate, mocap_params=quiet, with_artifacts=False),
        sim_rate=sim_rate,
        **(environment_options or {}),
    )
    return env.run(t_final=t_final, use_mocap=use_mocap)


def wind_profile(ns, wind):
    if wind is None:
        return ns.NoWind()
    if wind == "sinusoid":
        return ns.SinusoidWind(
            amplitudes=np.array([1.0, 0.5, 0.2]), frequencies=np.array([0.5, 1.0, 0.3]), phase=np.array([0.0, 0.1, 0.0])
        )
    return ns.ConstantWind(*wind)


CASES = {
    "paper circle": dict(x0=[1.5, 0, 0], v0=[0, 2.5, 0]),
    "hummingbird circle": dict(vehicle="hummingbird", x0=[1.5, 0, 0], v0=[0, 2.5, 0]),
    # kd_att h = 3.6: the sampled attitude loop chatters and amplifies integration errors
    "brushless hover": dict(vehicle="crazyflie_brushless", trajectory="hover", x0=[0, 0, 0], v0=[0, 0, 0], t_final=5.0),
    "brushless hover at 500 Hz": dict(
        vehicle="crazyflie_brushless", trajectory="hover", x0=[0, 0, 0], v0=[0, 0, 0], t_final=2.0, sim_rate=500
    ),
    "lissajous": dict(trajectory="lissajous", t_final=6.0),
    "minsnap": dict(trajectory="minsnap", t_final=5.0),
    "hummingbird minsnap in wind": dict(
        vehicle="hummingbird", trajectory="minsnap", wind=(1.0, -0.5, 0.2), t_final=5.0
    ),
    "circle in wind": dict(wind=(2.0, 1.0, 0.0), x0=[1.5, 0, 0], v0=[0, 2.5, 0], t_final=6.0),
    "constant speed": dict(trajectory="constant_speed", t_final=3.0),
    # RotorPy's yaw_ddot is wrong, ours right; the SE(3) law uses yaw and yaw_dot only
    "circle with yaw": dict(trajectory="circle with yaw", t_final=5.0),
    "lissajous with yaw, hummingbird": dict(vehicle="hummingbird", trajectory="lissajous with yaw", t_final=5.0),
    "noise-free mocap feedback": dict(use_mocap=True, x0=[1.5, 0, 0], v0=[0, 2.5, 0], t_final=4.0),
    # the Crazyflie's k_w = 200 makes its rate loop marginal at 100 Hz (k_w h = 2)
    "cmd_ctbr hummingbird": dict(
        vehicle="hummingbird",
        control_abstraction="cmd_ctbr",
        trajectory="hover",
        x0=[0, 0, 0.3],
        v0=[0, 0, 0],
        t_final=4.0,
    ),
    "cmd_ctatt": dict(control_abstraction="cmd_ctatt", trajectory="hover", x0=[0, 0, 0.3], v0=[0, 0, 0], t_final=4.0),
    "cmd_vel hummingbird": dict(
        vehicle="hummingbird",
        control_abstraction="cmd_vel",
        trajectory="hover",
        x0=[0, 0, 0],
        v0=[0, 0, 0],
        t_final=4.0,
    ),
    "cmd_acc hummingbird": dict(
        vehicle="hummingbird",
        control_abstraction="cmd_acc",
        trajectory="hover",
        x0=[0, 0, 0],
        v0=[0, 0, 0],
        t_final=4.0,
    ),
    "cmd_ctbm hummingbird": dict(
        vehicle="hummingbird",
        control_abstraction="cmd_ctbm",
        trajectory="circle",
        x0=[1.5, 0, 0],
        v0=[0, 2.5, 0],
        t_final=4.0,
    ),
    "cmd_motor_thrusts": dict(control_abstraction="cmd_motor_thrusts", trajectory="lissajous", t_final=4.0),
    # RotorPy 3.0.0's ForwardYaw (yaw along the velocity, backward-difference yaw rate)
    "circle facing forward": dict(trajectory="circle facing forward", t_final=5.0),
    "lissajous facing forward": dict(trajectory="lissajous facing forward", t_final=5.0),
    # RotorPy's ground contact: spinning up on the ground, and a descent that lands and sits
    "take-off from the ground": dict(
        trajectory="climb", x0=[0, 0, 0], v0=[0, 0, 0], omega0=1000.0, enable_ground=True, t_final=4.0
    ),
    "landing on the ground": dict(
        trajectory="below ground", x0=[0, 0, 0.3], v0=[0.5, 0, 0], enable_ground=True, t_final=4.0
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_position_matches_rotorpy(case):
    kwargs = CASES[case]
    expected = scenario(rotorpy_namespace(), **kwargs)
    ours = scenario(rotorfmu_namespace(), **kwargs)
    n = len(expected["time"])  # RotorPy's grid: 1002 samples for 10 s at 100 Hz
    assert ours["time"].shape == (n,) and ours["state"]["x"].shape == (n, 3)
    assert ours["exit"].name == expected["exit"].name == "TIMEOUT"
    np.testing.assert_array_equal(ours["time"], expected["time"])
    error = np.linalg.norm(ours["state"]["x"] - expected["state"]["x"][:n], axis=1).max()
    print(f"{case}: max |x - x_rotorpy| = {error:.2e} m")
    assert error <= TOLERANCE
    assert np.abs(ours["state"]["v"] - expected["state"]["v"][:n]).max() <= 10 * TOLERANCE
    accel = expected["imu_gt"]["accel"][:n]
    assert np.abs(ours["imu_gt"]["accel"] - accel).max() <= 1e-2 * np.abs(accel).max()
    np.testing.assert_array_equal(ours["state"]["wind"], expected["state"]["wind"][:n])  # steady winds
    for key in ("cmd_motor_speeds", "cmd_thrust"):
        scale = np.abs(expected["control"][key]).max()
        assert np.abs(ours["control"][key] - expected["control"][key][:n]).max() <= 1e-2 * scale


def test_unsteady_wind_with_rotorpys_sampling_time():
    """Ours samples the wind at t_k by default; wind_sampling="end" is RotorPy's t_k+1."""
    kwargs = dict(wind="sinusoid", x0=[1.5, 0, 0], v0=[0, 2.5, 0], t_final=5.0)
    expected = scenario(rotorpy_namespace(), **kwargs)
    ours = scenario(rotorfmu_namespace(), environment_options={"wind_sampling": "end"}, **kwargs)
    error = np.linalg.norm(ours["state"]["x"] - expected["state"]["x"], axis=1).max()
    print(f"sinusoid wind sampled at t_k+1: max |x - x_rotorpy| = {error:.2e} m")
    assert error <= TOLERANCE
    ours = scenario(rotorfmu_namespace(), **kwargs)
    assert np.linalg.norm(ours["state"]["x"] - expected["state"]["x"], axis=1).max() > TOLERANCE
