"""RotorPy 3.0.0's own numpy Dryden gusts, importable where torch is not installed.

``rotorpy.wind.dryden_winds`` imports ``rotorpy.wind.dryden_utils``, which imports torch
at module level for its batched (torch) gust classes only; the numpy classes that
``DrydenGust`` runs (``GustModelBase``, ``DrydenWind``) never touch it. Without torch,
the import is made with a stand-in ``torch`` module that satisfies the module-level
references (default arguments of the torch classes) and raises on any other use, so a
test that reaches torch fails loudly instead of silently using the stand-in.
"""

import importlib
import sys
import types


class _NoTorch(types.ModuleType):
    def tensor(self, *args, **kwargs):
        return None

    def __getattr__(self, name):
        raise RuntimeError(f"torch.{name}: torch is not installed; only RotorPy's numpy gust classes can run")


def rotorpy_dryden_gust():
    """RotorPy's ``rotorpy.wind.dryden_winds.DrydenGust`` class (its numpy implementation)."""
    try:
        import torch  # noqa: F401
    except ImportError:
        pass
    else:
        return importlib.import_module("rotorpy.wind.dryden_winds").DrydenGust
    saved = {
        name: sys.modules.pop(name)
        for name in ("rotorpy.wind.dryden_winds", "rotorpy.wind.dryden_utils")
        if name in sys.modules
    }
    sys.modules["torch"] = _NoTorch("torch")
    try:
        module = importlib.import_module("rotorpy.wind.dryden_winds")
    finally:
        del sys.modules["torch"]
        sys.modules.update({k: v for k, v in saved.items() if k not in sys.modules})
    return module.DrydenGust
