"""The Aerosonde's trim and linearisation against Beard & McLain's chapter-5 check values.

The book's numbers are those printed by mavsim's ``design_projects/chap05/chap5_check.py``
(github.com/randybeard/mavsim_public, commit 5a55fc6f), the companion simulator of Beard
& McLain, "Small Unmanned Aircraft" (2nd ed.): the trim at Va = 25 m/s, straight and
level, the A_lon / A_lat of (5.43), (5.50) and the transfer-function coefficients.

The check's trim was solved with gravity 9.8 m/s^2 (mavsim's parameters until its commit
5a2e24c of 2023-01-11 made it 9.81; the trim values date from 2023-01-27 and were not
re-run), its f(x*, u*), A, B and transfer functions printed with 9.81 (its a_V3 is 9.81).
Hence the dw/dt = 0.00999 = (9.81 - 9.8) cos(theta) it prints at its own trim. Trimmed
with 9.8, our equations give its trim to its printed digits, by casadi's root and by the
book's own SLSQP (tests/support/mavsim_trim.py).
"""

import math

import numpy as np
import pytest

from rotorfmu.linear import aircraft as ac
from rotorfmu.models import fixed_wing
from rotorfmu.parameters import aerosonde

# the book's trim (chap5_check.py): state u, w, theta and the inputs
BOOK_TRIM = {"u": 24.968743, "w": 1.249755, "theta": 0.0500111928, "alpha": 0.05001104395214544}
BOOK_INPUTS = {"elevator": -0.124778, "aileron": 0.001836, "rudder": -0.000303, "throttle": 0.676752}
BOOK_GRAVITY = 9.8  # m/s^2, what the check's trim was solved with (the module docstring)
BOOK_QUATERNION = {"e0": 0.999687, "e2": 0.025003}  # the trim's attitude as printed (mavsim: scalar first)
# f(x*, u*) the book prints at its trim (f_euler_, with g = 9.81): dw/dt = 0.00999 m/s^2
BOOK_F = [25.0000003, 0, -3.72226119e-06, -5.12768098e-04, 1.58782607e-03, 9.98742522e-03, 0, 0, 0,
          -4.98388573e-05, -1.47473075e-06, 2.51707628e-04]  # fmt: skip
BOOK_A_LON = [
    [-0.20676658, 0.50039026, -1.21983882, -9.79511927, -0.0],
    [-0.56064206, -4.46393561, 24.37105023, -0.53938541, -0.0],
    [0.19993539, -3.99297865, -5.29473836, 0.0, -0.0],
    [0.0, 0.0, 0.99997406, 0.0, -0.0],
    [0.04999035, -0.9987497, -0.0, 24.99958361, 0.0],
]
BOOK_A_LAT = [
    [-7.76772629e-01, 1.24975500e00, -2.49687430e01, 9.79757127e00, 0.0],
    [-3.86671935e00, -2.26288510e01, 1.09050409e01, 0.0, 0.0],
    [7.83077145e-01, -1.15091678e-01, -1.22765475e00, 0.0, 0.0],
    [0.0, 9.99999666e-01, 5.00528958e-02, 0.0, 0.0],
    [0.0, -1.67051761e-08, 1.00125153e00, 0.0, 0.0],
]
BOOK_B_LAT = [[1.48617191, 3.76496884], [130.88368125, -1.79637441], [5.01173513, -24.88134191], [0, 0], [0, 0]]
BOOK_TF = {"a_phi1": 22.62885095683996, "a_phi2": 130.88368124853207, "a_theta1": 5.294738359662443,
           "a_theta2": 99.94742395724161, "a_theta3": -36.11239040790846, "a_V1": 0.2817100013494505,
           "a_V2": 8.20722086381344, "a_V3": 9.809999999999892}  # fmt: skip
BOOK_DT = {"dT_dVa": -2.3521982958853327, "dT_ddelta_t": 90.27942950194785}


@pytest.fixture(scope="module")
def level():
    op = ac.trim("aerosonde", 25.0)
    return op, ac.linearize("aerosonde", op)


def _params(gravity=9.81):
    return fixed_wing.FixedWingParams.from_dict(dict(aerosonde, gravity=gravity))


def test_equations_reproduce_the_books_derivative_at_its_trim():
    # the same equations: f at the book's own (x*, u*) equals what the book prints, residual and all
    state = [0, 0, -100, BOOK_TRIM["u"], 0, BOOK_TRIM["w"], 0, BOOK_TRIM["theta"], 0, 0, 0, 0]
    f = fixed_wing.derivatives_euler(_params(), state, tuple(BOOK_INPUTS.values()))
    np.testing.assert_allclose(f, BOOK_F, rtol=2e-4, atol=2e-9)
    # with the gravity it was solved with, the book's trim is steady in u, w, q (to its printed digits);
    # v, p, r keep what its wings-level constraint (e1 = 0) leaves, as printed
    f = fixed_wing.derivatives_euler(_params(BOOK_GRAVITY), state, tuple(BOOK_INPUTS.values()))
    assert max(abs(f[3]), abs(f[5])) < 2e-5 and abs(f[10]) < 2e-6
    np.testing.assert_allclose([f[4], f[9], f[11]], [BOOK_F[4], BOOK_F[9], BOOK_F[11]], rtol=1e-6)


