"""The master's own C code (``sweep.c``, ``fleet.c``): compiled once per machine, loaded once per process.

A :class:`HostLibrary` names its C sources (next to this module) and the functions it
exports. Its shared library is ``<cache>/<name>/<hash of the sources>/rf_<name>.so``,
compiled with ``cc`` (``CC``, split as make splits it) into a temporary file beside it and
moved into place (another process may be compiling the same one); it is loaded, and its
functions bound, on first use under a lock. Without a compiler, or if compiling or
loading fails, every function is None and the callers run their Python paths.
:func:`compile_shared` also builds generated C (:mod:`rotorfmu.batch.compiled`).
"""

import ctypes
import hashlib
import os
import subprocess
import tempfile
import threading
from pathlib import Path

FLAGS = ("-shared", "-fPIC", "-O2", "-ffp-contract=off", "-std=c99")
HERE = Path(__file__).parent


def compile_shared(sources, target, flags=FLAGS, libraries=()):
    """Compile C ``sources`` into the shared library ``target``, atomically replaced.

    The library is built in a temporary file beside ``target`` and moved into place, so a
    process loading ``target`` never sees a partial file (another may be compiling it too).

    Parameters
    ----------
    sources : list of path-like
        The C files, compiled together.
    target : path-like
        The shared library to write (its folder is made).
    flags : sequence of str
        The compiler's flags (default :data:`FLAGS`).
    libraries : sequence of str
        Linker arguments after the sources, e.g. ``("-lm",)``.

    Returns
    -------
    bool
        False without a C compiler (``CC``, :func:`rotorfmu.parsing.c_compiler`) or if it fails.
    """
    from ..parsing import c_compiler

    compiler = c_compiler()
    if compiler is None:
        return False
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, partial = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=".so", dir=target.parent)
    os.close(handle)
    command = [*compiler, *flags, "-o", partial, *map(str, sources), *libraries]
    try:
        if subprocess.run(command, capture_output=True, text=True).returncode != 0:
            return False
        os.replace(partial, target)
    finally:
        if os.path.exists(partial):
            os.unlink(partial)
    return True


class HostLibrary:
    """C sources compiled into one shared library and the functions it exports.

    Parameters
    ----------
    name : str
        The library's name (``rf_<name>.so``, its cache folder).
    sources : list of str
        C files next to this module, compiled together.
    functions : dict
        ``{symbol: (restype, argtypes)}`` of the exported functions.
    """

    def __init__(self, name, sources, functions):
        self.name = name
        self.sources = [HERE / source for source in sources]
        self.signatures = dict(functions)
        self._functions = None  # {symbol: function} once loaded, False if it cannot be
        self._lock = threading.Lock()

    def function(self, symbol):
        """The exported ``symbol`` (a ctypes function), compiled and loaded on first use; None if it cannot be."""
        functions = self._functions
        if functions is None:
            with self._lock:
                if self._functions is None:
                    self._functions = self._load() or False
            functions = self._functions
        return functions[symbol] if functions else None

    def target(self):
        """Where the compiled library lives in the cache (named by the hash of its sources)."""
        from .archive import cache_root

        digest = hashlib.sha256(b"".join(source.read_bytes() for source in self.sources)).hexdigest()[:20]
        return cache_root() / self.name / digest / f"rf_{self.name}.so"

    def compile(self, target):
        """Compile the sources into ``target`` (atomically replaced); False without a compiler or on failure."""
        return compile_shared(self.sources, target)

    def _load(self):
        target = self.target()
        try:
            if not target.is_file() and not self.compile(target):
                return None
            library = ctypes.CDLL(str(target))
            functions = {}
            for symbol, (restype, argtypes) in self.signatures.items():
                function = library[symbol]
                function.restype, function.argtypes = restype, argtypes
                functions[symbol] = function
        except (OSError, AttributeError):
            return None
        return functions
