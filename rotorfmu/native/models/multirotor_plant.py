"""The native MultirotorPlant: the Multirotor and its Motors' first-order lag in one FMU.

The plant's variables are its two twins' (``fmus/multirotor_fmu.py``,
``fmus/motors_fmu.py``) under the same names: the Multirotor's parameters and the
Motors' ``motor_noise_std``, ``seed`` and ``rotor_speeds0``, the Motors' input
``cmd_motor_speeds`` and the Multirotor's ``wind``, the Multirotor's state outputs and
the Motors' ``rotor_speeds`` and ``rotor_speeds_dot``. ``rotor_coupling`` has no place
here: the rotor speeds are the plant's own states. In Model Exchange the continuous
states are x, v, q, w and the eight rotor speeds (an unused slot's derivative is 0).

Co-Simulation steps as the pair does under a master: the body by the Multirotor's RK4
sub-steps with the rotor speeds inside the step following the exact lag to the held
command (``rotor_speed_in_step`` with the first-order-lag coupling, fed the Motors'
rate (clip(cmd) - w) / tau_m), the rotor speeds by the Motors' exact step plus its
noise and clipping. Model Exchange hands the importer's solver
dw/dt = (clip(cmd) - w) / tau_m beside the body's derivatives; the motor noise is
Co-Simulation only (a draw per communication step has no continuous-time meaning), and
a Model Exchange instance refuses ``motor_noise_std > 0`` at exitInitializationMode.
"""

from ...fmu_runtime.table import OUTPUT, Table, real, vector
from ...models import motors as motor_equations
from .. import twins
from . import motors, multirotor

IDENTIFIER = "MultirotorPlant"
MODEL_FILE = "multirotor_plant_model.c"
STATE_VARIABLES = ("x", "v", "q", "w", "rotor_speeds")
GROUND_EVENT = True
TWINS = ("Multirotor", "Motors")

# (twin, base names) in the plant's order: the vehicle and drag blocks first, as rf_vehicle.h wants them, and
# x, v, q, w, rotor_speeds contiguous, the Model Exchange state
_LAYOUT = (
    ("Multirotor", "mass Ixx Iyy Izz Ixy Ixz Iyz num_rotors rotor_pos rotor_directions k_eta k_m g"),
    ("Multirotor", "c_Dx c_Dy c_Dz k_d k_z k_h k_flap"),
    ("Motors", "tau_m rotor_speed_min rotor_speed_max"),
    ("Multirotor", "aero substeps x0 v0 q0 w0"),
    ("Motors", "motor_noise_std seed rotor_speeds0 cmd_motor_speeds"),
    ("Multirotor", "wind x v q w"),
    ("Motors", "rotor_speeds rotor_speeds_dot"),
    (None, "v_dot w_dot"),
    ("Multirotor", "enable_ground ground_friction_beta"),
)


def _accelerations():
    """The Multirotor's v_dot and w_dot, whose direct dependence is on the wind alone here."""
    return [
        *vector(real, "v_dot", 3, OUTPUT, "acceleration, world", "m/s2", depends=("wind",)),
        *vector(real, "w_dot", 3, OUTPUT, "angular acceleration, body", "rad/s2", depends=("wind",)),
    ]


def table():
    """The plant's :class:`rotorfmu.fmu_runtime.Table`, made of its twins' variables."""
    variables = []
    for name, bases in _LAYOUT:
        if name is None:
            variables += _accelerations()
            continue
        twin_table = twins.twin(name).table()
        for base in bases.split():
            slot = twin_table.slots[base]
            variables += twin_table.variables[slot if isinstance(slot, slice) else slice(slot, slot + 1)]
    return Table(variables)


class MultirotorPlant:
    """What the build reads of a twin: the table, the description and the experiment."""

    description = (
        "Multirotor plant: the rigid body with RotorPy 3.0.0's aerodynamic wrench and its first-order "
        "motors (clipping, Co-Simulation noise) in one FMU; Co-Simulation and Model Exchange"
    )
    _table = None

    @classmethod
    def table(cls):
        if cls._table is None:
            cls._table = table()
        return cls._table


def twin():
    """The plant's stand-in for a pythonfmu twin (see :func:`rotorfmu.native.build.twin_of`)."""
    MultirotorPlant.default_experiment = twins.twin("Multirotor").default_experiment
    return MultirotorPlant


def lagged_speed(V, i, s):
    """Rotor i's speed a time s into the step: the exact lag to its held, clipped command."""
    w0, tau_m = V("rotor_speeds")[i], V("tau_m")
    target = motor_equations.clipped_command(V("cmd_motor_speeds")[i], V("rotor_speed_min"), V("rotor_speed_max"))
    rate = motor_equations.motor_derivative(w0, target, tau_m)
    return motor_equations.rotor_speed_in_step(motor_equations.FIRST_ORDER_LAG, w0, rate, tau_m, s)


def functions(V):
    """The body's RK4 sub-step and derivative per rotor count, the level attitude, the motors' step and rate."""
    return (
        [multirotor.substep(V, n, lagged_speed, IDENTIFIER) for n in multirotor.ROTOR_COUNTS]
        + [multirotor.state_derivative(V, n) for n in multirotor.ROTOR_COUNTS]
        + [multirotor.finish(), multirotor.level()]
        + motors.functions(V)
    )
