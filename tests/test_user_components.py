"""User-written RotorPy components hosted in-process: the adapters against the in-process protocol."""

import numpy as np
import pytest

from rotorfmu.cosim.fmu import load_model_description
from rotorfmu.errors import UserError
from rotorfmu.frontend.system import fmu_paths
from rotorfmu.frontend.user_components import adapter, is_user_component


def description(component):
    return load_model_description(fmu_paths([component])[component])[1]


def set_inputs(component, values):
    """Set inputs by name through the protocol's value-reference calls, as the master does."""
    for name, value in values.items():
        v = component.variables[name]
        component.set_values(v.type, [v.valueReference], [value])


def get_outputs(component, names):
    return [
        component.get_values(component.variables[n].type, [component.variables[n].valueReference])[0] for n in names
    ]


class CountingController:
    """A PD hover controller that counts its calls (RotorPy's template: update(t, state, flat_output))."""

    def __init__(self):
        self.calls = []

    def update(self, t, state, flat_output):
        self.calls.append(t)
        error = state["x"] - flat_output["x"]
        return {
            "cmd_motor_speeds": 1800.0 - 100.0 * error[2] + np.array([0.0, 1.0, 2.0, 3.0]),
            "cmd_thrust": 0.3 + flat_output["yaw"],
        }


def test_controller_adapter_calls_once_per_point_and_fills_the_ports():
    user = CountingController()
    controller = adapter("controller", description("controller"), user, num_rotors=4)
    set_inputs(controller, {"x[3]": 0.5, "flat_x[3]": 1.0, "flat_yaw": 0.25, "q[4]": 1.0})
    controller.enter_initialization(0.0)
    # in initialisation mode the outputs keep their start values: RotorPy's first call is at t_0 with every input
    assert get_outputs(controller, ["cmd_motor_speeds[1]"]) == [0.0] and user.calls == []
    controller.exit_initialization()
    speeds = get_outputs(controller, [f"cmd_motor_speeds[{i}]" for i in range(1, 6)])
    assert speeds == [1850.0, 1851.0, 1852.0, 1853.0, 0.0]  # rotor slots beyond num_rotors read 0
    assert get_outputs(controller, ["cmd_thrust", "cmd_moment[1]"]) == [0.55, 0.0]  # keys not returned read 0
    assert user.calls == [0.0]  # two reads, one call
    set_inputs(controller, {"x[3]": 1.0})
    controller.do_step(0.0, 0.01)
    assert get_outputs(controller, ["cmd_motor_speeds[1]"]) == [1800.0] and user.calls == [0.0, 0.01]
    assert controller.keys == {"cmd_motor_speeds", "cmd_thrust"}
    saved = controller.get_state()
    controller.do_step(0.01, 0.01)
    get_outputs(controller, ["cmd_thrust"])
    controller.set_state(saved)
    assert controller.time == 0.01 and len(controller.obj.calls) == 2


class Ramp:
    """A stateful wind (each call advances it), as RotorPy's gust generators are."""

    def __init__(self):
        self.calls = []

    def update(self, t, position):
        self.calls.append((round(t, 12), tuple(position)))
        return np.array([0.1 * len(self.calls), position[0], 0.0])


def test_wind_adapter_makes_rotorpys_calls():
    user = Ramp()
    wind = adapter("wind", description("wind"), user)
    set_inputs(wind, {"lead_time": 0.01, "x[1]": 2.0})
    wind.enter_initialization(0.0)
    wind.exit_initialization()
    assert get_outputs(wind, ["wind[1]", "wind[2]", "wind[3]"]) == [pytest.approx(0.2), 2.0, 0.0]
    assert user.calls == [(0.0, (2.0, 0.0, 0.0)), (0.01, (2.0, 0.0, 0.0))]  # RotorPy: update(0, x0), update(dt, x0)
    wind.do_step(0.0, 0.01)
    set_inputs(wind, {"x[1]": 3.0})
    get_outputs(wind, ["wind[1]"])
    get_outputs(wind, ["wind[2]"])
    assert user.calls[2:] == [(0.02, (3.0, 0.0, 0.0))]


