"""Input checks shared by the ``seqbook.dynamics`` modules (private)."""

from __future__ import annotations

import numpy as np


def as_states(x, name: str = "x0", n: int | None = None) -> np.ndarray:
    """``x`` as a float64 array of shape ``(B, n)``; a 1-D array is one state. Finite values only."""
    arr = np.array(x, dtype=float)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[0] < 1 or arr.shape[1] < 1:
        raise ValueError(f"{name} must have shape (B, n) or (n,), got shape {np.shape(x)}")
    if n is not None and arr.shape[1] != n:
        raise ValueError(f"{name} must have {n} components per state, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.count_nonzero(~np.isfinite(arr)))
        raise ValueError(f"{name} must be finite, got {bad} non-finite value(s)")
    return arr


def positive_int(value, name: str, minimum: int = 1) -> int:
    """``value`` as an int >= ``minimum`` (``TypeError`` for non-integers)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return int(value)


def check_finite_step(x: np.ndarray, t: int, what: str = "trajectory") -> None:
    """Raise ``ValueError`` naming the step if ``x`` holds a non-finite value."""
    if not np.all(np.isfinite(x)):
        raise ValueError(
            f"the {what} became non-finite at step {t}: the map diverges from this state "
            "(expected a bounded orbit)"
        )


def as_index(idx, n: int, name: str = "subnet") -> np.ndarray:
    """A non-empty 1-D int array of unique indices in ``[0, n)``."""
    arr = np.asarray(idx)
    if arr.dtype == bool:
        if arr.shape != (n,):
            raise ValueError(f"{name} as a boolean mask must have shape ({n},), got {arr.shape}")
        arr = np.flatnonzero(arr)
    arr = np.asarray(arr, dtype=int).ravel()
    if arr.size == 0 or arr.min() < 0 or arr.max() >= n:
        raise ValueError(
            f"{name} indices must be non-empty and lie in [0, {n}), got {np.asarray(idx).tolist()}"
        )
    if np.unique(arr).size != arr.size:
        raise ValueError(f"{name} indices must be unique, got {arr.tolist()}")
    return arr


def index_or_slice(idx: np.ndarray):
    """A slice when ``idx`` is a contiguous increasing run (faster indexing), else ``idx``."""
    if idx.size and np.all(np.diff(idx) == 1):
        return slice(int(idx[0]), int(idx[-1]) + 1)
    return idx
