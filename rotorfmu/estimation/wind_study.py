"""The wind-UKF case study: one seeded trial of the paper's Monte Carlo protocol.

A trial with seed s draws from ``numpy.random.default_rng(s)``, in this order:

- the vehicle: mass x U(0.75, 1.25), each of c_Dx, c_Dy, c_Dz x U(0, 2), k_d and k_z
  x U(0, 10) (RotorPy's ``examples/wind_filter_example.py``);
- the wind: a mean per world axis U(-3, 3) m/s and gust intensities. With
  ``gusts="mil-f-8785c"`` (the default) they are standard deviations
  (sigma_u, sigma_v, sigma_w) U(0.6, 1.0) m/s of :class:`rotorfmu.wind.DrydenGust`;
  with ``gusts="rotorpy"`` they are RotorPy's ``sig`` U(30, 60), the filter gains of
  RotorPy's Tustin-discretised Dryden model (:class:`rotorfmu.wind.dryden_winds.DrydenGust`),
  exactly as RotorPy's ``examples/wind_filter_example.py`` draws and generates them.
- with ``mismatch`` F > 0, from a second generator ``default_rng([s, 16])`` (so the
  draws above do not change): the factors by which the filter's mass, inertia, k_eta
  and k_m are off the truth, each U(1 - F, 1 + F); see :data:`UNMODELLED` for what the
  truth then adds that no filter models.

Then it flies the calibration trajectory in still air (:func:`.calibrate.calibrate`),
and hovers for 10 s in the Dryden wind with the UKF in the loop at 100 Hz, the filter
holding the calibrated drag model. Score: per world axis, the RMSE of the estimated
against the true wind, both at the same communication points t_k = k / 100 s,
k = 0 .. 1000 (the estimate at t_k is corrected with the measurements at t_k; the true
wind at t_k is the one acting from t_k on).
"""

import numpy as np

from .. import parameters as vehicles
from ..errors import SimulationError
from ..models.wind_estimation import TUNING  # the filter's tuning, the same for every trial
from .calibrate import fit_flight, fly_away, fly_calibration, hover_state
from .fit import COEFFICIENTS, THRUST

DRAWN = ("mass", "c_Dx", "c_Dy", "c_Dz", "k_d", "k_z")
FACTOR_RANGES = {
    "mass": (0.75, 1.25),
    "c_Dx": (0.0, 2.0),
    "c_Dy": (0.0, 2.0),
    "c_Dz": (0.0, 2.0),
    "k_d": (0.0, 10.0),
    "k_z": (0.0, 10.0),
}
MEAN_WIND = 3.0
SIGMA_RANGE = (0.6, 1.0)
#: The gust models of the study and the range their intensities are drawn from.
GUSTS = {"mil-f-8785c": SIGMA_RANGE, "rotorpy": (30.0, 60.0)}
#: The filters a trial can score: rotorfmu's WindUKF FMU, RotorPy 3.0.0's own WindUKF, or both on one flight.
FILTERS = ("ours", "rotorpy", "both")
#: The believed parameters a mismatch puts off the truth (inertia: Ixx, Iyy, Izz by one factor).
MISMATCHED = ("mass", "inertia", "k_eta", "k_m")
#: What the truth adds under a mismatch: blade flapping k_flap = 0.5 k_d r (nominal k_d, rotor radius r),
#: motor noise of 0.5 % of the hover speed per step, and IMU bias random walks (per sqrt(s)); translational
#: lift k_h is on in every trial (our filter fits it; RotorPy's does not model it).
UNMODELLED = {
    "k_flap_per_k_d_radius": 0.5,
    "motor_noise_per_hover_speed": 0.005,
    "accel_random_walk": 0.01,
    "gyro_random_walk": 0.001,
}
#: Rotor radii, m, of the vehicles whose parameter sets have none (the Crazyflie 2.x's 45 mm propellers).
ROTOR_RADIUS = {"crazyflie": 0.0225}
#: The settings of RotorPy's WindUKF in RotorPy's examples/wind_filter_example.py.
ROTORPY_UKF = {
    "Q": 0.1 * np.diag(np.concatenate([0.5 * np.ones(3), 0.7 * np.ones(3), 0.3 * np.ones(3)])),
    "P0": np.eye(9),
    "alpha": 1e-3,
    "beta": 2.0,
    "kappa": -1.0,
}
#: Whether our calibration fits k_eta too (see :func:`wind_ukf_trial`): chosen on the tuning seeds (README.md).
FIT_THRUST = True
HOVER_TIME = 10.0
SIM_RATE = 100


