"""Exceptions that the command line turns into one clear line for the user."""


class UserError(Exception):
    """A mistake in what the user asked for: bad file, bad name, bad value.

    The command line prints ``rotorfmu: error: <message>`` and exits with code 2,
    without a traceback. The message names the culprit and the bound it broke.
    """

    exit_code = 2


class SimulationError(Exception):
    """A run that started but stopped early because a component failed.

    Parameters
    ----------
    message : str
        What failed: the component, the time and the FMU's own log line.
    results : object, optional
        The results recorded up to the last good communication point.
    """

    exit_code = 1

    def __init__(self, message, results=None):
        super().__init__(message)
        self.results = results
