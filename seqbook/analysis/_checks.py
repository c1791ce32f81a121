"""Input checks shared by the ``seqbook.analysis`` modules (private)."""

from __future__ import annotations

import numpy as np


def as_samples(X, name: str = "X", min_samples: int = 1) -> np.ndarray:
    """``X`` as a finite float64 array of shape ``(n_samples, n_features)``; 1-D is one feature."""
    arr = np.array(X, dtype=float)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[1] < 1:
        raise ValueError(f"{name} must have shape (n_samples, n_features), got shape {np.shape(X)}")
    if arr.shape[0] < min_samples:
        raise ValueError(f"{name} must hold at least {min_samples} samples, got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.count_nonzero(~np.isfinite(arr)))
        raise ValueError(f"{name} must be finite, got {bad} non-finite value(s)")
    return arr


def as_labels(labels, n: int, name: str = "labels") -> tuple[np.ndarray, np.ndarray]:
    """Class labels of any comparable kind as ``(classes, codes)``: ``codes[i]`` indexes ``classes``."""
    lab = np.asarray(labels)
    if lab.ndim != 1 or lab.shape[0] != n:
        raise ValueError(f"{name} must have shape ({n},), one per sample, got shape {lab.shape}")
    if lab.dtype.kind == "f" and not np.all(np.isfinite(lab)):
        raise ValueError(f"{name} must not contain NaN or inf")
    classes, codes = np.unique(lab, return_inverse=True)
    return classes, codes.ravel()


def positive_int(value, name: str, minimum: int = 1) -> int:
    """``value`` as an int >= ``minimum`` (``TypeError`` for non-integers)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return int(value)


def nonnegative_float(value, name: str) -> float:
    """``value`` as a finite float >= 0."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number, got {type(value).__name__}") from None
    if not np.isfinite(v) or v < 0:
        raise ValueError(f"{name} must be a finite number >= 0, got {value}")
    return v


def check_rng(rng) -> np.random.Generator:
    """``rng`` must be a ``numpy.random.Generator`` (explicit randomness, no global state)."""
    if not isinstance(rng, np.random.Generator):
        raise TypeError(
            "rng must be a numpy.random.Generator (e.g. np.random.default_rng(0)), "
            f"got {type(rng).__name__}"
        )
    return rng
