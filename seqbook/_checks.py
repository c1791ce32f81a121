"""Argument validation for the whole library (private; one module, one set of messages).

Every checker takes the argument's *name* first and returns the cleaned value, so a call site
reads ``tau = check_scalar("tau", tau, minimum=1.0)``. A bad argument raises

* ``TypeError`` when the *kind* is wrong (a string where a number goes, a float where an integer
  goes, an int where a bool goes, something other than a ``numpy.random.Generator``), and
* ``ValueError`` when the kind is right but the *value* is not (out of range, NaN, wrong shape,
  not one of the allowed choices),

and the message names the argument, what was expected and what came.

Examples
--------
>>> from seqbook._checks import check_scalar, check_choice, check_finite_array
>>> check_scalar("tau", 2, minimum=1.0)
2.0
>>> check_scalar("eta", -0.1, minimum=0.0, min_inclusive=False)
Traceback (most recent call last):
    ...
ValueError: eta must be a finite number > 0, got -0.1
>>> check_choice("scaling", "minmax", ("minmax", "none"))
'minmax'
>>> check_finite_array("q", [[0.0, 1.0]], shape=(..., 2)).shape
(1, 2)
"""

from __future__ import annotations

import numbers
from collections.abc import Iterable

import numpy as np

__all__ = [
    "DTYPES",
    "check_bool",
    "check_choice",
    "check_dtype",
    "check_finite_array",
    "check_generator",
    "check_in_range",
    "check_indices",
    "check_int",
    "check_integer",
    "check_mask01",
    "check_mix",
    "check_nonnegative",
    "check_positive",
    "check_scalar",
    "check_tau",
    "check_units",
    "check_weights",
]

DTYPES = (np.float32, np.float64)


# ---------------------------------------------------------------------------------------------
# scalars
# ---------------------------------------------------------------------------------------------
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
    """An integer ``>= minimum``; anything else (bool, float, too small) is a ``ValueError``.

    The models' historical checker (one exception type for every failure); new code should
    prefer :func:`check_integer`, which separates the kind (``TypeError``) from the value.
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _bound_text(minimum, maximum, min_inclusive: bool, max_inclusive: bool) -> str:
    """``">= 1"``, ``"> 0"``, ``"in [0, 1)"`` — the range in words for a message."""
    if minimum is not None and maximum is not None:
        lo, hi = "[" if min_inclusive else "(", "]" if max_inclusive else ")"
        return f"in {lo}{minimum:g}, {maximum:g}{hi}"
    if minimum is not None:
        return f"{'>=' if min_inclusive else '>'} {minimum:g}"
    if maximum is not None:
        return f"{'<=' if max_inclusive else '<'} {maximum:g}"
    return ""


def _in_bounds(v, minimum, maximum, *, min_inclusive: bool, max_inclusive: bool) -> bool:
    if minimum is not None and (v < minimum if min_inclusive else v <= minimum):
        return False
    return not (maximum is not None and (v > maximum if max_inclusive else v >= maximum))


def check_integer(
    name: str, value, *, minimum: int | None = None, maximum: int | None = None
) -> int:
    """An integer (Python or numpy, never a bool) in ``[minimum, maximum]``.

    ``TypeError`` for a non-integer (``2.0`` and ``True`` included), ``ValueError`` when out of range.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__} {value!r}")
    if not _in_bounds(value, minimum, maximum, min_inclusive=True, max_inclusive=True):
        rng = _bound_text(minimum, maximum, True, True)
        raise ValueError(f"{name} must be an integer {rng}, got {int(value)}")
    return int(value)


