"""The command line as a user runs it: ``python -m rotorfmu ...`` in a subprocess, and its one-line refusals."""

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
PREFIX = "rotorfmu: error: "


def rotorfmu(*args, cwd=None, env=None, preexec_fn=None, timeout=300):
    """The finished ``python -m rotorfmu ARGS`` (stdout and stderr as text).

    ``cwd`` defaults to the repository; ``env`` entries are added to this process's
    environment; ``preexec_fn`` runs in the child before the command (e.g. a resource limit).
    """
    return subprocess.run(
        [sys.executable, "-m", "rotorfmu", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd or REPO,
        timeout=timeout,
        env=dict(os.environ, **(env or {})),
        preexec_fn=preexec_fn,
    )


def one_line(result, code, *fragments):
    """Assert exit ``code`` and a single stderr line, no traceback, holding every fragment; the line."""
    lines = result.stderr.strip().splitlines()
    assert result.returncode == code, result.stderr
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


def refused(result, *fragments):
    """:func:`one_line` with exit 2 and the line starting ``rotorfmu: error: ``."""
    line = one_line(result, 2, *fragments)
    assert line.startswith(PREFIX), line
    return line


def sigint_restored():
    """In a child: SIGINT as Ctrl-C finds it, also when pytest runs as a background job (SIGINT ignored)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start(*args, **options):
    """``python -m rotorfmu ARGS`` started (stdout and stderr piped, SIGINT restored); ``options`` go to
    :class:`subprocess.Popen`."""
    options.setdefault("preexec_fn", sigint_restored)
    return subprocess.Popen(
        [sys.executable, "-m", "rotorfmu", *map(str, args)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, **options
    )
