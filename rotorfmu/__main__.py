"""``python -m rotorfmu``: the command line (:func:`rotorfmu.cli.main`)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
