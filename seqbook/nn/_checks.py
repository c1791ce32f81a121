"""Argument validation shared by the models (messages name the argument, expected and received)."""

from __future__ import annotations

import numpy as np

DTYPES = (np.float32, np.float64)


def check_dtype(dtype) -> np.dtype:
    """float32 or float64, else ``ValueError``."""
    try:
        dt = np.dtype(dtype)
    except TypeError:
        raise ValueError(f"dtype must be float32 or float64, got {dtype!r}") from None
    if dt not in (np.dtype(np.float32), np.dtype(np.float64)):
        raise ValueError(f"dtype must be float32 or float64, got {dt}")
    return dt


def check_int(name: str, value, minimum: int = 1) -> int:
    """An integer ``>= minimum``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def check_finite_array(name: str, x, ndim: int | None = None, shape=None, dtype=None):
    """Convert to an array; check ndim, shape (``None`` entries are free) and finiteness."""
    try:
        arr = np.asarray(x, dtype=dtype)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a numeric array, got {type(x).__name__}: {exc}") from None
    if arr.dtype.kind not in "biuf":
        raise ValueError(f"{name} must be a numeric array, got dtype {arr.dtype}")
    if ndim is not None and arr.ndim != ndim:
        expect = "x".join("?" if s is None else str(s) for s in shape) if shape else f"{ndim}-D"
        raise ValueError(f"{name} must have {ndim} dimensions ({expect}), got shape {arr.shape}")
    if shape is not None:
        for s, got in zip(shape, arr.shape):
            if s is not None and s != got:
                expect = "(" + ", ".join("?" if e is None else str(e) for e in shape) + ")"
                raise ValueError(f"{name} must have shape {expect}, got {arr.shape}")
    if arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise ValueError(
            f"{name} must be finite, got {arr[tuple(bad)]} at index {tuple(int(i) for i in bad)}"
        )
    return arr


def check_tau(tau, n: int, name: str = "tau", dtype=np.float64) -> np.ndarray:
    """Per-unit time constants: a scalar or shape (n,), every entry finite and >= 1."""
    t = np.asarray(tau, dtype=np.float64)
    if t.ndim == 0:
        t = np.full(n, float(t))
    if t.shape != (n,):
        raise ValueError(f"{name} must be a scalar or have shape ({n},), got shape {t.shape}")
    if not np.all(np.isfinite(t)) or np.any(t < 1.0):
        bad = t[~np.isfinite(t) | (t < 1.0)][0]
        raise ValueError(f"{name} must be >= 1 (Euler step Δt = 1), got {bad}")
    return t.astype(dtype)


def check_mask01(name: str, mask, shape) -> np.ndarray:
    """A 0/1 (or bool) mask of exactly ``shape``."""
    m = np.asarray(mask)
    if m.shape != tuple(shape):
        raise ValueError(f"{name} must have shape {tuple(shape)}, got {m.shape}")
    if m.dtype.kind == "f" and not np.all(np.isfinite(m)):
        raise ValueError(f"{name} must be finite (0/1), got non-finite entries")
    if not np.all((m == 0) | (m == 1)):
        raise ValueError(f"{name} must contain only 0 and 1, got values {np.unique(m)[:5]}")
    return m.astype(np.float64)


def check_units(name: str, units, n: int) -> np.ndarray:
    """Unit indices: ``None`` (none), a bool mask of length n, or integer indices in [0, n)."""
    if units is None:
        return np.zeros(0, dtype=int)
    u = np.asarray(units)
    if u.size == 0:
        return np.zeros(0, dtype=int)
    if u.dtype == bool:
        if u.shape != (n,):
            raise ValueError(f"{name} as a bool mask must have shape ({n},), got {u.shape}")
        return np.flatnonzero(u)
    if u.dtype.kind not in "iu" or u.ndim != 1:
        raise ValueError(f"{name} must be a bool mask of shape ({n},) or 1-D integer indices")
    if u.size and (u.min() < 0 or u.max() >= n or np.unique(u).size != u.size):
        raise ValueError(f"{name} must be distinct indices in [0, {n}), got {u.tolist()}")
    return np.sort(u.astype(int))


def check_mix(mix, n_in: int, n_out: int, dtype) -> np.ndarray | None:
    """Closed-loop mix ratio β (scalar or per input dim, in [0, 1]); ``None`` when all zero."""
    b = np.asarray(mix, dtype=np.float64)
    if b.ndim == 0:
        b = np.full(n_in, float(b))
    if b.shape != (n_in,):
        raise ValueError(f"mix must be a scalar or have shape ({n_in},), got shape {b.shape}")
    if not np.all(np.isfinite(b)) or np.any(b < 0) or np.any(b > 1):
        raise ValueError(f"mix must lie in [0, 1], got {b.tolist()}")
    if not np.any(b):
        return None
    if n_in != n_out:
        raise ValueError(
            f"mix > 0 feeds the prediction back as input, which needs n_in == n_out; "
            f"got n_in={n_in}, n_out={n_out}"
        )
    return b.astype(dtype)
