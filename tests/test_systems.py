"""The system-description layer: one set of rules gives both what ``rotorfmu simulate`` and
what ``Environment`` run, and a new sensor is a front-end class, an FMU and its equations."""

import math

import numpy as np
import pytest

from rotorfmu import Environment, Multirotor, SE3Control
from rotorfmu.cli import main
from rotorfmu.cosim.results import Results
from rotorfmu.parameters.ssv import hover_speed
from rotorfmu.systems import Sensor, quadrotor, repository
from rotorfmu.systems.ports import STATE, ports
from rotorfmu.trajectories import ThreeDCircularTraj
from rotorfmu.vehicles import crazyflie


def test_simulate_and_environment_fly_the_same_circle_to_1e12_m(tmp_path):
    """``rotorfmu simulate`` (ssp/quadrotor.ssd) and an Environment of the same flight."""
    csv = tmp_path / "circle.csv"
    assert main(["simulate", "--stop-time", "2", "--out", str(csv)]) == 0
    cli = Results.read_csv(csv)
    r, v = repository.BENCHMARK_RADIUS, repository.BENCHMARK_SPEED
    f = v / (2 * math.pi * r)
    state = {
        "x": [r, 0, 0],
        "v": [0, v, 0],
        "q": [0, 0, 0, 1],
        "w": [0, 0, 0],
        "rotor_speeds": [hover_speed("crazyflie")] * 4,
    }
    env = Environment(
        Multirotor(crazyflie, initial_state=state),
        SE3Control(crazyflie),
        ThreeDCircularTraj(center=[0, 0, 0], radius=[r, r, 0], freq=[f, f, 0]),
        sim_rate=100,
    )
    x = env.run(t_final=2, time_grid="exact")["state"]["x"]
    assert x.shape == (201, 3)
    ours = np.column_stack([cli[f"vehicle.x[{i}]"] for i in (1, 2, 3)])
    assert np.max(np.abs(ours - x)) <= 1e-12
    assert np.ptp(x[:, 1]) > 1.5  # it flew a third of the circle


def test_ports_are_the_fmus_own():
    vehicle = ports("multirotor")
    assert vehicle.elements("q") == ["q[1]", "q[2]", "q[3]", "q[4]"]
    assert vehicle.elements("rotor_speeds", 6) == [f"rotor_speeds[{i}]" for i in range(1, 7)]
    assert vehicle.variables["x[1]"].unit == "m" and vehicle.variables["x[1]"].causality == "output"
    assert all(ports("se3_controller").has(b, "input") for b in STATE)


def test_every_rule_applies_somewhere_and_every_input_is_fed_once():
    """Across the layouts, each rule connects something; no input is connected twice (connect checks)."""
    layouts = [
        quadrotor.Layout(n, a, m, e)
        for n in (4, 6)
        for a in (False, True)
        for m in (False, True)
        for e in ("", "mocap", "state")
    ]
    used = set()
    for layout in layouts:
        links = quadrotor.connections(layout)
        inputs = [(dst, i) for _, _, dst, i in links]
        assert len(inputs) == len(set(inputs))
        used |= {(src, dst) for src, _, dst, _ in links}
    expected = {(r.source, r.target) for r in quadrotor.RULES if r.target != "<each sensor>"}
    assert expected <= used | {("motors", "controller")}  # that one is the LinearController's (ssp/quadrotor_lqr.ssd)
    assert ("vehicle", "imu") in used and ("vehicle", "mocap") in used


def test_a_new_sensor_is_wired_and_recorded_from_its_description():
    """A sensor described by a Sensor record gets the vehicle outputs it reads and lands in the results."""
    from rotorfmu.systems.components import Sensor

    # the Mocap FMU under another name stands in for a new sensor: no rule names it
    extra = Sensor("tracker", "mocap", "tracker_measurements")
    layout = quadrotor.Layout(4, False, False, "", quadrotor.DEFAULT_SENSORS + (extra,))
    into = sorted(i for src, _, dst, i in quadrotor.connections(layout) if dst == "tracker" and src == "vehicle")
    assert into == sorted(e for b in STATE for e in ports("mocap").elements(b))
    keys = [key for key, _ in quadrotor.recorded(layout) if key[0] == "tracker_measurements"]
    assert keys == [("tracker_measurements", b) for b in ("x_measured", "v_measured", "q_measured", "w_measured")]