def test_trajectory_adapter_and_bad_objects():
    class Line:
        def update(self, t):
            return {"x": np.array([t, 0, 1.0]), "x_dot": np.array([1.0, 0, 0]), "yaw": 0.5}

    trajectory = adapter("trajectory", description("trajectory"), Line())
    trajectory.enter_initialization(0.0)
    trajectory.exit_initialization()
    trajectory.do_step(0.0, 0.5)
    assert get_outputs(trajectory, ["x[1]", "x[3]", "x_dot[1]", "x_ddot[1]", "yaw", "yaw_dot"]) == [
        0.5,
        1.0,
        1.0,
        0.0,
        0.5,
        0.0,
    ]

    class Wrong:
        def update(self, t):
            return {"x": np.zeros(2)}

    wrong = adapter("trajectory", description("trajectory"), Wrong())
    wrong.enter_initialization(0.0)
    wrong.exit_initialization()
    with pytest.raises(UserError, match="'x' has 2 values, the trajectory port takes 3"):
        get_outputs(wrong, ["x[1]"])
    with pytest.raises(UserError, match="has no method update"):
        adapter("wind", description("wind"), object())
    from rotorfmu.trajectories import HoverTraj

    assert not is_user_component(HoverTraj(), "trajectory") and is_user_component(Line(), "trajectory")


# ---------------------------------------------------------------------------------------------------------------
# Scripts with user-written classes, run in rotorfmu and in RotorPy 3.0.0


class FigureEight:
    """x = (a sin wt, b sin 2wt, h + c (1 - cos wt)) with derivatives up to snap, yaw following a slow sine."""

    def __init__(self, a=1.0, b=0.5, c=0.2, h=0.0, w=1.2):
        self.a, self.b, self.c, self.h, self.w = a, b, c, h, w

    def update(self, t):
        w = self.w
        out = {}
        for order, key in enumerate(("x", "x_dot", "x_ddot", "x_dddot", "x_ddddot")):

            def d(fn, k, amplitude, order=order):  # order-th derivative of amplitude * fn(k w t)
                phase = order * np.pi / 2
                return amplitude * (k * w) ** order * fn(k * w * t + phase)

            z = self.h + self.c if order == 0 else 0.0
            out[key] = np.array([d(np.sin, 1, self.a), d(np.sin, 2, self.b), z - d(np.cos, 1, self.c)])
        out["yaw"], out["yaw_dot"], out["yaw_ddot"] = (
            0.3 * np.sin(0.5 * t),
            0.15 * np.cos(0.5 * t),
            -0.075 * np.sin(0.5 * t),
        )
        return out


class IntegralCtattController:
    """PID position loop to a thrust vector, then cmd_thrust and cmd_q for the vehicle's cmd_ctatt abstraction.

    The integral is the controller's state: it advances once per call, so calling it other than once per step
    would change the flight.
    """

    def __init__(self, mass, dt):
        self.mass, self.dt = mass, dt
        self.integral = np.zeros(3)

    def update(self, t, state, flat_output):
        from scipy.spatial.transform import Rotation

        error = state["x"] - flat_output["x"]
        self.integral += error * self.dt
        acc = (
            flat_output["x_ddot"]
            - 6.0 * error
            - 4.0 * (state["v"] - flat_output["x_dot"])
            - 1.5 * self.integral
            + np.array([0, 0, 9.81])
        )
        force = self.mass * acc
        R = Rotation.from_quat(state["q"]).as_matrix()
        b3 = force / np.linalg.norm(force)
        heading = np.array([np.cos(flat_output["yaw"]), np.sin(flat_output["yaw"]), 0.0])
        b2 = np.cross(b3, heading)
        b2 /= np.linalg.norm(b2)
        R_d = np.column_stack((np.cross(b2, b3), b2, b3))
        # RotorPy's Environment needs cmd_motor_speeds and cmd_moment in every command (its Plotter reads them,
        # plot or not); cmd_ctatt ignores them
        return {
            "cmd_thrust": float(force @ R[:, 2]),
            "cmd_q": Rotation.from_matrix(R_d).as_quat(),
            "cmd_motor_speeds": np.zeros(4),
            "cmd_moment": np.zeros(3),
        }


class SwirlWind:
    """A wind that grows call by call and swirls with the position: stateful and unsteady."""

    def __init__(self):
        self.calls = 0

    def update(self, t, position):
        self.calls += 1
        ramp = min(self.calls, 200) / 200.0
        return np.array([0.8 * ramp + 0.3 * np.sin(1.5 * t), -0.4 * position[0], 0.1 * np.cos(position[1])])


def fly(namespace, t_final=4.0):
    Environment, Multirotor, params = namespace
    x0 = {
        "x": np.array([0.0, 0, 0]),
        "v": np.array([1.2, 1.2, 0]),
        "q": np.array([0, 0, 0, 1.0]),
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(4, 1788.53),
    }
    tight = {"method": "RK45", "rtol": 1e-10, "atol": 1e-12}
    vehicle = Multirotor(params, initial_state=x0, control_abstraction="cmd_ctatt", integrator_kwargs=tight)
    env = Environment(
        vehicle=vehicle,
        controller=IntegralCtattController(params["mass"], 0.01),
        trajectory=FigureEight(),
        wind_profile=SwirlWind(),
        sim_rate=100,
    )
    return env.run(t_final=t_final)