def check_scalar(
    name: str,
    value,
    *,
    minimum: float | None = None,
    maximum: float | None = None,
    min_inclusive: bool = True,
    max_inclusive: bool = True,
) -> float:
    """A finite real number (int or float, never a bool) within the given bounds, as ``float``.

    ``TypeError`` for a non-number, ``ValueError`` for NaN, inf or a value out of range; the
    message states the range, e.g. ``"eta must be a finite number > 0, got -0.1"``.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
            value = value.item()
        else:
            raise TypeError(f"{name} must be a real number, got {type(value).__name__} {value!r}")
    v = float(value)
    rng = _bound_text(minimum, maximum, min_inclusive, max_inclusive)
    inside = _in_bounds(
        v, minimum, maximum, min_inclusive=min_inclusive, max_inclusive=max_inclusive
    )
    if not np.isfinite(v) or not inside:
        raise ValueError(f"{name} must be a finite number{' ' + rng if rng else ''}, got {value!r}")
    return v


def check_positive(name: str, value) -> float:
    """A finite number ``> 0``."""
    return check_scalar(name, value, minimum=0.0, min_inclusive=False)


def check_nonnegative(name: str, value) -> float:
    """A finite number ``>= 0``."""
    return check_scalar(name, value, minimum=0.0)


def check_in_range(name: str, value, low: float, high: float, *, closed: str = "both") -> float:
    """A finite number between ``low`` and ``high``; ``closed`` is "both", "left", "right" or "neither"."""
    check_choice("closed", closed, ("both", "left", "right", "neither"))
    return check_scalar(
        name,
        value,
        minimum=low,
        maximum=high,
        min_inclusive=closed in ("both", "left"),
        max_inclusive=closed in ("both", "right"),
    )


def check_bool(name: str, value) -> bool:
    """A bool (``True``/``False`` or ``numpy.bool_``); ``0``, ``1`` and strings are a ``TypeError``."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {type(value).__name__} {value!r}")
    return bool(value)


def check_choice(name: str, value, choices: Iterable):
    """``value`` if it is one of ``choices``, else ``ValueError`` listing them."""
    choices = tuple(choices)
    try:
        ok = value in choices
    except TypeError:  # unhashable / incomparable
        ok = False
    if not ok:
        raise ValueError(f"{name} must be one of {list(choices)}, got {value!r}")
    return value


def check_generator(name: str, rng) -> np.random.Generator:
    """A ``numpy.random.Generator`` (explicit randomness: no seeds, no global state)."""
    if not isinstance(rng, np.random.Generator):
        raise TypeError(
            f"{name} must be a numpy.random.Generator (e.g. np.random.default_rng(0)), "
            f"got {type(rng).__name__}"
        )
    return rng


# ---------------------------------------------------------------------------------------------
# arrays
# ---------------------------------------------------------------------------------------------
def _shape_text(shape) -> str:
    return (
        "("
        + ", ".join("..." if s is Ellipsis else "?" if s is None else str(s) for s in shape)
        + (",)" if len(shape) == 1 else ")")
    )


