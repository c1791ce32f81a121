"""Input checks of the ``seqbook.dynamics`` modules (private).

Thin adapters over the library-wide :mod:`seqbook._checks` (one set of messages): the shapes
that only dynamics uses (a batch of states ``(B, n)``, subnetwork indices) are spelled here, the
scalar and array checks come from the shared module.
"""

from __future__ import annotations

import numpy as np

from seqbook._checks import check_finite_array, check_indices, check_integer, check_positive


def as_states(x, name: str = "x0", n: int | None = None) -> np.ndarray:
    """``x`` as a float64 array of shape ``(B, n)``; a 1-D array is one state. Finite values only."""
    arr = check_finite_array(name, x, dtype=float)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[0] < 1 or arr.shape[1] < 1:
        raise ValueError(f"{name} must have shape (B, n) or (n,), got shape {np.shape(x)}")
    if n is not None and arr.shape[1] != n:
        raise ValueError(f"{name} must have {n} components per state, got shape {arr.shape}")
    return np.array(arr, dtype=float)


def positive_int(value, name: str, minimum: int = 1) -> int:
    """``value`` as an int >= ``minimum`` (``TypeError`` for non-integers)."""
    return check_integer(name, value, minimum=minimum)


def positive_float(value, name: str) -> float:
    """``value`` as a finite float > 0 (``dt``, ``d0``): ``TypeError`` for a non-number."""
    return check_positive(name, value)


def check_finite_step(x: np.ndarray, t: int, what: str = "trajectory") -> None:
    """Raise ``ValueError`` naming the step if ``x`` holds a non-finite value."""
    if not np.all(np.isfinite(x)):
        raise ValueError(
            f"the {what} became non-finite at step {t}: the map diverges from this state "
            "(expected a bounded orbit)"
        )


def as_index(idx, n: int, name: str = "subnet") -> np.ndarray:
    """A non-empty 1-D int array of unique indices in ``[0, n)`` (or a bool mask of shape (n,))."""
    try:
        return check_indices(name, idx, n, allow_empty=False, sort=False)
    except TypeError as exc:
        raise ValueError(str(exc)) from None


def index_or_slice(idx: np.ndarray):
    """A slice when ``idx`` is a contiguous increasing run (faster indexing), else ``idx``."""
    if idx.size and np.all(np.diff(idx) == 1):
        return slice(int(idx[0]), int(idx[-1]) + 1)
    return idx


def _is_closed_loop(obj) -> bool:
    # duck-typed: a seqbook.nn.closed_loop.ClosedLoop has step, n and groups (dynamics does not
    # import the networks)
    return callable(getattr(obj, "step", None)) and hasattr(obj, "n") and hasattr(obj, "groups")


def as_map(obj, jacobian=None, name: str = "step"):
    """``(step, jacobian)`` from a callable, a ``ClosedLoop`` or a model with ``closed_loop_map()``.

    A ``ClosedLoop`` gives its ``step`` and, unless ``jacobian`` is given, its ``jacobian`` (which
    may be ``None``); a model is turned into its closed loop first (``model.closed_loop_map()``).
    """
    if _is_closed_loop(obj):
        return obj.step, (obj.jacobian if jacobian is None else jacobian)
    if hasattr(obj, "closed_loop_map"):
        return as_map(obj.closed_loop_map(), jacobian, name)
    if callable(obj):
        return obj, jacobian
    raise TypeError(
        f"{name} must be a function step(x), a ClosedLoop or a model with closed_loop_map(), "
        f"got {type(obj).__name__}"
    )