def test_user_written_controller_trajectory_and_wind_agree_with_rotorpy():
    from rotorpy.environments import Environment as TheirEnvironment
    from rotorpy.vehicles.crazyflie_params import quad_params
    from rotorpy.vehicles.multirotor import Multirotor as TheirMultirotor

    from rotorfmu.environments import Environment
    from rotorfmu.vehicles.multirotor import Multirotor

    theirs = fly((TheirEnvironment, TheirMultirotor, quad_params))
    ours = fly((Environment, Multirotor, quad_params))
    assert ours["time"].shape == theirs["time"].shape and ours["exit"].name == theirs["exit"].name == "TIMEOUT"
    error = np.linalg.norm(ours["state"]["x"] - theirs["state"]["x"], axis=1).max()
    print(f"user-written controller, trajectory and wind: max |x - x_rotorpy| = {error:.2e} m")
    assert error < 1e-4
    # the last sample: RotorPy repeats the previous step's wind, rotorfmu asks the profile once more
    assert np.abs(ours["state"]["wind"][:-1] - theirs["state"]["wind"][:-1]).max() < 1e-6
    assert set(ours["control"]) == set(theirs["control"]) == {"cmd_thrust", "cmd_q", "cmd_motor_speeds", "cmd_moment"}
    np.testing.assert_allclose(ours["control"]["cmd_thrust"], theirs["control"]["cmd_thrust"], atol=1e-4)
    np.testing.assert_allclose(ours["flat"]["yaw_ddot"], theirs["flat"]["yaw_ddot"], atol=1e-12)


def test_a_user_wind_exports_as_a_valid_fmu_that_calls_it_as_rotorpy(tmp_path):
    import fmpy
    from fmpy.validation import validate_fmu

    from rotorfmu.frontend.export_component import export_component

    path = export_component(SwirlWind(), "wind", tmp_path)
    assert path.name == "SwirlWind.fmu" and validate_fmu(str(path)) == []
    ports = {v.name for v in fmpy.read_model_description(str(path)).modelVariables}
    assert {"x[1]", "x[2]", "x[3]", "wind[1]", "wind[2]", "wind[3]", "lead_time"} <= ports
    out = fmpy.simulate_fmu(
        str(path),
        stop_time=0.05,
        output_interval=0.01,
        output=["wind[1]", "wind[2]"],
        start_values={"x[1]": 0.7, "lead_time": 0.01},
    )
    reference = SwirlWind()
    reference.update(0.0, np.array([0.7, 0, 0]))  # RotorPy's first call
    expected = [reference.update(0.01 * (k + 1), np.array([0.7, 0, 0])) for k in range(6)]
    np.testing.assert_allclose(out["wind[1]"], [w[0] for w in expected], atol=1e-12)
    np.testing.assert_allclose(out["wind[2]"], -0.28, atol=1e-12)


def test_export_refuses_what_it_cannot_package(tmp_path):
    from rotorfmu.frontend.export_component import export_component

    with pytest.raises(UserError, match="component 'imu'"):
        export_component(SwirlWind(), "imu", tmp_path)
    with pytest.raises(UserError, match="has no method update"):
        export_component(object(), "wind", tmp_path)


def test_a_system_with_an_exported_user_wind_replays_the_environment(tmp_path):
    from rotorfmu.controllers.quadrotor_control import SE3Control
    from rotorfmu.cosim.archive import pack
    from rotorfmu.cosim.master import simulate
    from rotorfmu.environments import Environment
    from rotorfmu.frontend.export_component import export_component
    from rotorfmu.trajectories.circular_traj import ThreeDCircularTraj
    from rotorfmu.vehicles.crazyflie_params import quad_params
    from rotorfmu.vehicles.multirotor import Multirotor

    def env():
        return Environment(
            vehicle=Multirotor(quad_params),
            controller=SE3Control(quad_params),
            trajectory=ThreeDCircularTraj(),
            wind_profile=SwirlWind(),
        )

    results = env().run(t_final=1, seed=5, time_grid="exact")
    with pytest.raises(UserError, match="wind is user-written; export it"):
        env().system_structure(t_final=1, seed=5)
    wind_fmu = export_component(SwirlWind(), "wind", tmp_path)
    archive = pack(env().system_structure(t_final=1, seed=5, fmus={"wind": wind_fmu}), tmp_path / "flight.ssp")
    replay = simulate(archive)
    assert len(replay) == 101
    for i in range(3):
        np.testing.assert_allclose(replay[f"vehicle.x[{i + 1}]"], results["state"]["x"][:, i], rtol=0, atol=1e-12)
        np.testing.assert_allclose(replay[f"wind.wind[{i + 1}]"], results["state"]["wind"][:, i], atol=1e-12)