class TrialFailed(RuntimeError):
    """A trial that could not be scored (the vehicle diverged, the estimate went bad)."""


def draw(seed, gusts="mil-f-8785c", mismatch=0.0):
    """The trial's random draws.

    Returns
    -------
    dict
        ``"<name>_factor"`` for :data:`DRAWN`, ``"wind_mean"`` (3,), ``"wind_sigma"`` (3,)
        (in the meaning of ``gusts``) and ``"<name>_error"`` for :data:`MISMATCHED`
        (believed / true - 1; zeros without a mismatch).
    """
    gen = np.random.default_rng(seed)
    factors = {f"{name}_factor": float(gen.uniform(*FACTOR_RANGES[name])) for name in DRAWN}
    mean = gen.uniform(-MEAN_WIND, MEAN_WIND, size=3)
    sigma = gen.uniform(*GUSTS[gusts], size=3)
    unit = np.random.default_rng([seed, 16]).uniform(-1.0, 1.0, size=len(MISMATCHED))
    errors = {f"{name}_error": float(mismatch * u) for name, u in zip(MISMATCHED, unit)}
    return {**factors, "wind_mean": mean, "wind_sigma": sigma, **errors}


def believed_params(truth, draws):
    """``truth`` as the filter believes it: mass, inertia, k_eta, k_m times (1 + their drawn errors)."""
    params = dict(truth)
    scale = {name: 1.0 + draws.get(f"{name}_error", 0.0) for name in MISMATCHED}
    params["mass"] = float(truth["mass"]) * scale["mass"]
    for key in ("Ixx", "Iyy", "Izz", "Ixy", "Iyz", "Ixz"):
        if key in truth:
            params[key] = float(truth[key]) * scale["inertia"]
    params["k_eta"] = float(truth["k_eta"]) * scale["k_eta"]
    params["k_m"] = float(truth["k_m"]) * scale["k_m"]
    return params


def with_unmodelled(truth, nominal, rotor_radius=None):
    """``truth`` with blade flapping and motor noise on (:data:`UNMODELLED`).

    ``nominal`` is the vehicle's parameter set; ``rotor_radius`` (m) replaces its
    ``rotor_radius`` (needed when the set has none, see :data:`ROTOR_RADIUS`).
    """
    from ..models.multirotor import MultirotorParams, hover_rotor_speed

    params = dict(truth)
    radius = float(nominal["rotor_radius"] if rotor_radius is None else rotor_radius)
    params["k_flap"] = UNMODELLED["k_flap_per_k_d_radius"] * float(nominal["k_d"]) * radius
    omega = hover_rotor_speed(MultirotorParams.from_quad_params(truth))
    params["motor_noise_std"] = UNMODELLED["motor_noise_per_hover_speed"] * omega
    return params


def walking_imu():
    """RotorPy's default IMU at the study's rate with the bias random walks of :data:`UNMODELLED`."""
    from ..sensors import Imu
    from ..systems.quadrotor import IMU_DEFAULTS

    def params(density, walk):
        return {"initial_bias": np.zeros(3), "noise_density": density * np.ones(3), "random_walk": walk * np.ones(3)}

    return Imu(
        accelerometer_params=params(IMU_DEFAULTS["accel_noise_density"], UNMODELLED["accel_random_walk"]),
        gyroscope_params=params(IMU_DEFAULTS["gyro_noise_density"], UNMODELLED["gyro_random_walk"]),
        sampling_rate=SIM_RATE,
    )


