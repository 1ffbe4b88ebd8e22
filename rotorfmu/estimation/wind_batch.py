"""Many wind-UKF trials as one batch: each stage's flights of all the trials flown as one fleet.

:class:`WindUkfTrial` is the study's trial function (``trial(seed) -> row``, picklable).
On the native FMUs its :attr:`~WindUkfTrial.batch` flies a worker's share of trials
together (:func:`wind_ukf_trials`): the calibration flights as one fleet
(:func:`rotorfmu.studies.fleet_runs.run_environments`, one C call per step for all), the
fits, then the hovers as another fleet, each vehicle with its own drawn parameters,
believed drag and seeds. A trial's row is then :func:`.wind_study.wind_ukf_trial`'s
(the flights are the one-by-one flights, ``tests/test_montecarlo_batch.py``). A trial the
fleet cannot finish (a vehicle that diverges or an FMU that fails ends its flight
early) is left to run alone, which says why in its own words.
"""

from ..errors import SimulationError
from .calibrate import calibration_environment, checked_calibration
from .wind_study import HOVER_TIME, Trial, checked_hover, wind_ukf_trial


def _batched(options):
    """Whether the trials of ``options`` fly as fleets: native FMUs, our filter in the loop, our gusts."""
    return (
        options.get("fmus", "pythonfmu") == "native"
        and options.get("filter", "ours") != "rotorpy"
        and options.get("gusts", "mil-f-8785c") == "mil-f-8785c"
    )


def wind_ukf_trials(seeds, **options):
    """The rows of ``[wind_ukf_trial(seed, **options) for seed in seeds]``, the flights as fleets.

    Parameters
    ----------
    seeds : list of int
    **options
        :func:`.wind_study.wind_ukf_trial`'s keyword arguments (``fmus="native"`` to batch).

    Returns
    -------
    list of dict or None
        Each trial's row, or None for a trial to run alone (its flight ended early in the
        fleet, a stage raised, or ``options`` do not batch).
    """
    from ..studies.fleet_runs import run_environments

    if not _batched(options):
        return [None] * len(seeds)
    trials = {}
    for position, seed in enumerate(seeds):
        try:
            trials[position] = Trial(seed, **options)
        except Exception:  # noqa: BLE001 - alone, the trial raises it as its reason
            continue

    def fly(environments, t_final, seed_of, finish):
        """Fly ``{position: environment}`` as fleets; ``finish(position, results)``; a trial that fails runs alone."""
        flights = run_environments(list(environments.values()), t_final, [seed_of(trials[p]) for p in environments])
        for position, results in zip(list(environments), flights):
            try:
                if results is None:
                    raise SimulationError("the flight ended early in the fleet")
                finish(position, results)
            except Exception:  # noqa: BLE001 - alone, the trial says why
                del trials[position]

    calibrations = {
        p: calibration_environment(trial.truth, **trial.calibration_options()) for p, trial in trials.items()
    }
    lengths = {t_final for _, t_final in calibrations.values()}  # one trajectory for all: one length
    if calibrations:
        fly(
            {p: env for p, (env, _) in calibrations.items()},
            lengths.pop(),
            lambda trial: trial.calibration_seed,
            lambda p, results: trials[p].calibrated(checked_calibration(results)),
        )
    rows = {}
    if trials:
        fly(
            {p: trial.hover_environment() for p, trial in trials.items()},
            options.get("hover_time", HOVER_TIME),
            lambda trial: trial.hover_seed,
            lambda p, results: rows.__setitem__(p, trials[p].row(checked_hover(results))),
        )
    return [rows.get(position) for position in range(len(seeds))]


class WindUkfTrial:
    """The wind-UKF study's trial: ``trial(seed)`` is :func:`.wind_study.wind_ukf_trial` with ``options``.

    With ``fmus="native"``, our filter and our gusts it has :attr:`batch`, which the study
    engine gives a worker's share of trials to (:func:`rotorfmu.studies.run_share`).

    Parameters
    ----------
    **options
        :func:`.wind_study.wind_ukf_trial`'s keyword arguments.
    """

    def __init__(self, **options):
        self.options = options

    def __call__(self, seed):
        return wind_ukf_trial(seed, **self.options)

    @property
    def batch(self):
        """``batch(seeds) -> [row or None]`` (:func:`wind_ukf_trials`); absent where the options do not batch."""
        if not _batched(self.options):
            raise AttributeError("batch: these trials do not fly as fleets")
        return self._batch

    def _batch(self, seeds):
        return wind_ukf_trials(seeds, **self.options)
