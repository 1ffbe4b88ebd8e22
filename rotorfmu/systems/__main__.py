"""``python -m rotorfmu.systems [--check]``: regenerate (or check) the repository's ``ssp/`` files."""

import sys

from .regenerate import main

sys.exit(main())
