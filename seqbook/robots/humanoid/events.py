"""The world's events and helpers that count them over time to judge a task.

Examples
--------
>>> import numpy as np
>>> from seqbook.robots.humanoid import count_alternations, count_cycles, count_onsets
>>> int(count_onsets([0, 1, 1, 0, 1]))
2
>>> int(count_cycles([0.0, 0.5, 0.0, 0.5, 0.0], low=0.1, high=0.4))
2
>>> int(count_alternations([1, 0, 1, 0], [0, 1, 0, 1]))
4
"""

from __future__ import annotations

import numpy as np

__all__ = ["EVENTS", "count_alternations", "count_cycles", "count_onsets"]

#: Event names of ``HumanoidWorld.step``: contacts now (touch_left, touch_right, clap) and the
#: onsets during a step (grasp, release, land, cross).
EVENTS = ("touch_left", "touch_right", "clap", "grasp", "release", "land", "cross")


def count_onsets(flags, axis: int = 0) -> np.ndarray:
    """Number of False→True transitions of a boolean series along ``axis`` (a True at the
    first step counts as an onset)."""
    f = np.asarray(flags, dtype=bool)
    f = np.moveaxis(f, axis, 0)
    prev = np.concatenate([np.zeros_like(f[:1]), f[:-1]], axis=0)
    return (f & ~prev).sum(axis=0)


def count_cycles(x, low: float, high: float, axis: int = 0) -> np.ndarray:
    """Count up-down cycles of a signal with hysteresis.

    A cycle is a rise above ``high`` followed by a fall below ``low`` (a Schmitt trigger; the
    signal starts in the low state).

    Parameters
    ----------
    x : array_like, shape (T, ...)
        Signal along ``axis`` (e.g. the object height over time).
    low, high : float
        Thresholds, ``low < high``.

    Returns
    -------
    ndarray of int, shape (...)
    """
    if not low < high:
        raise ValueError(f"count_cycles needs low < high, got low={low}, high={high}")
    x = np.moveaxis(np.asarray(x, dtype=float), axis, 0)
    up = np.zeros(x.shape[1:], dtype=bool)
    n = np.zeros(x.shape[1:], dtype=int)
    for xt in x:
        rise = ~up & (xt > high)
        fall = up & (xt < low)
        n += fall
        up = (up | rise) & ~fall
    return n


def count_alternations(onset_left, onset_right, axis: int = 0) -> np.ndarray:
    """Length of the alternating touch sequence L, R, L, ... (or R, L, ...).

    Counts touch onsets whose hand differs from the previous onset's hand (the first onset
    counts too); two onsets of the same hand in a row add nothing for the second one.

    Parameters
    ----------
    onset_left, onset_right : array_like of bool, shape (T, ...)
        Touch onsets of each hand over time (e.g. ``HumanoidWorld.step`` events).

    Returns
    -------
    ndarray of int, shape (...)
    """
    L = np.moveaxis(np.asarray(onset_left, dtype=bool), axis, 0)
    R = np.moveaxis(np.asarray(onset_right, dtype=bool), axis, 0)
    last = np.zeros(L.shape[1:], dtype=int)  # 0 none, 1 left, 2 right
    n = np.zeros(L.shape[1:], dtype=int)
    for lt, rt in zip(L, R, strict=True):
        for hand, on in ((1, lt), (2, rt)):
            new = on & (last != hand)
            n += new
            last = np.where(on, hand, last)
    return n
