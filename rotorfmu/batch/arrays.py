"""numpy arrays in, numpy or torch out: RotorPy's batched API takes torch tensors, rotorfmu needs neither.

torch is imported only when a caller passed a tensor (:func:`is_tensor` looks at the
type's module, not at torch), so rotorfmu never depends on it.
"""

import sys

import numpy as np

from ..errors import UserError

TENSOR_TYPES = set()  # the tensor types met so far (a type check per call after the first)


def is_tensor(value):
    """True for a torch tensor (without importing torch)."""
    kind = type(value)
    if kind in TENSOR_TYPES:
        return True
    if kind is not np.ndarray and kind.__module__.startswith("torch") and hasattr(value, "detach"):
        TENSOR_TYPES.add(kind)
        return True
    return False


def to_numpy(value, dtype=np.float64):
    """``value`` (tensor, array, sequence or number) as a numpy array of ``dtype`` (a tensor: off its device)."""
    if type(value) is not np.ndarray and is_tensor(value):
        try:
            value = value.numpy(force=True)  # detached, on the CPU, in one call
        except TypeError:  # pragma: no cover - torch before 1.13
            value = value.detach().cpu().numpy()
    return np.asarray(value, dtype=dtype)


class Kind:
    """What the caller speaks: numpy, or torch tensors (on a device). ``wrap`` answers in it."""

    def __init__(self, *samples, device=None):
        self.torch = any(is_tensor(s) for s in samples) or (device is not None and _is_torch_device(device))
        self.device = device
        for s in samples:
            if is_tensor(s):
                self.device = s.device
                break

    def torch_module(self):
        """torch (imported: the caller passed tensors)."""
        return sys.modules.get("torch") or __import__("torch")

    def wrap(self, array):
        """``array`` as the caller's kind: a float64 tensor on the device, else the array itself."""
        if not self.torch:
            return array
        torch = self.torch_module()
        tensor = torch.from_numpy(np.ascontiguousarray(array))
        return tensor if self.device is None or str(self.device) == "cpu" else tensor.to(self.device)

    def wrap_dict(self, values):
        """Every value of ``values`` wrapped."""
        return {k: self.wrap(v) for k, v in values.items()}


def _is_torch_device(device):
    return type(device).__module__.startswith("torch")


def batch_of(value, n, width, what):
    """``value`` as an (n, width) float64 array (a row is repeated for every vehicle; width 1 may be (n,))."""
    array = to_numpy(value)
    if width == 1 and array.ndim == 1 and array.shape[0] == n:
        array = array[:, None]
    if array.ndim == 1 and array.shape[0] == width:
        array = np.broadcast_to(array, (n, width))
    if array.ndim == 0 and width == 1:
        array = np.full((n, 1), float(array))
    if array.shape != (n, width):
        raise UserError(f"{what}: shape {tuple(array.shape)}, expected ({n}, {width}) for {n} vehicles")
    return np.array(array, dtype=np.float64)


def times_of(value, n, what):
    """``value`` (a number or one per vehicle) as an (n,) float64 array."""
    array = to_numpy(value)
    if array.ndim == 0:
        return np.full(n, float(array))
    array = array.reshape(-1)
    if array.shape[0] != n:
        raise UserError(f"{what}: {array.shape[0]} values for {n} vehicles")
    return array.astype(np.float64)
