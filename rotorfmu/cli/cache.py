"""``rotorfmu cache [prune]``: show or prune the extraction cache (``fmu/`` and ``ssp/`` of the cache root).

The cache root is :func:`rotorfmu.paths.cache_root`: ``$ROTORFMU_CACHE``, else
``$XDG_CACHE_HOME/rotorfmu``, else ``~/.cache/rotorfmu`` (an empty variable is unset).

FMUs and ``.ssp`` archives are extracted once into folders named after their content
hash. Nothing removes them by itself: ``rotorfmu cache`` shows what is there,
``rotorfmu cache prune`` removes the entries unused for ``--older-than`` days (30 by
default), or all with ``--all``, and always what killed extractions left behind.
Pruning while a simulation runs may remove files it still reads; an entry is simply
extracted again when next needed.
"""

import time

from ..errors import UserError

DAY = 86400.0


def add_parser(subparsers):
    """Register the ``cache`` sub-command."""
    p = subparsers.add_parser(
        "cache",
        help="show or prune the cache of extracted FMUs and archives",
        description="Show the cache of extracted FMUs and .ssp archives (fmu/ and ssp/ under the cache root: "
        "$ROTORFMU_CACHE, else $XDG_CACHE_HOME/rotorfmu, else ~/.cache/rotorfmu), or prune it.",
    )
    p.add_argument("action", nargs="?", choices=("show", "prune"), default="show", help="show (default) or prune")
    p.add_argument(
        "--older-than",
        metavar="DAYS",
        default="30",
        help="prune: remove the entries not used for DAYS days (default 30)",
    )
    p.add_argument("--all", action="store_true", help="prune: remove every entry")
    p.add_argument("--dry-run", action="store_true", help="prune: only list what would be removed")
    p.set_defaults(run=run)


def _size(n):
    for unit in ("B", "kB", "MB", "GB"):
        if n < 1000:
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1000
    return f"{n:.1f} TB"


def run(args):
    """Print the cache's content, or prune it and print what was removed."""
    from ..cosim import archive

    root = archive.cache_root()
    if args.action == "show":
        entries = list(archive.cache_entries())
        print(f"cache {root}")
        now = time.time()
        for kind in archive.KINDS:
            mine = [e for e in entries if e[0] == kind]
            if not mine:
                continue
            size = sum(e[2] for e in mine)
            unfinished = sum(1 for e in mine if not e[4])
            oldest = max(now - e[3] for e in mine) / DAY
            print(
                f"  {kind:4s} {len(mine):5d} entries  {_size(size):>9s}  least recently used {oldest:.1f} days ago"
                + (f"  ({unfinished} unfinished)" if unfinished else "")
            )
        total = sum(e[2] for e in entries)
        print(f"  total {len(entries)} entries, {_size(total)}")
        return
    from ..parsing import real

    try:
        days = real(args.older_than)
    except ValueError:
        raise UserError(f"--older-than {args.older_than!r}: not a number of days") from None
    if not days >= 0:
        raise UserError(f"--older-than {args.older_than!r}: must be 0 or more days")
    if args.dry_run:
        now = time.time()
        chosen = [
            (folder, size)
            for _, folder, size, used, complete in archive.cache_entries()
            if args.all or not complete and now - used > 3600 or complete and now - used > days * DAY
        ]
    else:
        chosen = archive.prune(older_than=days * DAY, everything=args.all)
    verb = "would remove" if args.dry_run else "removed"
    for folder, size in chosen:
        print(f"{verb} {folder} ({_size(size)})")
    print(f"{verb} {len(chosen)} entries, {_size(sum(size for _, size in chosen))} from {root}")
