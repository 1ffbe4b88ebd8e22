"""``Multirotor``: RotorPy's vehicle, described for the Multirotor, Motors and
ControlAbstraction FMUs.

``Multirotor(quad_params, initial_state=..., control_abstraction=..., aero=...,
enable_ground=..., integrator_kwargs=...)`` takes RotorPy 3.0.0's arguments.
``integrator_kwargs`` is accepted and ignored: the body is integrated by fixed-step RK4
(sub-steps from the motor time constant and the loop gains,
:func:`rotorfmu.models.integrators.rk4_substeps`)
with the exact first-order motor response (4.7e-8 m from
RotorPy at rtol 1e-10 on the benchmark circle), so there is no tolerance to set.
``enable_ground=True`` switches on RotorPy's ground contact in the Multirotor FMU, with
``quad_params['ground_friction_beta']`` (default 0.3) clamped to [0.1, 0.5] as RotorPy does.
"""

import copy

import numpy as np

from ..errors import UserError
from ..models.checks import MAX_ROTORS
from ..models.control_abstractions import MODES
from ..models.integrators import rk4_substeps
from ..parameters import fmu_parameters, validate
from .arguments import choice, flag, indexed, vector

ROTORPY_HOVER_SPEED = 1788.53  # RotorPy's default initial rotor speed, whatever the vehicle
RIGID_BODY = fmu_parameters.RIGID_BODY
MULTIROTOR_REALS = fmu_parameters.DRAG + fmu_parameters.MOTOR_RANGE
# RotorPy's defaults for keys a quad_params dict may omit
OPTIONAL = {
    "c_Dx": 0.0,
    "c_Dy": 0.0,
    "c_Dz": 0.0,
    "k_d": 0.0,
    "k_z": 0.0,
    "k_h": 0.0,
    "k_flap": 0.0,
    "motor_noise_std": 0.0,
    "k_w": 1.0,
    "k_v": 10.0,
    "kp_att": 3000.0,
    "kd_att": 360.0,
    "Ixy": 0.0,
    "Ixz": 0.0,
    "Iyz": 0.0,
}
STATE_KEYS = {"x": 3, "v": 3, "q": 4, "w": 3}


def default_initial_state(num_rotors=4):
    """RotorPy's default initial state (rotor speeds 1788.53 rad/s; four rotors unless told otherwise)."""
    return {
        "x": np.array([0, 0, 0]),
        "v": np.zeros(
            3,
        ),
        "q": np.array([0, 0, 0, 1]),
        "w": np.zeros(
            3,
        ),
        "wind": np.array([0, 0, 0]),
        "rotor_speeds": np.array([ROTORPY_HOVER_SPEED] * num_rotors),
    }


def rotor_positions(quad_params):
    """The rotor positions of ``quad_params`` as a list of 3-tuples (dict or sequence form)."""
    positions = quad_params["rotor_pos"]
    rows = list(positions.values()) if isinstance(positions, dict) else list(positions)
    return [vector(r, 3, f"quad_params['rotor_pos'][{i}]") for i, r in enumerate(rows)]


def checked_params(quad_params, owner):
    """A deep copy of ``quad_params`` with RotorPy's defaults filled in, validated."""
    if not isinstance(quad_params, dict):
        raise UserError(
            f"{owner}: quad_params must be a dict of RotorPy vehicle parameters, got {type(quad_params).__name__}"
        )
    missing = [
        k
        for k in (
            "mass",
            "Ixx",
            "Iyy",
            "Izz",
            "num_rotors",
            "rotor_pos",
            "rotor_directions",
            "k_eta",
            "k_m",
            "tau_m",
            "rotor_speed_min",
            "rotor_speed_max",
        )
        if k not in quad_params
    ]
    if missing:
        raise UserError(f"{owner}: quad_params lacks {', '.join(missing)}")
    p = copy.deepcopy(quad_params)
    for key, value in OPTIONAL.items():
        p.setdefault(key, value)
    validate(p)
    n = int(p["num_rotors"])
    if n > MAX_ROTORS:
        raise UserError(f"{owner}: num_rotors = {n} violates num_rotors <= {MAX_ROTORS}")
    if len(rotor_positions(p)) != n or len(p["rotor_directions"]) != n:
        raise UserError(
            f"{owner}: quad_params has {len(rotor_positions(p))} rotor positions and "
            f"{len(p['rotor_directions'])} directions for num_rotors = {n}"
        )
    return p


def body_parameters(p):
    """Mass, inertia, rotor layout, k_eta, k_m and g: the parameters every vehicle-aware FMU shares
    (:func:`rotorfmu.parameters.fmu_parameters.body`)."""
    return fmu_parameters.body(p)