def test_propeller_differentiated_as_the_book_gives_its_numbers():
    # mavsim's dT/dVa and dT/d(delta_t) are forward differences of step 0.01: ours, so taken, agree to 1e-7
    p = _params()

    def thrust(va, dt):
        return fixed_wing.propeller(p, va, dt)[0]

    va, dt = 25.0, BOOK_INPUTS["throttle"]
    assert (thrust(va + 0.01, dt) - thrust(va, dt)) / 0.01 == pytest.approx(BOOK_DT["dT_dVa"], rel=1e-7)
    assert (thrust(va, dt + 0.01) - thrust(va, dt)) / 0.01 == pytest.approx(BOOK_DT["dT_ddelta_t"], rel=1e-7)


def test_trim_straight_and_level_matches_the_book():
    # with the book's gravity the exact root is the book's trim to its printed digits (6 decimals)
    op = ac.trim(dict(aerosonde, gravity=BOOK_GRAVITY), 25.0)
    assert op.residual < 1e-10
    assert op.Va == pytest.approx(math.hypot(op.state[3], op.state[5]), rel=1e-12)
    assert op.alpha == pytest.approx(BOOK_TRIM["alpha"], rel=1e-6)
    assert op.state[3] == pytest.approx(BOOK_TRIM["u"], abs=1e-6) and op.state[5] == pytest.approx(
        BOOK_TRIM["w"], abs=1e-6
    )
    # the throttle 2e-6 off, the aileron 1e-6 rad and the rudder 1e-5 rad: ours rolls by 1.7e-4 rad to
    # balance the side force, the book's holds the wings level and leaves dv/dt = 1.6e-3 m/s^2
    assert op.elevator == pytest.approx(BOOK_INPUTS["elevator"], abs=1e-6)
    assert op.throttle == pytest.approx(BOOK_INPUTS["throttle"], rel=1e-5)
    assert op.aileron == pytest.approx(BOOK_INPUTS["aileron"], abs=2e-6)
    assert op.rudder == pytest.approx(BOOK_INPUTS["rudder"], abs=2e-5)
    assert op.theta == pytest.approx(op.alpha, rel=1e-6)  # level: gamma = theta - alpha = 0
    assert abs(op.beta) < 1e-12


def test_the_books_optimiser_on_our_equations_lands_on_its_trim(level):
    # the book's SLSQP (its cost, constraints, start and ftol) on our equations: with its gravity
    # every printed digit of its trim, with 9.81 casadi's root; so its optimiser did not stop short
    from support.mavsim_trim import book_trim

    x, u = book_trim(_params(BOOK_GRAVITY))
    assert x[3] == pytest.approx(BOOK_TRIM["u"], abs=1e-6) and x[5] == pytest.approx(BOOK_TRIM["w"], abs=1e-6)
    assert (x[9], x[7]) == pytest.approx(tuple(BOOK_QUATERNION.values()), abs=1e-6)
    np.testing.assert_allclose(u, list(BOOK_INPUTS.values()), atol=1e-6)
    op, _ = level
    x, u = book_trim(_params())
    assert math.atan2(x[5], x[3]) == pytest.approx(op.alpha, rel=1e-5)
    assert (u[0], u[3]) == pytest.approx((op.elevator, op.throttle), rel=1e-5)


def test_eigenvalues_match_the_books_A_lon_and_A_lat(level):
    _, sys_ = level
    for ours, book in ((ac.longitudinal(sys_).A, BOOK_A_LON), (ac.lateral(sys_).A, BOOK_A_LAT)):
        mine = np.linalg.eigvals(np.asarray(ours))
        for s in np.linalg.eigvals(np.array(book)):
            if abs(s) > 1e-6:
                assert np.min(np.abs(mine - s)) <= 0.01 * abs(s), (s, mine)
    np.testing.assert_allclose(ac.lateral(sys_).B, BOOK_B_LAT, rtol=1e-4, atol=1e-9)


def test_modes_are_named_as_the_book(level):
    _, sys_ = level
    named = {m.name: m for m in ac.modes(sys_)}
    assert set(named) == {"short period", "phugoid", "altitude", "roll", "dutch roll", "spiral", "heading"}
    assert named["short period"].natural_frequency > 5 * named["phugoid"].natural_frequency
    assert (
        named["roll"].eigenvalue.real < -10 and named["spiral"].eigenvalue.real > 0
    )  # the Aerosonde's spiral diverges
    assert 0 < named["dutch roll"].damping < 1


def test_transfer_coefficients_match_the_book(level):
    op, _ = level
    tf = ac.transfer_coefficients("aerosonde", op)
    for name in ("a_phi1", "a_phi2", "a_theta1", "a_theta2", "a_theta3", "a_V3"):
        assert tf[name] == pytest.approx(BOOK_TF[name], rel=1e-6), name
    # a_V1, a_V2 hold dT/dVa, dT/d(delta_t): the book's forward differences (above), ours exact
    for name in ("a_V1", "a_V2"):
        assert tf[name] == pytest.approx(BOOK_TF[name], rel=1e-2), name


