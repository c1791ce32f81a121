"""Silhouette and purity: how well a set of vectors, or a set of assignments, follows a labelling.

For point ``i`` in cluster ``C``, let ``a_i`` be its mean distance to the other members of
``C`` and ``b_i`` the smallest mean distance to the members of another cluster. Its silhouette
is ``s_i = (b_i - a_i) / max(a_i, b_i)`` in ``[-1, 1]`` (Rousseeuw 1987, *J. Comput. Appl. Math.*
20:53-65): near 1 the point sits well inside its cluster, near 0 between two, negative in the
wrong one. A point alone in its cluster gets ``s_i = 0`` (Rousseeuw's convention). The score of
a labelling is the mean ``s_i``.

Chapter 05 compares two labellings of the *same* initial-context vectors: by goal and by object
position. The labelling with the higher score is the one the map is organised by (Tani,
Nishimoto & Paine 2008, Fig. 6).

:func:`purity` compares two labellings of the same samples instead: for each class of the
first (a primitive), the share of its samples that fall in its most common class of the
second (the expert whose gate is open most). Chapter 06 scores the experts' division of labour
with it; chapter 07 the task-neuron map by turn.

All points are handled at once: the pairwise distances are computed in blocks of rows, and
a block's summed distances to every cluster come from one product with the one-hot matrix of
the labels.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from seqbook.analysis._checks import as_labels, as_samples

_BLOCK = 1 << 22  # distances held at once (32 MB): rows per block = _BLOCK // n_samples


def _distance_block(X: np.ndarray, rows: slice, sq: np.ndarray) -> np.ndarray:
    """Euclidean distances from ``X[rows]`` to every point, shape (len(rows), n)."""
    d2 = sq[rows, None] + sq[None, :] - 2.0 * (X[rows] @ X.T)
    np.maximum(d2, 0.0, out=d2)  # round-off can make a tiny negative square
    return np.sqrt(d2)


def silhouette_samples(X, labels, *, metric: str = "euclidean") -> np.ndarray:
    """Silhouette ``s_i`` of every point.

    Parameters
    ----------
    X : array_like, shape (n_samples, n_features), or (n_samples, n_samples) if precomputed
        The points (e.g. one initial context or PB vector per sequence), or their distance
        matrix when ``metric="precomputed"`` (symmetric, zero diagonal, non-negative).
    labels : array_like, shape (n_samples,)
        Cluster of each point: integers or strings; at least 2 and at most ``n_samples - 1``
        distinct clusters.
    metric : {"euclidean", "precomputed"}

    Returns
    -------
    ndarray, shape (n_samples,)
        ``s_i`` in ``[-1, 1]``; 0 for a point alone in its cluster.

    Examples
    --------
    >>> import numpy as np
    >>> X = np.array([[0.0], [1.0], [10.0], [11.0]])
    >>> silhouette_samples(X, ["a", "a", "b", "b"]).round(4)
    array([0.9048, 0.8947, 0.8947, 0.9048])

    For the first point ``a = 1`` (to its partner) and ``b = (10 + 11) / 2 = 10.5``, so
    ``s = (10.5 - 1) / 10.5 = 0.9048``; for the second ``b = (9 + 10) / 2``, ``s = 8.5 / 9.5``.
    """
    if metric not in ("euclidean", "precomputed"):
        raise ValueError(f"metric must be 'euclidean' or 'precomputed', got {metric!r}")
    X = as_samples(X, "X", min_samples=2)
    n = X.shape[0]
    if metric == "precomputed":
        if X.shape != (n, n):
            raise ValueError(
                f"a precomputed X must be a square distance matrix (n, n), got shape {X.shape}"
            )
        if np.any(X < 0) or not np.allclose(X, X.T) or np.any(np.diag(X) != 0):
            raise ValueError(
                "a precomputed X must be symmetric, non-negative and zero on the diagonal"
            )
    _, codes = as_labels(labels, n)
    k = int(codes.max()) + 1
    if not 2 <= k <= n - 1:
        raise ValueError(
            f"labels must name between 2 and n_samples - 1 = {n - 1} clusters, got {k}"
        )
    onehot = np.zeros((n, k))
    onehot[np.arange(n), codes] = 1.0
    size = onehot.sum(axis=0)  # members per cluster, shape (k,)
    # summed distance of each point to each cluster, shape (n, k)
    if metric == "precomputed":
        dsum = X @ onehot
    else:
        sq = np.einsum("ij,ij->i", X, X)
        dsum = np.empty((n, k))
        step = max(1, _BLOCK // n)
        for start in range(0, n, step):
            rows = slice(start, min(start + step, n))
            dsum[rows] = _distance_block(X, rows, sq) @ onehot
    own = size[codes]
    idx = np.arange(n)
    # a_i: mean distance to the other members of its own cluster (the self-distance is 0)
    a = dsum[idx, codes] / np.maximum(own - 1.0, 1.0)
    # b_i: the nearest other cluster, by mean distance
    mean_other = dsum / size[None, :]
    mean_other[idx, codes] = np.inf
    b = mean_other.min(axis=1)
    denom = np.maximum(a, b)
    s = np.where(denom > 0, (b - a) / np.where(denom > 0, denom, 1.0), 0.0)
    s[own == 1] = 0.0
    return s


def silhouette_score(X, labels, *, metric: str = "euclidean") -> float:
    """Mean silhouette of a labelling (see :func:`silhouette_samples`).

    Parameters
    ----------
    X : array_like, shape (n_samples, n_features), or (n_samples, n_samples) if precomputed
    labels : array_like, shape (n_samples,)
    metric : {"euclidean", "precomputed"}

    Returns
    -------
    float
        In ``[-1, 1]``: near 1 for compact, well-separated clusters, near 0 for a labelling
        that does not match the geometry.

    Examples
    --------
    Two goals and two positions of four initial contexts: the map is organised by goal.

    >>> import numpy as np
    >>> c0 = np.array([[0.1, 0.1], [0.12, 0.15], [0.9, 0.85], [0.88, 0.9]])
    >>> goal = ["lift", "lift", "move", "move"]
    >>> position = ["left", "right", "left", "right"]
    >>> silhouette_score(c0, goal) > 0.9 > silhouette_score(c0, position)
    True
    """
    return float(np.mean(silhouette_samples(X, labels, metric=metric)))


@dataclass(frozen=True)
class Purity:
    """Outcome of :func:`purity`.

    Attributes
    ----------
    overall : float
        Fraction of all samples whose assignment is the usual one of their label.
    per_label : dict
        The same fraction within each label.
    usual : dict
        The most common assignment of each label (ties: the smallest assignment).
    """

    overall: float
    per_label: dict
    usual: dict


def purity(labels, assignments) -> Purity:
    """How consistently each label is given one assignment.

    Parameters
    ----------
    labels : array_like, shape (n_samples,)
        The reference classes (e.g. the tutor's primitive at every step; never seen by the
        network).
    assignments : array_like, shape (n_samples,)
        What the model did with each sample (e.g. the index of the dominant gate).

    Returns
    -------
    Purity
        ``overall = 1`` when every label always gets the same assignment. Two labels may share
        one assignment; to penalise that too, also compute ``purity(assignments, labels)``
        (the usual "cluster purity").

    Examples
    --------
    >>> primitive = ["reach"] * 4 + ["lift"] * 4
    >>> gate = [0, 0, 0, 1, 2, 2, 2, 2]
    >>> r = purity(primitive, gate)
    >>> r.overall, r.per_label, r.usual
    (0.875, {'lift': 1.0, 'reach': 0.75}, {'lift': 2, 'reach': 0})
    """
    lab = np.asarray(labels)
    if lab.ndim != 1 or lab.size == 0:
        raise ValueError(f"labels must be a non-empty 1-D sequence, got shape {lab.shape}")
    lab_classes, lab_codes = as_labels(lab, lab.size, "labels")
    asg_classes, asg_codes = as_labels(assignments, lab.size, "assignments")
    counts = np.zeros((lab_classes.size, asg_classes.size), dtype=int)
    np.add.at(counts, (lab_codes, asg_codes), 1)
    best = counts.argmax(axis=1)
    hits = counts[np.arange(lab_classes.size), best]
    per = hits / counts.sum(axis=1)
    names = [c.item() for c in lab_classes]
    return Purity(
        overall=float(hits.sum() / lab.size),
        per_label={n: float(f) for n, f in zip(names, per)},
        usual={n: asg_classes[b].item() for n, b in zip(names, best)},
    )


__all__ = ["Purity", "purity", "silhouette_samples", "silhouette_score"]
