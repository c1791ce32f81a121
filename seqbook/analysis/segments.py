"""Runs of equal labels: per-step primitive labels as ``(start, stop, label)`` segments.

A tutor labels every step with the primitive it performs (``"reach"``, ``"grasp"``, ...);
figures shade each segment and analyses compare network events with segment boundaries. The
segments of a label sequence are its maximal runs of equal labels (a run-length encoding).
"""

from __future__ import annotations

import numpy as np


def label_runs(labels) -> list[tuple[int, int, object]]:
    """Maximal runs of equal labels.

    Parameters
    ----------
    labels : array_like, shape (T,)
        One label per step (integers or strings).

    Returns
    -------
    list of (start, stop, label)
        Half-open step ranges ``[start, stop)`` covering ``0 .. T`` in order; ``label`` is a
        Python scalar (``int``/``str``).

    Examples
    --------
    >>> label_runs(["reach", "reach", "grasp", "lift", "lift", "lift"])
    [(0, 2, 'reach'), (2, 3, 'grasp'), (3, 6, 'lift')]
    """
    lab = np.asarray(labels)
    if lab.ndim != 1 or lab.size == 0:
        raise ValueError(
            f"labels must be a non-empty 1-D sequence, one per step, got shape {lab.shape}"
        )
    change = np.flatnonzero(lab[1:] != lab[:-1]) + 1
    starts = np.concatenate([[0], change])
    stops = np.concatenate([change, [lab.size]])
    return [(int(a), int(b), lab[a].item()) for a, b in zip(starts, stops)]


__all__ = ["label_runs"]