def rotorpy_filter(believed, wind0):
    """RotorPy 3.0.0's own ``WindUKF`` as its wind example sets it up (started at the true mean ``wind0``).

    Raises
    ------
    UserError
        If RotorPy or filterpy (which RotorPy's WindUKF needs) is not installed.
    """
    from ..errors import UserError

    try:
        import filterpy.kalman  # noqa: F401  (RotorPy's wind_ukf swallows this ImportError)
        from rotorpy.estimators.wind_ukf import WindUKF as RotorPyWindUKF
    except ImportError as error:
        raise UserError(f"--filter rotorpy needs RotorPy 3.0.0 and filterpy installed ({error})") from None
    xhat0 = np.concatenate([np.zeros(3), 0.01 * np.ones(3), np.asarray(wind0, float)])
    return RotorPyWindUKF(
        believed,
        Q=ROTORPY_UKF["Q"],
        xhat0=xhat0,
        P0=ROTORPY_UKF["P0"].copy(),
        dt=1 / SIM_RATE,
        alpha=ROTORPY_UKF["alpha"],
        beta=ROTORPY_UKF["beta"],
        kappa=ROTORPY_UKF["kappa"],
    )


def rotorpy_drag_fit(flight, mass):
    """RotorPy's example's calibration on ``flight``: per body axis c_D = m A, A v_b^2 fitted to |a - (0, 0, T/m)|.

    v_b is the true velocity in the body frame, a the accelerometer and T the commanded
    thrust; the least-squares A of the one-parameter parabola is sum(v^2 y) / sum(v^4)
    (what RotorPy's ``curve_fit`` converges to). The parabola lumps rotor drag into c_D,
    which is what lets RotorPy's drag-only filter see the wind.
    """
    from scipy.spatial.transform import Rotation

    rotations = Rotation.from_quat(flight["state"]["q"]).as_matrix()
    v_body = np.einsum("nji,nj->ni", rotations, flight["state"]["v"])
    accel = np.array(flight["imu_measurements"]["accel"], dtype=float)
    accel[:, 2] -= np.ravel(flight["control"]["cmd_thrust"]) / mass
    squared = v_body**2
    gains = np.sum(squared * np.abs(accel), axis=0) / np.sum(squared**2, axis=0)
    return {name: float(mass * a) for name, a in zip(("c_Dx", "c_Dy", "c_Dz"), gains)}


def body_wind(results):
    """The true wind in the body frame, (N, 3), RotorPy's scoring frame."""
    from scipy.spatial.transform import Rotation

    rotations = Rotation.from_quat(results["state"]["q"]).as_matrix()
    return np.einsum("nji,nj->ni", rotations, results["state"]["wind"])


def rotorpy_rmse(filter_state, results):
    """Per body axis, the RMSE of RotorPy's wind estimate (its states 6..8) against the true body wind, m/s."""
    error = np.asarray(filter_state, float)[:, 6:9] - body_wind(results)
    if not np.all(np.isfinite(error)):
        return np.full(3, np.nan)
    return np.sqrt(np.mean(error**2, axis=0))


def randomised(quad_params, draws):
    """A copy of ``quad_params`` with the drawn factors applied."""
    params = dict(quad_params)
    for name in DRAWN:
        params[name] = float(quad_params[name]) * draws[f"{name}_factor"]
    return params


