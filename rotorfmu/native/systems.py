"""``ssp/quadrotor_native.ssd``: the default system with every component a native FMU.

The file is ``ssp/quadrotor.ssd`` with each ``source="../fmus/build/<id>.fmu"`` of a
model that has a native twin pointing at ``../fmus/build/native/<id>.fmu`` instead:
same connections, parameter bindings and experiment. Regenerate it with
``python -m rotorfmu.native.systems`` after ``quadrotor.ssd`` changes (a test checks
that the two agree).
"""

import re
import sys
from pathlib import Path

from .build import MODELS

SSP = Path(__file__).resolve().parents[2] / "ssp"
_SOURCE = re.compile(r'source="\.\./fmus/build/([A-Za-z0-9_]+)\.fmu"')


def native_text(text):
    """The text of an ``.ssd`` with the components that have a native twin switched to it."""

    def switch(match):
        name = match.group(1)
        return f'source="../fmus/build/native/{name}.fmu"' if name in MODELS else match.group(0)

    return _SOURCE.sub(switch, text)


def write(source=SSP / "quadrotor.ssd", target=SSP / "quadrotor_native.ssd"):
    """Write the native variant of ``source`` to ``target``; returns ``target``."""
    text = native_text(Path(source).read_text(encoding="utf-8"))
    Path(target).write_text(text, encoding="utf-8")
    return Path(target)


if __name__ == "__main__":
    print(write(*sys.argv[1:3]))
