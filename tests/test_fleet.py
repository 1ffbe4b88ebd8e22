"""The fleet engine (rotorfmu.cosim.fleet) on the toy loop: its C start and sweep against masters of their own.

The toys are pythonfmu FMUs (tests/support/toy_fmus.py): ``lag`` relaxes y towards k u with
time constant tau, ``int`` integrates lag's rate and passes its unconnected input ``b``
through to ``d`` (the fleet input here). The replicated fleet (every member's FMUs
instantiated and initialised by two C calls, each step one C call) must give each member's
rows exactly as a master of its own stepping it in Python does.
"""

import numpy as np
import pytest

from rotorfmu.cosim import Master
from rotorfmu.cosim.fleet import Fleet, FleetError, fleet_function
from rotorfmu.errors import UserError
from support import systems

pytestmark = pytest.mark.skipif(fleet_function() is None, reason="no C compiler for the fleet")
OUTPUTS = ["lag.y", "int.p", "int.d"]
STEPS = 6
MEMBERS = [{"lag.tau": 0.2, "lag.k": 0.5}, {"lag.tau": 0.1, "lag.k": 2.0}, {"lag.tau": 0.4, "lag.k": 1.0}]


@pytest.fixture(scope="module")
def path(tmp_path_factory):
    return systems.write(systems.loop_structure(), tmp_path_factory.mktemp("fleet"))


def _inputs(step, n):
    return np.arange(n)[:, None] + 0.25 * step  # each member its own b


def _fly(fleet, steps=STEPS, failures=None):
    rows = [fleet.outputs.copy()]
    active = np.arange(len(fleet.outputs))
    for k in range(steps):
        fleet.inputs[:] = _inputs(k, len(active))
        fleet.step(active, failures)
        rows.append(fleet.outputs.copy())
    return np.array(rows)


def _replicated(path, members):
    template = Master(path, record=OUTPUTS, check_finite=False)
    template.initialize()
    try:
        return Fleet.replicate(template, members, ["int.b"], OUTPUTS)
    finally:
        template.close()


def _masters(path, members):
    masters = []
    for values in members:
        masters.append(Master(path, parameters=values, record=OUTPUTS, check_finite=False, sweep="python"))
        masters[-1].initialize()
    return Fleet(masters, ["int.b"], OUTPUTS)


def test_replicated_members_fly_as_masters_of_their_own(path):
    with _replicated(path, MEMBERS) as fleet, _masters(path, MEMBERS) as alone:
        assert fleet.compiled and not alone.compiled
        ours, theirs = _fly(fleet), _fly(alone)
    np.testing.assert_array_equal(ours, theirs)
    np.testing.assert_array_equal(ours[1:, :, 2], [_inputs(k, 3)[:, 0] for k in range(STEPS)])  # b arrives as d
    assert np.all(np.diff(ours[1:, :, 0], axis=1) != 0)  # the members' own parameters
    with _replicated(path, MEMBERS[1:2]) as one:  # a member does not depend on its fleet
        np.testing.assert_array_equal(_fly(one)[:, 0, :2], ours[:, 1, :2])


def test_a_member_failing_mid_run_is_named_and_the_others_go_on(path):
    members = [dict(values, **{"lag.fail_at": at}) for values, at in zip(MEMBERS, (-1.0, 0.25, -1.0))]
    with _replicated(path, members) as fleet:
        _fly(fleet, 2)
        with pytest.raises(FleetError) as caught:
            fleet.inputs[:] = _inputs(2, 3)
            fleet.step(np.arange(3))
        text = str(caught.value)
        assert caught.value.index == 1 and text.startswith("system 1: component 'lag' failed at t = 0.2 s"), text
        assert "lag diverged at t=0.2" in text and "\n" not in text  # the FMU's log, routed to member 1
        rows = [fleet.outputs.copy()]
        for k in range(3, STEPS):  # the others keep stepping
            fleet.inputs[:] = _inputs(k, 3)
            fleet.step([0, 2])
            rows.append(fleet.outputs.copy())
    with _replicated(path, MEMBERS) as healthy:
        expected = _fly(healthy)
    np.testing.assert_array_equal(np.array(rows)[:, [0, 2]], expected[3:, [0, 2]])


def test_a_renewed_member_restarts_from_t0_alone(path):
    with _replicated(path, MEMBERS) as fleet:
        _fly(fleet, 3)
        fleet.renew(0, MEMBERS[2])
        renewed = _fly(fleet, 3)
    with _replicated(path, [MEMBERS[2]]) as fresh:
        np.testing.assert_array_equal(renewed[:, 0], _fly(fresh, 3)[:, 0])
    with pytest.raises(UserError, match=r"^system 1: lag.tau = nan is not a finite number"):
        with _replicated(path, [MEMBERS[0], {"lag.tau": np.nan, "lag.k": 1.0}]):
            pass
