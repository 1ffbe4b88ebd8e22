"""``python -m rotorfmu.systems``: regenerate the repository's ``ssp/`` files."""

from .repository import main

main()