def hover_environment(
    truth,
    believed,
    mean,
    sigma,
    seed,
    tuning=None,
    gusts="mil-f-8785c",
    estimator=None,
    imu=None,
    fmus="pythonfmu",
):
    """The hover's :class:`~rotorfmu.Environment`: ``truth`` in Dryden gusts, a WindUKF believing ``believed``.

    ``gusts="rotorpy"`` generates them with RotorPy's model (numpy's global generator
    seeded with ``seed`` here, as RotorPy's example seeds it: run the environment next);
    ``estimator`` replaces our WindUKF (e.g. RotorPy's own, an object with ``step``);
    ``imu`` the default IMU; ``fmus`` as for the Environment.
    """
    from .. import Environment, Multirotor, SE3Control
    from ..estimators import WindUKF
    from ..trajectories import HoverTraj
    from ..wind import DrydenGust
    from ..wind.dryden_winds import DrydenGust as RotorPyDrydenGust

    if gusts == "rotorpy":
        np.random.seed(seed)  # noqa: NPY002 - RotorPy's DrydenGust draws from NumPy's global RNG
        wind = RotorPyDrydenGust(dt=1 / SIM_RATE, avg_wind=mean, sig_wind=sigma)
    else:
        wind = DrydenGust(dt=1 / SIM_RATE, avg_wind=mean, sig_wind=sigma)
    if estimator is None:
        estimator = WindUKF(believed, **(TUNING if tuning is None else tuning))
    return Environment(
        vehicle=Multirotor(truth, initial_state=hover_state(truth)),
        controller=SE3Control(truth),
        trajectory=HoverTraj(),
        sim_rate=SIM_RATE,
        wind_profile=wind,
        estimator=estimator,
        imu=imu,
        fmus=fmus,
    )


def checked_hover(results):
    """``results`` of a hover, or TrialFailed if it ended early or the vehicle strayed more than 20 m."""
    from ..frontend.exits import ExitStatus

    if results["exit"] is not ExitStatus.TIMEOUT:
        raise TrialFailed(f"hover: vehicle diverged, {results['exit'].name} at t = {results['time'][-1]:.2f} s")
    away = fly_away(results)
    if away:
        raise TrialFailed(f"hover: vehicle diverged, {away}")
    return results


def hover_in_gusts(
    truth,
    believed,
    mean,
    sigma,
    seed,
    tuning=None,
    hover_time=HOVER_TIME,
    gusts="mil-f-8785c",
    estimator=None,
    imu=None,
    fmus="pythonfmu",
):
    """Hover ``truth`` in Dryden gusts with a WindUKF believing ``believed``; the results dict.

    The arguments as for :func:`hover_environment`; ``hover_time`` in s.

    Raises
    ------
    TrialFailed
        If the flight ends before ``hover_time`` (over-speed, NaN, ...) or the vehicle
        strays more than 20 m from the hover point.
    """
    return fly_hover(
        hover_environment(truth, believed, mean, sigma, seed, tuning, gusts, estimator, imu, fmus), hover_time, seed
    )


def fly_hover(env, hover_time, seed):
    """Run the hover ``env`` for ``hover_time`` s with ``seed``; its checked results (or TrialFailed)."""
    try:
        results = env.run(t_final=hover_time, seed=seed)
    except SimulationError as error:
        raise TrialFailed(f"hover: {error}") from None
    return checked_hover(results)


def wind_rmse(results):
    """Per world axis, the RMSE of the estimated wind against the true wind (all points), m/s."""
    error = results["state_estimate"]["filter_state"][:, 3:6] - results["state"]["wind"]
    if not np.all(np.isfinite(error)):
        raise TrialFailed("the wind estimate is not finite")
    return np.sqrt(np.mean(error**2, axis=0))


