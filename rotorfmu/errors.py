"""rotorfmu's exceptions, after python-control's habit: each subclasses the built-in it refines.

A bad argument is a :class:`UserError`, a ``ValueError``; a run that failed is a
:class:`SimulationError`, a ``RuntimeError``; an FMU that could not be built is a
:class:`BuildError`, a ``RuntimeError`` too, and a missing C compiler a
:class:`ToolchainError` (the machine's, not the user's, fault). Every one derives from
:class:`Error`, whose :attr:`~Error.exit_code` and :attr:`~Error.label` are what the
command line prints and returns (``rotorfmu: <label>: <message>``, no traceback): the CLI
reads them and knows no class. Numerical libraries (``rotorfmu.linear``) raise plain
built-in subclasses of their own (``TrimError`` is a ``ValueError``); a command that
uses them turns those into a :class:`UserError` when the user's request was the cause.
"""


class Error(Exception):
    """The base of rotorfmu's exceptions.

    Attributes
    ----------
    exit_code : int
        The command line's exit status for this error.
    label : str
        The word after ``rotorfmu:`` in the one-line message.
    """

    exit_code = 1
    label = "error"


class UserError(Error, ValueError):
    """A mistake in what the user asked for: bad file, bad name, bad value.

    The command line prints ``rotorfmu: error: <message>`` and exits with code 2,
    without a traceback. The message names the culprit and the bound it broke.
    """

    exit_code = 2


class SimulationError(Error, RuntimeError):
    """A run that started but stopped early because a component failed.

    The command line writes the partial results, prints ``rotorfmu: simulation stopped:
    <message>`` and exits with code 1.

    Parameters
    ----------
    message : str
        What failed: the component, the time and the FMU's own log line.
    results : object, optional
        The results recorded up to the last good communication point.
    """

    exit_code = 1
    label = "simulation stopped"

    def __init__(self, message, results=None):
        super().__init__(message)
        self.results = results


class BuildError(Error, RuntimeError):
    """An FMU that could not be built, or that failed validation (exit code 1)."""

    exit_code = 1
    label = "build failed"


class ToolchainError(BuildError):
    """A tool the build needs is missing from this machine (a C compiler): exit code 3."""

    exit_code = 3


class UnknownNameError(UserError, BuildError):
    """An FMU or model name that does not exist: the user's mistake (exit code 2), and a BuildError."""

    exit_code = 2
    label = "error"


__all__ = ["BuildError", "Error", "SimulationError", "ToolchainError", "UnknownNameError", "UserError"]
