"""The benchmark circle as the truth for hosts: RotorPy 3.0.0's flight, rotorfmu's default flight, and
what an archive packed by ``rotorfmu pack`` declares.

A host's flight is judged against both: within ``HOST_TOLERANCE`` of rotorfmu's default
flight (``rotorfmu simulate`` of the system, Gauss-Seidel at its 10 ms step) and of
RotorPy's own flight of the circle, vehicle positions at RotorPy's samples.
"""

import functools
import zipfile
from pathlib import Path

import numpy as np
from lxml import etree

from support.cli import rotorfmu

REPO = Path(__file__).resolve().parents[2]
SSP = REPO / "ssp"
NAMES = [f"vehicle.x[{i}]" for i in (1, 2, 3)]
HOST_TOLERANCE = 0.01  # m, at every sample over 10 s
RADIUS, SPEED, H = 1.5, 2.5, 0.01


def pack(ssd, out):
    """``rotorfmu pack SSD --out OUT`` as a user runs it; the archive."""
    done = rotorfmu("pack", ssd, "--out", out)
    assert done.returncode == 0, done.stderr
    return Path(out)


def declared_step(ssp):
    """The communication step the archive declares: its OSP baseStepSize, checked equal to OMSimulator's."""
    with zipfile.ZipFile(ssp) as z:
        root = etree.fromstring(z.read("SystemStructure.ssd"))
    osp = {float(e.get("baseStepSize")) for e in root.iter("{*}FixedStepAlgorithm")}
    oms = {float(e.get("stepSize")) for e in root.iter("{*}FixedStepMaster")}
    assert len(osp) == 1 and osp == oms, (osp, oms)
    return osp.pop()


@functools.cache
def default_flight(ssd="quadrotor.ssd"):
    """rotorfmu's default flight of ``ssp/<ssd>``: (times, positions (N, 3)), Gauss-Seidel at the system's step."""
    from rotorfmu.cosim import Master

    with Master(SSP / ssd, record=NAMES) as master:
        results = master.run()
    return np.asarray(results.time), np.column_stack([results[n] for n in NAMES])


def rotorpy_circle(vehicle="crazyflie", t_final=10.0, wind=None):
    """RotorPy 3.0.0's Environment on the benchmark circle (``vehicle``'s parameters, its vehicle at rtol 1e-10,
    ``wind`` a RotorPy wind profile or none): positions (N, 3) at t_k = k h (RotorPy accumulates t += dt;
    compared by index)."""
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.environments import Environment
    from rotorpy.trajectories.circular_traj import ThreeDCircularTraj
    from rotorpy.vehicles.multirotor import Multirotor
    from rotorpy.wind.default_winds import NoWind

    from rotorfmu import vehicles
    from rotorfmu.parameters.ssv import hover_speed

    params = vehicles.get(vehicle)
    f = SPEED / (2 * np.pi * RADIUS)
    trajectory = ThreeDCircularTraj(
        center=np.zeros(3), radius=np.array([RADIUS, RADIUS, 0.0]), freq=np.array([f, f, 0.0])
    )
    x0 = {
        "x": np.array([RADIUS, 0.0, 0.0]),
        "v": np.array([0.0, SPEED, 0.0]),
        "q": np.array([0.0, 0.0, 0.0, 1.0]),
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(params["num_rotors"], hover_speed(vehicle)),
    }
    vehicle_model = Multirotor(
        params, initial_state=x0, integrator_kwargs={"method": "RK45", "rtol": 1e-10, "atol": 1e-12}
    )
    env = Environment(
        vehicle=vehicle_model,
        controller=SE3Control(params),
        trajectory=trajectory,
        wind_profile=wind or NoWind(),
        sim_rate=round(1 / H),
    )
    return env.run(t_final=t_final, use_mocap=False, terminate=False, plot=False)["state"]["x"]


@functools.cache
def rotorpy_flight(t_final=10.0):
    """RotorPy's flight of the benchmark circle with the Crazyflie in still air (``rotorpy_circle``), once a
    process."""
    return rotorpy_circle("crazyflie", t_final)


def at_default_samples(times, positions, t_final=None):
    """The host's positions at the default flight's sample times t_k = k h (up to ``t_final``)."""
    reference, _ = default_flight()
    if t_final is not None:
        reference = reference[reference <= t_final + 1e-9]
    index = np.searchsorted(times, reference - 1e-9)
    assert index[-1] < len(times), f"the host stopped at t = {times[-1]!r} s, before {reference[-1]!r} s"
    np.testing.assert_allclose(times[index], reference, atol=1e-9)
    return positions[index]


def off_course(times, positions, ssd="quadrotor.ssd", t_final=None):
    """(max distance from rotorfmu's default flight, from RotorPy's flight), m, over the host's samples."""
    ours = at_default_samples(times, positions, t_final)
    _, default = default_flight(ssd)
    theirs = rotorpy_flight()
    n = len(ours)
    assert len(theirs) >= n and len(default) >= n
    return (
        float(np.max(np.linalg.norm(ours - default[:n], axis=1))),
        float(np.max(np.linalg.norm(ours - theirs[:n], axis=1))),
    )