def wind_ukf_trial(
    seed,
    vehicle="hummingbird",
    tuning=None,
    overrides=None,
    hover_time=HOVER_TIME,
    calibration=None,
    gusts="mil-f-8785c",
    filter="ours",
    mismatch=0.0,
    fit_thrust=FIT_THRUST,
    fmus="pythonfmu",
):
    """One trial of the protocol (see the module docstring); a row of the study's table.

    Parameters
    ----------
    seed : int
        The trial's seed: draws, and (derived from it) the sensor and gust noise.
    vehicle : str
        A :mod:`rotorfmu.vehicles` name.
    tuning : dict, optional
        The filter's tuning (default :data:`TUNING`).
    overrides : dict, optional
        Replace drawn values (``"mass_factor"``, ...), e.g. to provoke a failure.
    hover_time : float
        Length of the scored hover, s.
    calibration : dict, optional
        Keyword arguments of :func:`.calibrate.fly_calibration` (``distance``, ``v_avg``).
    gusts : {"mil-f-8785c", "rotorpy"}
        The gust model and its intensity draw (:data:`GUSTS`).
    filter : {"ours", "rotorpy", "both"}
        Which filter to score; ``"both"`` runs RotorPy's WindUKF over the very flight
        our WindUKF ran in (RotorPy's estimate never feeds back).
    mismatch : float
        F in [0, 1): the filter's mass, inertia, k_eta, k_m off by U(1 - F, 1 + F), and
        with F > 0 the unmodelled effects of :data:`UNMODELLED` on in the truth.
    fit_thrust : bool
        Our calibration also fits k_eta (:func:`.fit.fit_drag` ``thrust``), so our filter's
        thrust-to-mass ratio comes from the calibration flight (default :data:`FIT_THRUST`).
        RotorPy's filter keeps its own calibration either way.
    fmus : {"pythonfmu", "native"}
        The FMUs both flights run on (:class:`~rotorfmu.Environment`'s ``fmus``): the
        native ones draw their noise from another generator, so a trial's numbers differ
        (not its statistics).

    Returns
    -------
    dict
        ``vehicle``, ``gusts``, ``filter``, ``mismatch``, ``fit_thrust``, ``fmus``; the drawn factors and the true
        coefficients (``mass``, ``c_Dx`` ..); the drawn filter errors (``mass_error`` ..);
        the fitted coefficients (``c_Dx_fit`` ..; RotorPy's calibration ``rotorpy_c_Dx_fit`` ..
        when its filter runs); ``wind_mean_x`` .. and ``sigma_u`` ..;
        ``rmse_x``, ``rmse_y``, ``rmse_z`` (m/s: world axes for ours, body axes for
        RotorPy's, each filter's own frame); with ``filter="both"`` ours in ``rmse_*``
        and RotorPy's in ``rotorpy_rmse_*`` (:func:`.report.by_filter` splits them).

    Raises
    ------
    TrialFailed, CalibrationError
        If the vehicle diverges in either flight.
    """
    trial = Trial(seed, vehicle, tuning, overrides, hover_time, calibration, gusts, filter, mismatch, fit_thrust, fmus)
    trial.calibrated(fly_calibration(trial.truth, seed=trial.calibration_seed, **trial.calibration_options()))
    return trial.row(fly_hover(trial.hover_environment(), hover_time, trial.hover_seed))


