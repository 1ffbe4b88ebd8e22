"""pythonfmu 0.7.0's global interpreter state, let go before the process exits.

The wrapper of an FMU built by pythonfmu alone (no status gate) holds that state in a
static ``std::shared_ptr`` destroyed twice at exit: its static destructor frees the
control block, then its fini function ``onLibraryUnload`` calls
``finalizePythonInterpreter``, which releases it again and decrements a count inside
the freed, often reused, block; glibc aborts now and then ("corrupted double-linked
list"). In a Python process that state owns nothing (the wrapper's thread saw a running
interpreter and ended) and every instance holds its own reference, so letting it go
early is safe at any time, and then both exit paths find it empty.
"""

import ctypes
import os

SYMBOL = "finalizePythonInterpreter"


def release(library):
    """Call ``finalizePythonInterpreter`` of the loaded ``library`` (a ctypes CDLL) if it has one.

    Returns True if it had one. An FMU behind the status gate exports none: the gate
    does this itself.
    """
    try:
        function = getattr(library, SYMBOL)
    except AttributeError:
        return False
    function.restype, function.argtypes = None, []
    function()
    return True


def loaded_libraries():
    """The paths of the shared libraries mapped into this process (Linux; elsewhere none)."""
    try:
        with open("/proc/self/maps") as maps:
            lines = maps.read().splitlines()
    except OSError:
        return []
    paths = []
    for line in lines:
        fields = line.split(maxsplit=5)
        if len(fields) == 6 and fields[5].startswith("/"):
            path = fields[5].removesuffix(" (deleted)")  # an FMU extracted to a folder removed since
            if ".so" in os.path.basename(path) and path not in paths:
                paths.append(path)
    return paths


def release_loaded():
    """Let go of the state of every pythonfmu wrapper loaded in this process (for ``atexit``).

    Whichever host loaded it (rotorfmu's master, ``fmpy.simulate_fmu``, a user's script).
    Only libraries already loaded are looked at (``RTLD_NOLOAD``: nothing is loaded).
    """
    released = 0
    for path in loaded_libraries():
        try:
            library = ctypes.CDLL(path, mode=os.RTLD_NOLOAD | os.RTLD_LOCAL)
        except OSError:
            continue
        try:
            released += release(library)
        except Exception:  # pragma: no cover - never let exit fail
            pass
    return released
