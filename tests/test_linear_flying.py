"""Any design flies: LinearStateFeedback in Python, as the LinearController FMU, on RotorPy's plant."""

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from rotorfmu import build, vehicles
from rotorfmu.linear import LinearStateFeedback, linearize, trim
from rotorfmu.linear.analysis import kalman, lqg, lqi, lqr
from rotorfmu.linear.export import STATE_LIMITS, input_limits

INPUT_LIMITS = input_limits(0.03)
INTEGRALS = {"x": 0.05, "y": 0.05, "z": 0.05, "yaw": 0.1}
POSE = ["x", "y", "z", "roll", "pitch", "yaw"]


@pytest.fixture(scope="module")
def fmus():
    return {"LinearController": build.build_fmu("LinearController")}


@pytest.fixture(scope="module")
def hover():
    op = trim("crazyflie")
    return op, linearize("crazyflie", op, inputs="wrench", wind_input=True)


def _designs(plant):
    state_feedback = lqr(plant, STATE_LIMITS, INPUT_LIMITS)
    noise = {"wind_x": 1.0, "wind_y": 1.0, "wind_z": 1.0, "wx": 1.0, "wy": 1.0, "wz": 1.0}
    return {
        "lqr": state_feedback,
        "lqi": lqi(plant, STATE_LIMITS, INPUT_LIMITS, INTEGRALS),
        "lqg": lqg(plant, state_feedback, kalman(plant, POSE, noise, {y: 1e-4 for y in POSE})),
    }


def _random_state(rng, op):
    q = np.array([0.0, 0.0, 0.0, 1.0]) + rng.normal(size=4) * 0.05
    return {
        "x": op.x + rng.normal(size=3) * 0.1,
        "v": op.v + rng.normal(size=3) * 0.1,
        "q": q / np.linalg.norm(q),
        "w": rng.normal(size=3) * 0.2,
        "rotor_speeds": op.rotor_speeds + rng.normal(size=4) * 10,
    }


def _unclipped(law, state, t):
    return law.op.rotor_speeds + law.Cc @ law.xc + law.Dc @ law.deviation(state, t)


@pytest.mark.parametrize("kind", ["lqr", "lqi", "lqg"])
def test_fmu_runs_the_same_law_as_python(kind, hover, instance, rng):
    op, plant = hover
    law = LinearStateFeedback("crazyflie", op, _designs(plant)[kind])
    assert law.num_controller_states == {"lqr": 0, "lqi": 4, "lqg": 16}[kind]
    inst = instance("LinearController", **{k: v for k, v in _flat(law.fmu_parameters(sample_period=0.01)).items()})
    inst.init()
    for k in range(20):
        state = _random_state(rng, op)
        inst.set(**{key: state[key] for key in ("x", "v", "q", "w", "rotor_speeds")})
        law.update(0.01 * k, state)
        np.testing.assert_allclose(inst.get("cmd_motor_speeds", 4), _unclipped(law, state, 0.01 * k), rtol=1e-11)
        inst.step(0.01)
    if kind != "lqr":
        assert np.any(np.abs(law.xc) > 0)
        Ad, Bd = law.transition(0.01)  # the state after the last step
        expected = Ad @ law.xc + Bd @ law.deviation(state, 0.19)
        np.testing.assert_allclose(
            inst.get("controller_state", law.num_controller_states), expected, rtol=1e-9, atol=1e-12
        )


def _flat(values):
    """{base: value} for Instance.set: scalars as they are, vectors and matrices as lists in order."""
    out = {}
    for name, value in values.items():
        base = name.split("[")[0]
        if "[" in name:
            out.setdefault(base, []).append(value)
        else:
            out[name] = value
    return out


def test_fmu_refuses_a_step_it_was_not_designed_for(hover, instance):
    op, plant = hover
    law = LinearStateFeedback("crazyflie", op, _designs(plant)["lqi"])
    inst = instance("LinearController", **_flat(law.fmu_parameters(sample_period=0.01))).init()
    with pytest.raises(FMICallException):
        inst.step(0.02)
    assert any("sample_period = 0.01 s, not 0.02 s" in message for _, message in inst.logs)


def test_forward_flight_reference_moves_with_the_trim(instance):
    op = trim("crazyflie", velocity=(2.0, 0.0, 0.0))
    plant = linearize("crazyflie", op, inputs="wrench")
    law = LinearStateFeedback("crazyflie", op, lqr(plant, STATE_LIMITS, INPUT_LIMITS))
    inst = instance("LinearController", **_flat(law.fmu_parameters())).init()
    state = op.rotorpy_state()
    for k in range(5):
        state["x"] = op.x + op.v * 0.01 * k  # on the moving reference: the trim command
        inst.set(**{key: state[key] for key in ("x", "v", "q", "w", "rotor_speeds")})
        np.testing.assert_allclose(inst.get("cmd_motor_speeds", 4), op.rotor_speeds, rtol=1e-12)
        np.testing.assert_allclose(law.command(state, 0.01 * k), op.rotor_speeds, rtol=1e-12)
        inst.step(0.01)
    assert law.s0_dot[:3].tolist() == [2.0, 0.0, 0.0]


def test_a_gain_and_its_design_fly_the_same(hover):
    op, plant = hover
    design = lqr(plant, STATE_LIMITS, INPUT_LIMITS)
    by_design = LinearStateFeedback("crazyflie", op, design)
    by_gain = LinearStateFeedback("crazyflie", op, design.K[:4])  # the wrench rows
    np.testing.assert_allclose(by_design.K_rotor, by_gain.K_rotor, rtol=1e-12)