class _Param:
    """A RotorPy attribute of the vehicle that reads and writes ``quad_params[key]``.

    So a script that sets ``vehicle.mass = 0.04`` changes what the FMUs and ``step`` use,
    as it changes RotorPy's dynamics.
    """

    def __init__(self, key):
        self.key = key

    def __set_name__(self, owner, name):
        self.name = name

    def __get__(self, vehicle, owner=None):
        if vehicle is None:
            return self
        return vehicle.quad_params[self.key]

    def __set__(self, vehicle, value):
        vehicle.quad_params[self.key] = value
        vehicle._revision = getattr(vehicle, "_revision", 0) + 1


class Multirotor:
    """A multirotor vehicle: rigid body, motors and (optionally) a low-level control loop.

    Parameters
    ----------
    quad_params : dict
        RotorPy's vehicle parameters (``rotorfmu.vehicles.crazyflie`` etc.).
    initial_state : dict
        ``x`` (3,), ``v`` (3,), ``q`` (4,) as (qx, qy, qz, qw), ``w`` (3,), ``rotor_speeds``
        (num_rotors,); ``wind`` is accepted and, as in RotorPy, overwritten.
    control_abstraction : str
        What the controller commands: one of ``cmd_motor_speeds``, ``cmd_motor_thrusts``,
        ``cmd_ctbm``, ``cmd_ctbr``, ``cmd_ctatt``, ``cmd_vel``, ``cmd_acc``. Anything but
        motor speeds inserts the ControlAbstraction FMU.
    aero : bool
        Aerodynamic wrench (rotor drag, induced thrust, flapping, parasitic drag).
    enable_ground : bool
        RotorPy's ground contact: a normal force at z <= 1 mm, then level, damped, at rest.
    integrator_kwargs : dict, optional
        Accepted for compatibility and ignored (see the module docstring).

    Attributes
    ----------
    mass, Ixx, Iyy, Izz, Ixy, Ixz, Iyz, c_Dx, c_Dy, c_Dz, rotor_pos, rotor_dir, rotor_speed_min,
    rotor_speed_max, k_eta, k_m, k_d, k_z, k_h, k_flap, tau_m, motor_noise, k_w, k_v, kp_att, kd_att
        RotorPy's parameter attributes: ``quad_params``'s entries (``rotor_dir`` is
        ``rotor_directions``, ``motor_noise`` ``motor_noise_std``); setting one sets the entry.
    num_rotors : int
    inertia, inv_inertia, rotor_drag_matrix, drag_matrix, g, weight, rotor_geometry, f_to_TM, TM_to_f
        RotorPy's derived quantities, from the current parameters (see their docstrings).

    Raises
    ------
    UserError
        For a bad parameter, initial state or control abstraction, naming it.
    """

    component = "vehicle"

    mass = _Param("mass")
    Ixx, Iyy, Izz = _Param("Ixx"), _Param("Iyy"), _Param("Izz")
    Ixy, Ixz, Iyz = _Param("Ixy"), _Param("Ixz"), _Param("Iyz")
    c_Dx, c_Dy, c_Dz = _Param("c_Dx"), _Param("c_Dy"), _Param("c_Dz")
    rotor_pos, rotor_dir = _Param("rotor_pos"), _Param("rotor_directions")
    rotor_speed_min, rotor_speed_max = _Param("rotor_speed_min"), _Param("rotor_speed_max")
    k_eta, k_m, k_d, k_z, k_h, k_flap = (_Param(k) for k in ("k_eta", "k_m", "k_d", "k_z", "k_h", "k_flap"))
    tau_m, motor_noise = _Param("tau_m"), _Param("motor_noise_std")
    k_w, k_v, kp_att, kd_att = (_Param(k) for k in ("k_w", "k_v", "kp_att", "kd_att"))

    def __init__(
        self,
        quad_params,
        initial_state=None,
        control_abstraction="cmd_motor_speeds",
        aero=True,
        enable_ground=False,
        integrator_kwargs=None,
    ):
        self.quad_params = checked_params(quad_params, "Multirotor")
        self.num_rotors = int(self.quad_params["num_rotors"])
        self.control_abstraction = choice(control_abstraction, MODES, "Multirotor control_abstraction")
        self.aero = flag(aero, "Multirotor aero")
        self.enable_ground = flag(enable_ground, "Multirotor enable_ground")
        beta = float(self.quad_params.get("ground_friction_beta", 0.3))
        self.ground_friction_beta = min(0.5, max(0.1, beta))
        self.integrator_kwargs = integrator_kwargs
        self.initial_state = default_initial_state(self.num_rotors) if initial_state is None else initial_state

    # RotorPy's derived quantities
    @property
    def inertia(self):
        """The inertia matrix (3, 3) from Ixx ... Iyz, kg m^2."""
        p = self.quad_params
        return np.array(
            [[p["Ixx"], p["Ixy"], p["Ixz"]], [p["Ixy"], p["Iyy"], p["Iyz"]], [p["Ixz"], p["Iyz"], p["Izz"]]],
            dtype=float,
        )

    @property
    def inv_inertia(self):
        """The inverse of :attr:`inertia`."""
        return np.linalg.inv(self.inertia)

    @property
    def rotor_drag_matrix(self):
        """diag(k_d, k_d, k_z): the rotor drag per rotor speed and airspeed."""
        return np.diag([self.k_d, self.k_d, self.k_z]).astype(float)

    @property
    def drag_matrix(self):
        """diag(c_Dx, c_Dy, c_Dz): the parasitic drag coefficients."""
        return np.diag([self.c_Dx, self.c_Dy, self.c_Dz]).astype(float)

    @property
    def g(self):
        """Gravitational acceleration, m/s^2 (RotorPy's 9.81)."""
        return fmu_parameters.GRAVITY

    @property
    def weight(self):
        """The weight (0, 0, -m g), N, world frame."""
        return np.array([0.0, 0.0, -self.mass * self.g])

    @property
    def rotor_geometry(self):
        """The rotor positions (num_rotors, 3), m, body frame, in ``rotor_pos``'s order."""
        return np.array(rotor_positions(self.quad_params), dtype=float).reshape(-1, 3)

    @property
    def f_to_TM(self):
        """The map (4, n) from rotor thrusts to (collective thrust, body moments x, y, z).

        Rows: ones; the x and y components of r_i x e_z; (k_m / k_eta) d_i.
        """
        r = self.rotor_geometry
        lever = np.cross(r, [0.0, 0.0, 1.0])[:, :2].T
        yaw = self.k_m / self.k_eta * np.asarray(self.rotor_dir, dtype=float)
        return np.vstack((np.ones(len(r)), lever, yaw))

    @property
    def TM_to_f(self):
        """The inverse of :attr:`f_to_TM` (its pseudo-inverse for other than four rotors)."""
        f_to_TM = self.f_to_TM
        return np.linalg.inv(f_to_TM) if f_to_TM.shape == (4, 4) else np.linalg.pinv(f_to_TM)

    def extract_geometry(self):
        """RotorPy's: :attr:`rotor_geometry` (always current here); returns None."""

    @property
    def initial_state(self):
        """The initial state dict (arrays); assigning a new dict checks it (RotorPy scripts do)."""
        return self._initial

    @initial_state.setter
    def initial_state(self, state):
        self._initial = self._initial_state(state)

    def _initial_state(self, state):
        if not isinstance(state, dict):
            raise UserError(f"Multirotor initial_state must be a dict, got {type(state).__name__}")
        out = {}
        for key, n in {**STATE_KEYS, "rotor_speeds": self.num_rotors}.items():
            if key not in state:
                raise UserError(f"Multirotor initial_state lacks {key!r}")
            out[key] = np.array(vector(state[key], n, f"Multirotor initial_state['{key}']"))
        if not np.any(out["q"]):
            raise UserError("Multirotor initial_state['q'] = [0, 0, 0, 0] is not a rotation")
        out["wind"] = np.array(vector(state.get("wind", np.zeros(3)), 3, "Multirotor initial_state['wind']"))
        return out

    @property
    def needs_abstraction(self):
        """True if the controller's command goes through the ControlAbstraction FMU."""
        return self.control_abstraction != "cmd_motor_speeds"

    def vehicle_parameters(self, step=0.01, loop_rate=0.0):
        """The Multirotor FMU's parameters: body, aerodynamics, initial state.

        ``step`` (s) and ``loop_rate`` (1/s) set the RK4 sub-steps (:meth:`substeps`).
        """
        out = fmu_parameters.multirotor(self.quad_params)
        s = self.initial_state
        out.update(
            {
                "aero": self.aero,
                "substeps": self.substeps(step, loop_rate),
                "rotor_coupling": 2,
                "enable_ground": self.enable_ground,
                "ground_friction_beta": self.ground_friction_beta,
                **indexed("x0", s["x"]),
                **indexed("v0", s["v"]),
                **indexed("q0", s["q"]),
                **indexed("w0", s["w"]),
            }
        )
        return out

    def substeps(self, step, loop_rate=0.0):
        """RK4 sub-steps per communication step of ``step`` s (:func:`rk4_substeps`)."""
        return rk4_substeps(float(self.quad_params["tau_m"]), step, loop_rate)

    def loop_rate(self):
        """The fastest gain (1/s) of the vehicle-side loop of the control abstraction."""
        if self.control_abstraction == "cmd_ctbr":
            return float(self.quad_params["k_w"])
        if self.control_abstraction in ("cmd_ctatt", "cmd_vel", "cmd_acc"):
            return float(self.quad_params["kd_att"])
        return 0.0

    def motors_parameters(self):
        """The Motors FMU's parameters: lag, range, noise, initial speeds."""
        speeds = [float(w) for w in self.initial_state["rotor_speeds"]] + [0.0] * (MAX_ROTORS - self.num_rotors)
        return {**fmu_parameters.motors(self.quad_params), **indexed("rotor_speeds0", speeds)}

    def abstraction_parameters(self):
        """The ControlAbstraction FMU's parameters (the vehicle's low-level gains)."""
        return {
            "control_abstraction": MODES.index(self.control_abstraction),
            **fmu_parameters.abstraction(self.quad_params),
        }
