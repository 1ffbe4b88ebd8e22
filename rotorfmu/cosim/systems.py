"""The repository's system files in ``ssp/``, generated from the vehicle parameter sets.

``ssp/quadrotor.ssd`` is for now the open-loop plant: the ``vehicle`` (Multirotor) and
its ``motors`` (Motors), coupled by rotor speed and its derivative (see
``docs/architecture.md``), with the motor commands held at the hover speed plus a
small left/right asymmetry so the vehicle visibly rolls away. Run
``python -m rotorfmu.cosim.systems`` to regenerate every file; a test checks that
the committed files equal what this module writes.

libcosim applies only a component's first parameter binding (and any binding whose
parameter set is named ""), so the open-loop command is an inline set with an empty
name: both libcosim and rotorfmu's master then apply the vehicle's motor file and
the command.
"""

from pathlib import Path

from ..vehicles import get
from ..vehicles.ssv import hover_speed, ssv_paths, write_vehicle_ssvs
from .ssd import (Component, Connection, Connector, DefaultExperiment, ParameterBinding, SystemStructure,
                  write_ssd)
from .ssv import ParameterSet

REPOSITORY_SSP = Path(__file__).resolve().parents[2] / "ssp"
UNITS = {"m": {"m": 1}, "m/s": {"m": 1, "s": -1}, "m/s2": {"m": 1, "s": -2}, "1": {},
         "rad/s": {"rad": 1, "s": -1}, "rad/s2": {"rad": 1, "s": -2}}
# Relative command offsets per rotor: rotors 1 and 4 (the left side of RotorPy's
# quad-X) a little faster, so the vehicle rolls right and drifts to -y.
OPEN_LOOP_ASYMMETRY = (1e-4, 0.0, 0.0, 1e-4)


def _vector(name, n, kind, unit):
    return [Connector(f"{name}[{i}]", kind, "Real", unit) for i in range(1, n + 1)]


def quadrotor(vehicle="crazyflie", *, stop_time=10.0, step_size=0.01, fmu_dir="../fmus/build",
              ssv_dir="vehicles", asymmetry=OPEN_LOOP_ASYMMETRY):
    """The open-loop quadrotor plant as a :class:`~rotorfmu.cosim.ssd.SystemStructure`.

    Parameters
    ----------
    vehicle : str
        A name in :data:`rotorfmu.vehicles.VEHICLES`.
    stop_time, step_size : float
        DefaultExperiment stop time and base step (OSP annotation), s.
    fmu_dir, ssv_dir : str
        Where the FMUs and the vehicle ``.ssv`` files are, relative to the ``.ssd``.
    asymmetry : sequence of float
        Relative offset of each rotor's command from the hover speed.
    """
    n = int(get(vehicle)["num_rotors"])
    hover = hover_speed(vehicle)
    offsets = list(asymmetry) + [0.0] * (n - len(asymmetry))
    body_ssv, motors_ssv = (f"{ssv_dir}/{p.name}" for p in ssv_paths(".", vehicle))
    body = Component("vehicle", f"{fmu_dir}/Multirotor.fmu",
                     _vector("rotor_speeds", n, "input", "rad/s") + _vector("rotor_speeds_dot", n, "input", "rad/s2")
                     + _vector("x", 3, "output", "m") + _vector("v", 3, "output", "m/s")
                     + _vector("q", 4, "output", "1") + _vector("w", 3, "output", "rad/s")
                     + _vector("v_dot", 3, "output", "m/s2") + _vector("w_dot", 3, "output", "rad/s2"),
                     [ParameterBinding(source=body_ssv)])
    command = ParameterSet("")  # the empty name makes libcosim apply it too (module docstring)
    for i in range(n):
        command.add(f"rotor_speeds0[{i + 1}]", hover, "Real")
    for i in range(n):
        command.add(f"cmd_motor_speeds[{i + 1}]", hover * (1.0 + offsets[i]), "Real")
    motors = Component("motors", f"{fmu_dir}/Motors.fmu",
                       _vector("cmd_motor_speeds", n, "input", "rad/s") + _vector("rotor_speeds", n, "output", "rad/s")
                       + _vector("rotor_speeds_dot", n, "output", "rad/s2"),
                       [ParameterBinding(source=motors_ssv), ParameterBinding(values=command)])
    connections = [Connection("motors", f"{name}[{i}]", "vehicle", f"{name}[{i}]")
                   for name in ("rotor_speeds", "rotor_speeds_dot") for i in range(1, n + 1)]
    return SystemStructure("quadrotor", [body, motors], connections,
                           DefaultExperiment(0.0, stop_time, step_size), dict(UNITS), system_name="quadrotor",
                           description=f"{vehicle}: Multirotor body and Motors, open loop (motor commands held)")


def write_repository_systems(ssp_dir=REPOSITORY_SSP):
    """Write ``quadrotor.ssd`` and ``vehicles/*.ssv`` into ``ssp_dir``; return the paths."""
    ssp_dir = Path(ssp_dir)
    written = write_vehicle_ssvs(ssp_dir / "vehicles")
    structure = quadrotor()
    write_ssd(structure, ssp_dir / "quadrotor.ssd")
    return [ssp_dir / "quadrotor.ssd"] + written


if __name__ == "__main__":
    for path in write_repository_systems():
        print(path)
