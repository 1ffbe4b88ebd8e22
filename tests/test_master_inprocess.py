"""In-process components: Python objects standing in for an FMU, driven by the master's schedule.

The oracle is the FMU itself: a Python SE(3) controller written over
``rotorfmu.models.se3_control`` in place of the SE3Controller FMU must fly the default
system's circle through the same positions, which holds only if the master hands it
the state at t_k before reading its command at t_k (Gauss-Seidel), as for the FMU.
"""

from pathlib import Path

import numpy as np
import pytest

from rotorfmu.cosim import Master, load_system
from rotorfmu.cosim.inprocess import InProcessComponent
from rotorfmu.errors import SimulationError, UserError
from rotorfmu.fmu_runtime.vehicle import allocation, inertia
from rotorfmu.models.se3_control import ControllerParams, SE3Gains, se3_command
from rotorfmu.provision import build_on_demand
from support import systems

QUADROTOR = Path(__file__).resolve().parents[1] / "ssp" / "quadrotor.ssd"
FLAT = ("x", "x_dot", "x_ddot", "x_dddot", "x_ddddot", "yaw", "yaw_dot", "yaw_ddot")


class PythonSE3(InProcessComponent):
    """The SE3Controller FMU's behaviour, in Python over the shared equations."""

    def value(self, name):
        """A scalar, or the elements ``name[...]`` in table order (as the FMU runtime reads them)."""
        if name in self.variables:
            return self.get(name)
        return [self.get(v) for v in self.variables if v.startswith(name + "[")]

    def initialize(self, start_time):
        v = self.value
        self.params = ControllerParams(v("mass"), inertia(v), v("k_eta"), allocation(v), gravity=v("g"))
        self.gains = SE3Gains(v("kp_pos"), v("kd_pos"), v("kp_att"), v("kd_att"))
        self.n = v("num_rotors")

    def compute_outputs(self, t):
        v = self.value
        flat = {name: v(f"flat_{name}") for name in FLAT}
        cmd = se3_command(self.params, self.gains, v("x"), v("v"), v("q"), v("w"), flat)
        for i, speed in enumerate(cmd.cmd_motor_speeds[: self.n], start=1):
            self.set(f"cmd_motor_speeds[{i}]", speed)
        self.compute_calls = getattr(self, "compute_calls", 0) + 1


@pytest.fixture(scope="module")
def quadrotor():
    return load_system(QUADROTOR, stop_time=2.0, resolve_fmu=build_on_demand)


def _controller(system):
    return PythonSE3(system.component("controller").model_description)


def test_python_controller_flies_the_circle_as_the_fmu(quadrotor):
    record = [f"vehicle.{n}[{i}]" for n in ("x", "v") for i in (1, 2, 3)] + ["motors.rotor_speeds[1]"]
    with Master(quadrotor, record=record) as m:
        fmu = m.run()
    controller = _controller(quadrotor)
    with Master(quadrotor, record=record, components={"controller": controller}) as m:
        python = m.run()
    assert len(python) == len(fmu) == 201
    assert np.abs(python.values - fmu.values).max() == 0.0  # the same floats in, the same equations
    assert np.ptp(fmu["vehicle.x[1]"]) > 0.5  # it did fly (a circle of radius 1 m)
    assert controller.compute_calls >= 201  # a command at every point, from that point's state


def test_gauss_seidel_hands_the_state_at_tk_to_the_controller(quadrotor):
    """Jacobi delays the command by one step: the positions then differ (the ordering is real)."""
    record = ["vehicle.x[1]"]
    with Master(quadrotor, record=record, components={"controller": _controller(quadrotor)}) as m:
        gs = m.run(0.5)
    with Master(quadrotor, record=record, algorithm="jacobi", components={"controller": _controller(quadrotor)}) as m:
        jacobi = m.run(0.5)
    assert np.abs(gs.values - jacobi.values).max() > 1e-6