def check_finite_array(name: str, x, ndim=None, shape=None, dtype=None) -> np.ndarray:
    """Convert to a numeric array; check ``ndim``, ``shape`` and finiteness.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    x : array_like
    ndim : int or tuple of int, optional
        The required number of dimensions (a tuple: any of them).
    shape : tuple, optional
        Required sizes; ``None`` entries are free, and a leading ``...`` matches any number of
        leading dimensions (``(..., 8)``: the last dimension is 8).
    dtype : optional
        Passed to ``np.asarray``.
    """
    try:
        arr = np.asarray(x, dtype=dtype)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a numeric array, got {type(x).__name__}: {exc}") from None
    if arr.dtype.kind not in "biuf":
        raise ValueError(f"{name} must be a numeric array, got dtype {arr.dtype}")
    if ndim is not None:
        allowed = (ndim,) if isinstance(ndim, (int, np.integer)) else tuple(ndim)
        if arr.ndim not in allowed:
            if len(allowed) == 1 and shape and Ellipsis not in shape:
                expect = "x".join("?" if s is None else str(s) for s in shape)
            else:
                expect = "/".join(f"{d}-D" for d in allowed)
            dims = str(allowed[0]) if len(allowed) == 1 else " or ".join(map(str, allowed))
            raise ValueError(
                f"{name} must have {dims} dimensions ({expect}), got shape {arr.shape}"
            )
    if shape is not None:
        shape = tuple(shape)
        if shape and shape[0] is Ellipsis:
            tail = shape[1:]
            got = arr.shape[arr.ndim - len(tail) :] if len(tail) <= arr.ndim else None
            if got is None or any(s is not None and s != g for s, g in zip(tail, got)):
                raise ValueError(f"{name} must have shape {_shape_text(shape)}, got {arr.shape}")
        else:
            if ndim is None and arr.ndim != len(shape):
                raise ValueError(f"{name} must have shape {_shape_text(shape)}, got {arr.shape}")
            for s, got in zip(shape, arr.shape):
                if s is not None and s != got:
                    raise ValueError(
                        f"{name} must have shape {_shape_text(shape)}, got {arr.shape}"
                    )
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
    """A 0/1 (or bool) mask of exactly ``shape``, as float64."""
    m = np.asarray(mask)
    if m.shape != tuple(shape):
        raise ValueError(f"{name} must have shape {tuple(shape)}, got {m.shape}")
    if m.dtype.kind == "f" and not np.all(np.isfinite(m)):
        raise ValueError(f"{name} must be finite (0/1), got non-finite entries")
    if not np.all((m == 0) | (m == 1)):
        raise ValueError(f"{name} must contain only 0 and 1, got values {np.unique(m)[:5]}")
    return m.astype(np.float64)


def check_weights(name: str, w, shape) -> np.ndarray:
    """Real-valued non-negative weights of exactly ``shape`` (0/1 masks included), as float64.

    NaN, inf and negative entries are a ``ValueError`` naming the first offending index.
    """
    m = np.asarray(w)
    if m.dtype.kind not in "biuf":
        raise ValueError(f"{name} must be a numeric array, got dtype {m.dtype}")
    if m.shape != tuple(shape):
        raise ValueError(f"{name} must have shape {tuple(shape)}, got {m.shape}")
    m = m.astype(np.float64)
    bad = ~np.isfinite(m) | (m < 0)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValueError(
            f"{name} must be finite and >= 0 (a loss weight; 0/1 is a mask), "
            f"got {m[idx]} at index {idx}"
        )
    return m


def check_indices(
    name: str,
    values,
    n: int,
    *,
    allow_empty: bool = True,
    sort: bool = True,
    allow_duplicates: bool = False,
) -> np.ndarray:
    """Indices into ``range(n)`` from integer indices or a bool mask of shape ``(n,)``.

    ``None`` is no index. Returns a 1-D int array (sorted unless ``sort=False``; a mask is always
    in increasing order; duplicates are refused unless ``allow_duplicates``, then removed when
    sorting).
    """
    if values is None:
        arr = np.zeros(0, dtype=int)
    else:
        arr = np.asarray(values)
        if arr.dtype == bool:
            if arr.shape != (n,):
                raise ValueError(f"{name} as a bool mask must have shape ({n},), got {arr.shape}")
            arr = np.flatnonzero(arr)
        elif arr.size == 0:
            arr = np.zeros(0, dtype=int)
        elif arr.dtype.kind not in "iu" or arr.ndim != 1:
            raise TypeError(
                f"{name} must be a bool mask of shape ({n},) or 1-D integer indices, got {values!r}"
            )
    if arr.size == 0 and not allow_empty:
        raise ValueError(f"{name} must name at least one index in [0, {n}), got none")
    if arr.size and (arr.min() < 0 or arr.max() >= n):
        raise ValueError(f"{name} indices must lie in [0, {n}), got {arr.tolist()}")
    if not allow_duplicates and np.unique(arr).size != arr.size:
        raise ValueError(f"{name} indices must be distinct, got {arr.tolist()}")
    arr = arr.astype(int)
    if sort:
        arr = np.unique(arr)
    return arr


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
