"""Checks of joint vectors against the limits, and the scaling of joints to [0, 1].

Examples
--------
>>> import numpy as np
>>> from seqbook.robots.humanoid import HOME, JOINT_LIMITS, check_arm_joints, scale_joints
>>> check_arm_joints(HOME).shape
(8,)
>>> scale_joints(JOINT_LIMITS[:, 0]).tolist() == [0.0] * 10
True
>>> check_arm_joints(np.zeros(7))
Traceback (most recent call last):
    ...
ValueError: q must have shape (..., 8), got shape (7,)
"""

from __future__ import annotations

import numpy as np

from seqbook.robots.humanoid.body import ARM_JOINT_NAMES, ARM_LIMITS, JOINT_LIMITS, JOINT_NAMES

__all__ = ["check_arm_joints", "check_joints", "scale_joints", "unscale_joints"]


def _as_float(x, name: str, last: int | None = None) -> np.ndarray:
    """Float array with finite entries and (optionally) last dimension ``last``."""
    try:
        x = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a numeric array, got {type(x).__name__}") from None
    if last is not None and (x.ndim == 0 or x.shape[-1] != last):
        raise ValueError(f"{name} must have shape (..., {last}), got shape {x.shape}")
    return x


def _check_in_limits(x, limits: np.ndarray, names, *, name: str, tol: float) -> np.ndarray:
    """Check shape (..., n), finiteness and limits; errors name the joint and its limit."""
    n = len(names)
    x = _as_float(x, name, n)
    bad = ~np.isfinite(x)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValueError(
            f"{name}: joint {names[idx[-1]]!r} is {x[idx]} (NaN or inf) at index {idx}; "
            f"expected a finite angle in [{limits[idx[-1], 0]}, {limits[idx[-1], 1]}] rad"
        )
    out = (x < limits[:, 0] - tol) | (x > limits[:, 1] + tol)
    if out.any():
        idx = tuple(int(i) for i in np.argwhere(out)[0])
        j = idx[-1]
        raise ValueError(
            f"{name}: joint {names[j]!r} = {x[idx]:.6g} rad at index {idx} is outside its "
            f"limit [{limits[j, 0]}, {limits[j, 1]}] rad"
        )
    return x


def check_arm_joints(q, name: str = "q", tol: float = 1e-9) -> np.ndarray:
    """Check arm joint vectors: shape (..., 8), finite, inside ``ARM_LIMITS``.

    Parameters
    ----------
    q : array_like, shape (..., 8)
        Arm joint angles [rad] in the order of ``ARM_JOINT_NAMES``.
    name : str
        Argument name for the error message.
    tol : float
        Tolerance [rad] for round-off beyond a limit.

    Returns
    -------
    ndarray, shape (..., 8)

    Raises
    ------
    ValueError
        Wrong length, NaN/inf, or outside a limit; the message names the joint and its limit.
    """
    return _check_in_limits(q, ARM_LIMITS, ARM_JOINT_NAMES, name=name, tol=tol)


def check_joints(q, name: str = "q", tol: float = 1e-9) -> np.ndarray:
    """Like ``check_arm_joints`` for head and arm joints, shape (..., 10), ``JOINT_LIMITS``."""
    return _check_in_limits(q, JOINT_LIMITS, JOINT_NAMES, name=name, tol=tol)


# ---------------------------------------------------------------------------------------------
# scaling for sigmoid units
# ---------------------------------------------------------------------------------------------
def scale_joints(q) -> np.ndarray:
    """Map joint angles to [0, 1]: ``s = (q − lo) / (hi − lo)`` with ``JOINT_LIMITS``.

    Parameters
    ----------
    q : array_like, shape (..., 10)
        Head and arm angles [rad] (order ``JOINT_NAMES``).

    Returns
    -------
    ndarray, shape (..., 10)
        Values in [0, 1] for angles inside the limits (the lower limit maps to 0).
    """
    q = _as_float(q, "q", len(JOINT_NAMES))
    lo, hi = JOINT_LIMITS[:, 0], JOINT_LIMITS[:, 1]
    return (q - lo) / (hi - lo)


def unscale_joints(s) -> np.ndarray:
    """Inverse of ``scale_joints``: ``q = lo + s (hi − lo)``, shape (..., 10) → (..., 10)."""
    s = _as_float(s, "s", len(JOINT_NAMES))
    lo, hi = JOINT_LIMITS[:, 0], JOINT_LIMITS[:, 1]
    return lo + s * (hi - lo)
