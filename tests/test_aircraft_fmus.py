"""The Aerosonde and Autopilot FMUs: fmpy's validator, the defaults, a trimmed turn, ME against CS, the input bounds."""

import math
import types

import fmpy
import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from rotorfmu.build import build_fmu
from rotorfmu.linear import aircraft as ac
from rotorfmu.native import build_native_fmu, twins
from rotorfmu.parameters import aerosonde
from support.fmi import Instance

MANOEUVRE = {"aileron": 0.02, "elevator": -0.145, "throttle": 0.8, "rudder": 0.0, "wind[1]": 3.0, "wind[2]": 1.0}
MANOEUVRE.update({"gust[1]": 1.0, "gust[3]": -0.5})  # m/s, body
POSITION = ["position[1]", "position[2]", "position[3]"]


@pytest.fixture(scope="module")
def fmus():
    return {
        "python": build_fmu("aerosonde"),
        "autopilot": build_fmu("autopilot"),
        "autopilot_native": build_native_fmu("Autopilot"),
        "sensors": build_fmu("aircraft_sensors"),
        "native": build_native_fmu("Aerosonde"),
        "native3": build_native_fmu("Aerosonde", fmi_version=3),
    }


def test_the_fmus_pass_fmpys_validator(fmus):
    for path in fmus.values():
        assert validate_fmu(str(path)) == [], path


def _script(identifier):
    """The FMU script's module-level names (the twin's methods see them)."""
    return types.SimpleNamespace(**twins.twin(identifier).prepare.__globals__)


