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
    return [component.get_values(component.variables[n].type, [component.variables[n].valueReference])[0]
            for n in names]


class CountingController:
    """A PD hover controller that counts its calls (RotorPy's template: update(t, state, flat_output))."""

    def __init__(self):
        self.calls = []

    def update(self, t, state, flat_output):
        self.calls.append(t)
        error = state["x"] - flat_output["x"]
        return {"cmd_motor_speeds": 1800.0 - 100.0 * error[2] + np.array([0.0, 1.0, 2.0, 3.0]),
                "cmd_thrust": 0.3 + flat_output["yaw"]}


def test_controller_adapter_calls_once_per_point_and_fills_the_ports():
    user = CountingController()
    controller = adapter("controller", description("controller"), user, num_rotors=4)
    set_inputs(controller, {"x[3]": 0.5, "flat_x[3]": 1.0, "flat_yaw": 0.25, "q[4]": 1.0})
    controller.enter_initialization(0.0)
    speeds = get_outputs(controller, [f"cmd_motor_speeds[{i}]" for i in range(1, 6)])
    assert speeds == [1850.0, 1851.0, 1852.0, 1853.0, 0.0]  # rotor slots beyond num_rotors read 0
    assert get_outputs(controller, ["cmd_thrust", "cmd_moment[1]"]) == [0.55, 0.0]  # keys not returned read 0
    assert user.calls == [0.0]  # two reads, one call
    controller.exit_initialization()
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
    assert get_outputs(wind, ["wind[1]", "wind[2]", "wind[3]"]) == [pytest.approx(0.2), 2.0, 0.0]
    assert user.calls == [(0.0, (2.0, 0.0, 0.0)), (0.01, (2.0, 0.0, 0.0))]  # RotorPy: update(0, x0), update(dt, x0)
    wind.exit_initialization()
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
    trajectory.do_step(0.0, 0.5)
    assert get_outputs(trajectory, ["x[1]", "x[3]", "x_dot[1]", "x_ddot[1]", "yaw", "yaw_dot"]) == \
        [0.5, 1.0, 1.0, 0.0, 0.5, 0.0]

    class Wrong:
        def update(self, t):
            return {"x": np.zeros(2)}

    wrong = adapter("trajectory", description("trajectory"), Wrong())
    wrong.enter_initialization(0.0)
    with pytest.raises(UserError, match="'x' has 2 values, the trajectory port takes 3"):
        get_outputs(wrong, ["x[1]"])
    with pytest.raises(UserError, match="has no method update"):
        adapter("wind", description("wind"), object())
    from rotorfmu.trajectories import HoverTraj

    assert not is_user_component(HoverTraj(), "trajectory") and is_user_component(Line(), "trajectory")