def test_lqi_holds_hover_in_a_crosswind_on_rotorpys_own_plant(hover):
    """RotorPy's Multirotor (its own RK45) in a 1 m/s crosswind: LQR is 3.88 cm off, LQI returns."""
    from rotorpy.vehicles.multirotor import Multirotor

    op, plant = hover
    law = LinearStateFeedback("crazyflie", op, _designs(plant)["lqi"])
    vehicle = Multirotor(vehicles.get("crazyflie"), initial_state=op.rotorpy_state())
    state = op.rotorpy_state()
    for k in range(501):
        state["wind"] = np.array([0.0, 1.0, 0.0])
        control = law.update(0.01 * k, state)
        if k == 100:
            assert state["x"][1] > 0.005  # blown off first
        state = vehicle.step(state, control, 0.01)
    assert np.linalg.norm(state["x"] - op.x) < 1e-4


# --- in Environment and as an SSP system --------------------------------------------------


def _environment(op, law, wind=(0.0, 0.0, 0.0), vehicle="crazyflie"):
    from rotorfmu import Environment, Multirotor
    from rotorfmu.trajectories import HoverTraj
    from rotorfmu.wind import ConstantWind

    return Environment(
        vehicle=Multirotor(vehicles.get(vehicle), initial_state=op.rotorpy_state()),
        controller=law,
        trajectory=HoverTraj(x0=op.x),
        wind_profile=ConstantWind(*wind),
        sim_rate=100,
    )


def test_lqi_flown_by_environment_holds_its_hover_point_in_a_crosswind(hover):
    """The issue's criterion: within 1 mm of the hover point after 10 s in a 1 m/s crosswind
    (measured 2.8e-11 m; the LQR alone stays 3.88 cm off, as on RotorPy's plant)."""
    op, plant = hover
    law = LinearStateFeedback("crazyflie", op, _designs(plant)["lqi"])
    results = _environment(op, law, wind=(0.0, 1.0, 0.0)).run(t_final=10)
    x = results["state"]["x"]
    assert x[100, 1] > 0.005  # the wind blew it off first
    assert np.linalg.norm(x[-1] - op.x) < 1e-3
    assert np.isnan(results["control"]["cmd_thrust"]).all()  # a state feedback has no thrust command
    plain = _environment(op, LinearStateFeedback("crazyflie", op, _designs(plant)["lqr"]), wind=(0.0, 1.0, 0.0)).run(
        t_final=3
    )
    assert plain["state"]["x"][-1, 1] == pytest.approx(0.0388, abs=5e-4)


def test_forward_flight_design_flies_along_with_its_trim():
    op = trim("crazyflie", velocity=(2.0, 0.0, 0.0))
    plant = linearize("crazyflie", op, inputs="wrench")
    law = LinearStateFeedback("crazyflie", op, lqr(plant, STATE_LIMITS, INPUT_LIMITS))
    results = _environment(op, law).run(t_final=3)
    t, x = results["time"], results["state"]["x"]
    np.testing.assert_allclose(x[:, 0], op.x[0] + 2.0 * t, atol=1e-6)  # not pulled back to x_op
    assert np.abs(x[:, 1:]).max() < 1e-6


def test_a_state_feedback_environment_is_an_ssp_system(hover, tmp_path):
    from rotorfmu.cosim.archive import pack
    from rotorfmu.cosim.master import simulate

    op, plant = hover
    law = LinearStateFeedback("crazyflie", op, _designs(plant)["lqi"])
    env = _environment(op, law, wind=(0.0, 1.0, 0.0))
    results = env.run(t_final=1)
    structure = env.system_structure(t_final=1, seed=1)
    assert "LinearController" in {c.source.rsplit("/", 1)[-1].split(".")[0] for c in structure.components}
    replay = simulate(pack(structure, tmp_path / "lqi.ssp"))
    np.testing.assert_allclose(replay["vehicle.x[2]"], results["state"]["x"][:, 1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(replay["controller.controller_state[2]"][-1], law_state_after(law, results), atol=1e-12)


def law_state_after(law, results):
    """int y dt at the last point, from the recorded flight (the integral the FMU held)."""
    y = results["state"]["x"][:-1, 1] - law.s0[1]
    return 0.01 * float(np.sum(y))


def test_lqg_flown_by_environment_returns_from_an_offset_like_its_sampled_linear_loop(hover):
    """The 16-state estimator runs inside the LinearController FMU: from 5 cm off in x the
    nonlinear flight follows the sampled-data linear loop (ZOH plant, the FMU's Ad, Bd)."""
    from rotorfmu import Environment, Multirotor
    from rotorfmu.linear.analysis import discretize
    from rotorfmu.trajectories import HoverTraj

    op, plant = hover
    law = LinearStateFeedback("crazyflie", op, _designs(plant)["lqg"])
    start = op.rotorpy_state()
    start["x"] = op.x + np.array([0.05, 0.0, 0.0])
    env = Environment(
        vehicle=Multirotor(vehicles.get("crazyflie"), initial_state=start),
        controller=law,
        trajectory=HoverTraj(),
        sim_rate=100,
    )
    x = env.run(t_final=3)["state"]["x"][:301, 0]
    rotor_plant = discretize(linearize("crazyflie", op), 0.01)  # commanded rotor speeds in
    A, B = np.asarray(rotor_plant.A), np.asarray(rotor_plant.B)
    Ad, Bd = law.transition(0.01)
    s, xc, linear = np.zeros(16), np.zeros(16), []
    s[0] = 0.05
    for _ in range(301):
        linear.append(s[0])
        u = law.Cc @ xc + law.Dc @ s
        s, xc = A @ s + B @ u, Ad @ xc + Bd @ s
    assert abs(x[-1]) < 0.1 * 0.05
    assert np.max(np.abs(x - np.array(linear))) < 0.01 * 0.05