def test_the_fmus_defaults_are_the_parameter_set_its_trim_and_the_books_design():
    aircraft, autopilot = _script("Aerosonde"), _script("Autopilot")
    for name, value in aircraft.AEROSONDE.items():
        assert value == pytest.approx(aerosonde[name], rel=1e-12), name
    op = ac.trim("aerosonde", 25.0)
    np.testing.assert_allclose(aircraft.TRIM_VELOCITY, op.state[3:6], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(aircraft.TRIM_INPUTS, op.inputs, rtol=1e-9)
    assert aircraft.TRIM_THETA == pytest.approx(op.theta, rel=1e-9)
    design = ac.design_autopilot("aerosonde", op).fmu_parameters()
    for name, value in autopilot.DESIGN.items():
        assert value == pytest.approx(design[name], rel=1e-9, abs=1e-12), name


def test_a_trimmed_turn_flies_its_circle(fmus):
    # the trim of a right turn of 150 m flown open loop: the track stays on the circle, the airspeed at 25 m/s
    op = ac.trim("aerosonde", 25.0, radius=150.0)
    from rotorfmu.models.rotation import quaternion_from_euler_zyx

    q0 = quaternion_from_euler_zyx(0.0, op.theta, op.phi)
    fmu = Instance(fmus["python"], substeps=4, velocity0=op.state[3:6], q0=q0, rates0=op.state[9:12])
    fmu.set(**dict(zip(("elevator", "aileron", "rudder", "throttle"), op.inputs))).init()
    chi = fmu.get("chi")  # the course, a little left of the heading (the banked wing's w has an east part)
    centre = (-150.0 * math.sin(chi), 150.0 * math.cos(chi))  # turning right: the centre is 150 m to the right
    radii, speeds = [], []
    for _ in range(60):
        fmu.step(0.1)
        north, east, _ = fmu.get("position", 3)
        radii.append(math.hypot(north - centre[0], east - centre[1]))
        speeds.append(fmu.get("Va"))
    fmu.free()
    assert max(abs(r - 150.0) for r in radii) < 1e-6  # over 6 s, a third of the circle
    assert max(abs(s - 25.0) for s in speeds) < 1e-9


def test_level_flight_reads_the_weight_and_a_body_gust_enters_the_airspeed(fmus):
    # the trim in still air: the specific force is R^T (0, 0, -g) (lift and thrust hold the weight), an
    # accelerometer reads (g sin(theta), -g sin(phi) cos(theta), -g cos(phi) cos(theta)); a gust along body x
    # of 2 m/s is a 2 m/s tailwind: the airspeed drops to 23 m/s at once and the force follows the lost lift
    from rotorfmu.models.rotation import quaternion_from_euler_zyx

    op = ac.trim("aerosonde", 25.0)
    start = {"q0": quaternion_from_euler_zyx(0.0, op.theta, op.phi), "velocity0": op.state[3:6]}
    start.update(zip(("elevator", "aileron", "rudder", "throttle"), op.inputs))
    st, ct, sf, cf = math.sin(op.theta), math.cos(op.theta), math.sin(op.phi), math.cos(op.phi)
    expected = (9.81 * st, -9.81 * sf * ct, -9.81 * cf * ct)
    for kind in ("python", "native"):
        fmu = Instance(fmus[kind], **start).init()
        np.testing.assert_allclose(fmu.get("specific_force", 3), expected, atol=1e-9)
        fmu.step(0.01)
        np.testing.assert_allclose(fmu.get("specific_force", 3), expected, atol=1e-9)
        fmu.set(**{"gust[1]": 2.0}).step(0.01)
        u, _, w = fmu.get("velocity", 3)
        assert fmu.get("Va") == pytest.approx(math.hypot(u - 2.0, w), rel=1e-12)
        assert fmu.get("Va") == pytest.approx(23.0, abs=0.02)
        assert fmu.get("specific_force", 3)[2] > -9.81 * (23.0 / 25.0) ** 2 * 1.1  # lift ~ Va^2
        fmu.free()


def test_the_native_autopilot_equals_its_twin_in_and_out_of_saturation(fmus):
    # 200 steps of random flight states about the trim, the commands stepped at 0.5 s: every output and
    # integrator equal, the surfaces both inside and at their limits
    import random

    rng = random.Random(23)
    commands = {"step_time": 0.5, "altitude_step": 10.0, "course_step": 0.4, "airspeed_step": -2.0}
    pair = [Instance(fmus[kind], **commands).init() for kind in ("autopilot", "autopilot_native")]
    names = ("elevator", "aileron", "rudder", "throttle", "phi_c", "theta_c", "airspeed_c", "altitude_c", "course_c")
    at_limit = []
    for _ in range(200):
        spread = rng.choice((0.1, 1.0))
        inputs = {"Va": 25 + 3 * spread * rng.gauss(0, 1), "altitude": 100 + 5 * spread * rng.gauss(0, 1)}
        inputs.update({name: spread * rng.gauss(0, 0.2) for name in ("chi", "phi", "theta", "beta")})
        inputs.update({f"rates[{i}]": spread * rng.gauss(0, 0.3) for i in (1, 2, 3)})
        python, native = ([f.set(**inputs).get(n) for n in names] + f.get("integrators", 5) for f in pair)
        assert native == python
        at_limit.append(abs(python[0]) == pytest.approx(math.radians(45.0)))  # the elevator
        for f in pair:
            f.step(0.01)
    assert 10 < sum(at_limit) < 190
    for f in pair:
        f.free()


def _run(path, **options):
    return fmpy.simulate_fmu(
        str(path),
        stop_time=10.0,
        output_interval=0.01,
        start_values={**MANOEUVRE, "substeps": 4},
        output=POSITION,
        **options,
    )


def _positions(result):
    return np.column_stack([result[name] for name in POSITION])


def test_model_exchange_and_co_simulation_agree_over_a_manoeuvre(fmus):
    # 10 s of held off-trim surfaces and throttle in a crosswind: it rolls past 70 deg, turns and climbs
    cs = _positions(_run(fmus["native"], step_size=0.01))
    assert np.ptp(cs[:, 1]) > 100.0  # it turned
    np.testing.assert_array_equal(_positions(_run(fmus["python"], step_size=0.01)), cs)  # the twin, bit for bit
    for path in (fmus["native"], fmus["native3"]):
        me = _positions(_run(path, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10))
        assert np.max(np.abs(me - cs)) < 1e-6, path
    np.testing.assert_array_equal(_positions(_run(fmus["native3"], step_size=0.01)), cs)


@pytest.mark.parametrize("kind", ["python", "native"])
def test_a_surface_beyond_its_limit_is_refused_naming_the_bound(fmus, kind):
    fmu = Instance(fmus[kind], elevator=0.9)
    with pytest.raises(FMICallException):
        fmu.init()
    assert any("elevator = 0.9 violates -0.785398" in m and "<= elevator <= 0.785398" in m for m in fmu.errors())
    fmu.free()
    fmu = Instance(fmus[kind]).init()
    fmu.step(0.01).set(throttle=1.5)
    with pytest.raises(FMICallException):
        fmu.step(0.01)
    assert any("throttle = 1.5 violates 0 <= throttle <= 1" in m for m in fmu.errors()), fmu.errors()
    fmu.free()