class Trial:
    """One trial between its stages: drawn (at construction), calibrated, scored (:meth:`row`).

    :func:`wind_ukf_trial` runs the stages one after the other; a batch of trials
    (:mod:`.wind_batch`) flies each stage's flights of many trials as one fleet. The
    arguments are :func:`wind_ukf_trial`'s.
    """

    def __init__(
        self,
        seed,
        vehicle="hummingbird",
        tuning=None,
        overrides=None,
        hover_time=HOVER_TIME,
        calibration=None,
        gusts="mil-f-8785c",
        filter="ours",
        mismatch=0.0,
        fit_thrust=FIT_THRUST,
        fmus="pythonfmu",
    ):
        if gusts not in GUSTS:
            raise ValueError(f"gusts={gusts!r}: expected one of {', '.join(GUSTS)}")
        if filter not in FILTERS:
            raise ValueError(f"filter={filter!r}: expected one of {', '.join(FILTERS)}")
        if not 0.0 <= mismatch < 1.0:
            raise ValueError(f"mismatch={mismatch!r}: expected 0 <= F < 1")
        self.seed, self.vehicle, self.tuning, self.hover_time = seed, vehicle, tuning, hover_time
        self.calibration, self.gusts, self.filter, self.mismatch = calibration, gusts, filter, mismatch
        self.fit_thrust, self.fmus = fit_thrust, fmus
        self.calibration_seed, self.hover_seed = 10 * seed, 10 * seed + 5
        self.draws = {**draw(seed, gusts, mismatch), **(overrides or {})}
        nominal = vehicles.get(vehicle)
        truth = randomised(nominal, self.draws)
        if mismatch > 0:
            truth = with_unmodelled(truth, nominal, ROTOR_RADIUS.get(vehicle))
        self.truth = truth
        self.belief = believed_params(truth, self.draws)
        self.mean = np.asarray(self.draws["wind_mean"], float)
        self.sigma = np.asarray(self.draws["wind_sigma"], float)

    def calibration_options(self):
        """The keyword arguments of :func:`.calibrate.fly_calibration` (and ``calibration_environment``) but seed."""
        return {"sim_rate": SIM_RATE, "fmus": self.fmus, **(self.calibration or {})}

    def calibrated(self, flight):
        """Fit the filters' drag to the calibration ``flight`` (checked results)."""
        self.fitted = fit_flight(self.belief, flight, thrust=self.fit_thrust)
        fitted = COEFFICIENTS + ((THRUST,) if self.fit_thrust else ())
        self.believed = {**self.belief, **{name: self.fitted[name] for name in fitted}}
        self.theirs, self.their_fit = None, {}
        if self.filter != "ours":
            self.their_fit = rotorpy_drag_fit(flight, self.belief["mass"])
            self.theirs = rotorpy_filter({**self.belief, **self.their_fit}, self.mean)

    def hover_environment(self):
        """The hover's Environment (after :meth:`calibrated`); run it to ``hover_time`` with :attr:`hover_seed`."""
        return hover_environment(
            self.truth,
            self.believed,
            self.mean,
            self.sigma,
            self.hover_seed,
            self.tuning,
            self.gusts,
            estimator=self.theirs if self.filter == "rotorpy" else None,
            imu=walking_imu() if self.mismatch > 0 else None,
            fmus=self.fmus,
        )

    def row(self, results):
        """The trial's row from the hover's checked ``results``."""
        from ..estimators import StepEstimator

        truth, draws = self.truth, self.draws
        if self.filter == "rotorpy":
            rmse = rotorpy_rmse(results["state_estimate"]["filter_state"], results)
        else:
            rmse = wind_rmse(results)
        row = {
            "vehicle": self.vehicle,
            "gusts": self.gusts,
            "filter": self.filter,
            "mismatch": float(self.mismatch),
            "fit_thrust": self.fit_thrust,
            "fmus": self.fmus,
        }
        row.update({f"{name}_factor": draws[f"{name}_factor"] for name in DRAWN})
        row.update({name: truth[name] for name in DRAWN})
        row.update({f"{name}_error": draws[f"{name}_error"] for name in MISMATCHED})
        unmodelled = self.mismatch > 0
        row.update(
            {
                "k_flap": float(truth["k_flap"]),
                "motor_noise_std": float(truth["motor_noise_std"]),
                "accel_random_walk": UNMODELLED["accel_random_walk"] if unmodelled else 0.0,
                "gyro_random_walk": UNMODELLED["gyro_random_walk"] if unmodelled else 0.0,
            }
        )
        row.update({f"{name}_fit": self.fitted[name] for name in COEFFICIENTS})
        row.update({"k_eta": float(truth["k_eta"]), "k_eta_believed": float(self.believed["k_eta"])})
        row.update({f"rotorpy_{name}_fit": value for name, value in self.their_fit.items()})
        row.update({f"wind_mean_{a}": float(m) for a, m in zip("xyz", self.mean)})
        row.update({f"sigma_{a}": float(s) for a, s in zip("uvw", self.sigma)})
        row.update({f"gust_std_{a}": float(s) for a, s in zip("xyz", np.std(results["state"]["wind"], axis=0))})
        row.update({f"rmse_{a}": float(r) for a, r in zip("xyz", rmse)})
        if self.filter == "both":
            replayed = StepEstimator(self.theirs).replay(results)["filter_state"]
            row.update({f"rotorpy_rmse_{a}": float(r) for a, r in zip("xyz", rotorpy_rmse(replayed, results))})
        return row
