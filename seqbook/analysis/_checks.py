"""Input checks shared by the ``seqbook.analysis`` modules (private).

Thin adapters over the library-wide :mod:`seqbook._checks` (one set of messages): the shapes
that only the analysis helpers use (samples ``(n_samples, n_features)``, class labels of any
comparable kind) are spelled here; the scalar, integer, rng and finiteness checks come from the
shared module.
"""

from __future__ import annotations

import numpy as np

from seqbook._checks import (
    check_finite_array,
    check_generator,
    check_integer,
    check_nonnegative,
)


def as_samples(X, name: str = "X", min_samples: int = 1) -> np.ndarray:
    """``X`` as a finite float64 array of shape ``(n_samples, n_features)``; 1-D is one feature."""
    arr = np.array(X, dtype=float)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[1] < 1:
        raise ValueError(f"{name} must have shape (n_samples, n_features), got shape {np.shape(X)}")
    if arr.shape[0] < min_samples:
        raise ValueError(f"{name} must hold at least {min_samples} samples, got {arr.shape[0]}")
    return check_finite_array(name, arr)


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
    return check_integer(name, value, minimum=minimum)


def nonnegative_float(value, name: str) -> float:
    """``value`` as a finite float >= 0 (``TypeError`` for a non-number)."""
    return check_nonnegative(name, value)


def check_rng(rng) -> np.random.Generator:
    """``rng`` must be a ``numpy.random.Generator`` (explicit randomness, no global state)."""
    return check_generator("rng", rng)