class Failing(InProcessComponent):
    """The loop's integrator, failing in one hook at a chosen time."""

    def __init__(self, model_description, hook, at=0.25):
        super().__init__(model_description)
        self.hook, self.at = hook, at

    def compute_outputs(self, t):
        if self.hook == "get_values" and t >= self.at:
            raise ZeroDivisionError("division by zero in the user's code")
        self.set("p", float("inf") if self.hook == "inf" and t >= self.at else self.get("p0") + t)

    def advance(self, t, h):
        if self.hook == "do_step" and t >= self.at:
            raise ValueError("the user's step broke")

    def initialize(self, start_time):
        if self.hook == "enter_initialization":
            raise RuntimeError("cannot start")


@pytest.fixture(scope="module")
def loop_system(tmp_path_factory):
    return load_system(systems.write(systems.loop_structure(), tmp_path_factory.mktemp("inproc")))


@pytest.mark.parametrize(
    "hook, raised, rows",
    [("do_step", "ValueError): the user's step broke", 4), ("get_values", "ZeroDivisionError): division by zero", 3)],
)
def test_a_raising_hook_fails_the_run_naming_the_component(loop_system, hook, raised, rows):
    obj = Failing(loop_system.component("int").model_description, hook)
    with pytest.raises(SimulationError) as caught:
        with Master(loop_system, components={"int": obj}) as m:
            m.run()
    message = str(caught.value)
    assert message.startswith("component 'int' failed at t = 0.3 s") and f"({hook} raised" in message, message
    assert raised in message
    results = caught.value.results
    # stepping from t = 0.3 fails (results to 0.3); reading the outputs at 0.3 fails (results to 0.2)
    assert len(results) == rows


def test_a_hook_failing_at_initialisation_is_one_user_error(loop_system):
    obj = Failing(loop_system.component("int").model_description, "enter_initialization")
    with pytest.raises(
        UserError,
        match=r"component 'int' failed to initialise \(enter_initialization raised "
        r"RuntimeError\): cannot start",
    ):
        with Master(loop_system, components={"int": obj}) as m:
            m.run()


def test_parameters_reach_the_object_and_state_restores(loop_system):
    obj = Failing(loop_system.component("int").model_description, hook=None)
    with Master(loop_system, components={"int": obj}, parameters={"int.p0": 2.0}) as m:
        m.step(3)
        saved = m.save_state()
        first = m.run().values.copy()
        m.restore_state(saved)
        second = m.run().values.copy()
    assert np.array_equal(first, second)
    np.testing.assert_allclose(m.results()["int.p"], 2.0 + np.arange(11) * 0.1, atol=1e-15)


def test_bad_components_are_refused(loop_system):
    md = loop_system.component("int").model_description
    with pytest.raises(UserError, match="no component 'ghost'"):
        Master(loop_system, components={"ghost": InProcessComponent(md)})
    with pytest.raises(UserError, match=r"components\['int'\]: object has no set_values, get_values"):
        Master(loop_system, components={"int": object()})
    other = loop_system.component("lag").model_description  # another FMU's ports
    with pytest.raises(UserError, match=r"components\['int'\]: InProcessComponent's variable"):
        Master(loop_system, components={"int": InProcessComponent(other)})


def test_a_non_finite_output_ends_the_results_at_its_first_point(loop_system):
    """The check runs a chunk of rows at a time: the run may go on a little, the results do not."""
    obj = Failing(loop_system.component("int").model_description, "inf", at=30.05)
    with pytest.raises(SimulationError) as caught:
        with Master(loop_system, components={"int": obj}) as m:
            m.run(100.0)
    assert str(caught.value) == "component 'int' output p is inf at t = 30.1 s (non-finite)"
    results = caught.value.results
    assert len(results) == 302 and results.time[-1] == pytest.approx(30.1) and np.isinf(results["int.p"][-1])
    assert np.isfinite(results.values[:-1]).all() and results.partial == "int.p non-finite at t = 30.1 s"