def test_unknown_port_in_a_rule_is_a_user_error():
    from rotorfmu.errors import UserError
    from rotorfmu.systems.ports import PortGroup
    from rotorfmu.systems.wiring import Rule, connect

    rule = Rule("vehicle", "wind", PortGroup("typo", ("positon",)))
    with pytest.raises(UserError, match="no variable 'positon'"):
        connect([rule], {"vehicle": ports("multirotor"), "wind": ports("wind")})


def test_the_figure_finds_the_vehicle_by_its_component_name_not_by_its_variables(tmp_path):
    from rotorfmu.cosim.plots import plot_results
    from rotorfmu.systems.plots import quadrotor_panels

    names = [f"{c}.{v}[{i}]" for c in ("vehicle", "body") for v, n in (("x", 3), ("q", 4)) for i in range(1, n + 1)]
    values = np.tile([1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0] * 2, (5, 1))
    results = Results(np.arange(5) * 0.1, names, values)
    panels = dict(quadrotor_panels(results))
    assert [label for label, *_ in panels["position (m)"]] == ["x", "y", "z"]
    renamed = Results(results.time, [n.replace("vehicle.", "craft.") for n in names], values)
    assert dict(quadrotor_panels(renamed))["position (m)"] == []  # "body" and "craft" have x and q: no guess
    assert plot_results(renamed, tmp_path / "generic.png").stat().st_size > 1000


class _Tracker:
    """A front-end sensor class as docs/architecture.md's worked example writes one (on the Mocap FMU)."""

    sensor = Sensor("tracker", "mocap", "tracker_measurements")

    def fmu_parameters(self):
        return {"sampling_rate": 100.0, **{f"pos_noise_density[{i}]": 1e-3 for i in (1, 2, 3)}}


def test_an_environment_runs_a_further_sensor_and_returns_its_measurements():
    env = Environment(
        Multirotor(crazyflie), SE3Control(crazyflie), ThreeDCircularTraj(), sim_rate=100, sensors=[_Tracker()]
    )
    results = env.run(t_final=0.5, seed=3, time_grid="exact")
    measured, true = results["tracker_measurements"]["x_measured"], results["state"]["x"]
    sigma = 1e-3 * math.sqrt(100 / 2)  # density x sqrt(f_s / 2)
    assert measured.shape == true.shape == (51, 3)
    assert 0.5 * sigma < np.std(measured - true) < 2 * sigma
    assert results["mocap_measurements"]["x"].shape == (51, 3)  # the default sensors stay


def test_a_sensor_without_the_protocol_is_refused_by_name():
    from rotorfmu.errors import UserError

    with pytest.raises(UserError, match="Environment sensors: expected a rotorfmu sensor"):
        Environment(Multirotor(crazyflie), SE3Control(crazyflie), ThreeDCircularTraj(), sensors=[object()])


def test_each_environment_object_yields_its_component_description():
    env = Environment(Multirotor(crazyflie), SE3Control(crazyflie), ThreeDCircularTraj(), sensors=[_Tracker()])
    described = {d.name: d for d in env.component_descriptions(seed=1)}
    assert list(described) == env.layout().components
    assert described["vehicle"].fmu == "multirotor" and described["vehicle"].parameters["mass"] == crazyflie["mass"]
    assert described["tracker"].fmu == "mocap" and described["tracker"].parameters["seed"] == 1 + 4
    for d in described.values():  # every value names a variable of its FMU
        assert set(d.parameters) <= set(ports(d.fmu).variables), d.name