@pytest.mark.parametrize("kw", [{"gamma": math.radians(5.0)}, {"radius": 150.0}, {"radius": -200.0, "gamma": 0.03}])
def test_climbs_and_turns_are_steady(kw):
    op = ac.trim("aerosonde", 25.0, **kw)
    p = fixed_wing.FixedWingParams.from_dict(aerosonde)
    f = fixed_wing.derivatives_euler(p, op.state, op.inputs)
    gamma, radius = kw.get("gamma", 0.0), kw.get("radius", math.inf)
    assert -f[2] == pytest.approx(25.0 * math.sin(gamma), abs=1e-9)  # climb rate
    assert f[8] == pytest.approx(25.0 * math.cos(gamma) / radius, abs=1e-9)  # turn rate
    assert max(abs(x) for x in f[3:8] + f[9:12]) < 1e-9
    if not math.isinf(radius):  # a coordinated turn banks by atan(V^2 cos(gamma) / (g R)) to first order
        assert op.phi == pytest.approx(math.atan(25.0**2 * math.cos(gamma) / (9.81 * radius)), rel=0.02)


@pytest.mark.parametrize(
    "kw, fragment",
    [
        ({"Va": 9.0}, "below the stall speed 11.30 m/s"),
        ({"Va": 25.0, "radius": 30.0}, "below the minimum turn radius 63.7 m"),
        ({"Va": 25.0, "gamma": math.radians(40.0)}, "beyond throttle_max = 1"),
    ],
)
def test_impossible_trims_name_the_bound(kw, fragment):
    with pytest.raises(ac.AircraftTrimError, match=fragment):
        ac.trim("aerosonde", **kw)


def test_the_designed_autopilot_stabilises_the_whole_coupled_aircraft(level):
    # the gains come from the book's reduced transfer functions; on the full 12-state model
    # under the autopilot's own equations every mode is stable (the spiral too) but the two
    # horizontal positions, which nothing feeds back
    op, sys_ = level
    gains = ac.design_autopilot("aerosonde", op)
    tf = ac.transfer_coefficients("aerosonde", op)
    assert math.sqrt(tf["a_phi2"] * gains.roll_kp) == pytest.approx(20.0)  # the roll loop at its design wn
    eigenvalues = np.linalg.eigvals(np.asarray(ac.closed_loop("aerosonde", op, gains).A))
    assert np.sum(np.abs(eigenvalues) < 1e-9) == 2
    assert np.max(eigenvalues.real[np.abs(eigenvalues) >= 1e-9]) < -0.1
    pairs = eigenvalues[np.abs(eigenvalues.imag) > 1e-6]
    assert np.min(-pairs.real / np.abs(pairs)) > 0.5  # the dutch roll damped by the yaw damper
    # without the yaw damper the sideslip loop leaves the dutch roll nearly undamped
    from dataclasses import replace

    bare = np.linalg.eigvals(np.asarray(ac.closed_loop("aerosonde", op, replace(gains, yaw_damper_kr=0.0)).A))
    pairs = bare[np.abs(bare.imag) > 1e-6]
    assert np.min(-pairs.real / np.abs(pairs)) < 0.1


def test_cli_prints_the_trim_and_the_matrices_as_json():
    import json

    from support.cli import rotorfmu

    result = rotorfmu("linearize", "--vehicle", "aerosonde", "--speed", "25", "--json")
    assert result.returncode == 0, result.stderr
    out = json.loads(result.stdout)
    op = out["operating_point"]
    assert op["throttle"] == pytest.approx(BOOK_INPUTS["throttle"], rel=1e-3)
    assert op["alpha"] == pytest.approx(0.0501070, rel=1e-6)  # the book's trim with g = 9.81 (above)
    assert out["states"][:3] == ["pn", "pe", "pd"] and out["inputs"] == ["elevator", "aileron", "rudder", "throttle"]
    assert np.array(out["A"]).shape == (12, 12) and np.array(out["B"]).shape == (12, 4)
    lat = np.linalg.eigvals(np.array(out["lateral"]["A"]))
    assert np.min(np.abs(lat - 0.08935997)) < 1e-3  # the book's spiral
    assert {m["name"] for m in out["modes"]} >= {"short period", "phugoid", "roll", "spiral", "dutch roll"}


@pytest.mark.parametrize(
    "args, fragments",
    [
        (("--speed", "9"), ("--vehicle aerosonde", "stall speed 11.30 m/s")),
        (("--speed", "25", "--radius", "40"), ("minimum turn radius 63.7 m", "roll_max = 45 deg")),
        (("--speed", "12"), ("the trim needs elevator -56.2 deg beyond elevator_max = 45 deg",)),
    ],
)
def test_cli_refuses_impossible_trims_in_one_line(args, fragments):
    from support.cli import refused, rotorfmu

    refused(rotorfmu("linearize", "--vehicle", "aerosonde", *args), *fragments)
