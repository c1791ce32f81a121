"""Training data for the recurrent models: :class:`Batch` and padding helpers.

A ``Batch`` holds B sequences of (up to) T steps::

    inputs  (B, T, n_in)   x_t given at step t
    targets (B, T, n_out)  what the output at step t should be (usually x_{t+1})
    mask    (B, T)         1 where a step counts in the loss, 0 for padding
    index   (B,)           which training sequence each row is (selects its learned
                           initial state c0 / parametric bias)
    weights (B, T) or (B, T, n_out), optional
                           real-valued loss weights >= 0 per step (or per step and output
                           dim), multiplying the mask: a step counts ``mask * weight`` times

:func:`pad_batch` builds one from lists of unequal-length arrays; :func:`next_step_batch` builds
the usual next-step-prediction batch (``inputs = s[:-1]``, ``targets = s[1:]``) from whole
sequences.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from seqbook.nn._checks import check_finite_array, check_weights


@dataclass
class Batch:
    """Validated container of padded sequences (see the module docstring for shapes).

    The loss counts entry (b, t, i) with weight ``mask[b, t] * weights[b, t(, i)]``: the MSE is
    the weighted mean over the counted entries; the KL of a softmax group is weighted per unit
    and averaged over the counted steps (the mask). ``mask`` is 0/1 (padding); ``weights`` are
    any finite numbers >= 0 (NaN and negative weights are refused).

    Example
    -------
    >>> import numpy as np
    >>> b = Batch(np.zeros((2, 5, 1)), np.ones((2, 5, 1)), weights=np.linspace(0, 1, 5) * np.ones((2, 1)))
    >>> b.B, b.T, b.weights.shape
    (2, 5, (2, 5))
    """

    inputs: np.ndarray
    targets: np.ndarray
    mask: np.ndarray | None = None
    index: np.ndarray | None = None
    weights: np.ndarray | None = None

    def __post_init__(self):
        self.inputs = check_finite_array("inputs", self.inputs, ndim=3, shape=(None, None, None))
        B, T, _ = self.inputs.shape
        if B < 1 or T < 1:
            raise ValueError(f"inputs must have B >= 1 and T >= 1, got shape {self.inputs.shape}")
        self.targets = check_finite_array("targets", self.targets, ndim=3, shape=(B, T, None))
        if self.mask is None:
            self.mask = np.ones((B, T))
        else:
            m = check_finite_array("mask", self.mask, ndim=2, shape=(B, T))
            if np.any((m != 0) & (m != 1)):
                raise ValueError(f"mask must contain only 0 and 1, got values {np.unique(m)[:5]}")
            self.mask = m.astype(np.float64)
        if self.index is None:
            self.index = np.arange(B)
        else:
            idx = np.asarray(self.index)
            if idx.shape != (B,) or idx.dtype.kind not in "iu":
                raise ValueError(
                    f"index must be integers of shape ({B},), got {idx.dtype} shape {idx.shape}"
                )
            if idx.size and idx.min() < 0:
                raise ValueError(f"index must be non-negative, got {idx.tolist()}")
            self.index = idx.astype(int)
        if self.weights is not None:
            w = np.asarray(self.weights)
            shape = (B, T) if w.ndim == 2 else (B, T, self.targets.shape[2])
            self.weights = check_weights("weights", w, shape)

    @property
    def B(self) -> int:
        """Number of sequences."""
        return self.inputs.shape[0]

    @property
    def T(self) -> int:
        """Padded length."""
        return self.inputs.shape[1]

    @property
    def lengths(self) -> np.ndarray:
        """Number of counted steps per sequence, shape (B,)."""
        return self.mask.sum(axis=1).astype(int)

    def subset(self, rows) -> Batch:
        """A batch of the given rows (same index values)."""
        rows = np.asarray(rows)
        w = None if self.weights is None else self.weights[rows]
        return Batch(self.inputs[rows], self.targets[rows], self.mask[rows], self.index[rows], w)


def _stack_padded(name: str, seqs: Sequence, T: int) -> np.ndarray:
    arrs = []
    for i, s in enumerate(seqs):
        a = check_finite_array(f"{name}[{i}]", s)
        if a.ndim == 1:
            a = a[:, None]
        if a.ndim != 2:
            raise ValueError(f"{name}[{i}] must be 2-D (T_i, dim), got shape {a.shape}")
        arrs.append(a)
    dims = {a.shape[1] for a in arrs}
    if len(dims) != 1:
        raise ValueError(f"all {name} must have the same last dimension, got {sorted(dims)}")
    out = np.zeros((len(arrs), T, dims.pop()))
    for i, a in enumerate(arrs):
        out[i, : a.shape[0]] = a
    return out


def pad_batch(
    inputs: Sequence[np.ndarray],
    targets: Sequence[np.ndarray],
    index: Sequence[int] | None = None,
) -> Batch:
    """Pad unequal-length sequences with zeros and mask the padding.

    Parameters
    ----------
    inputs : list of ndarray, each shape (T_i, n_in)
    targets : list of ndarray, each shape (T_i, n_out)
    index : sequence of int, optional
        Training-sequence number of each row (default ``0..B-1``).

    Returns
    -------
    Batch
        ``T = max T_i``; ``mask[i, t] = 1`` for ``t < T_i``.
    """
    if len(inputs) != len(targets) or len(inputs) == 0:
        raise ValueError(
            f"inputs and targets must be non-empty lists of equal length, got {len(inputs)} "
            f"and {len(targets)}"
        )
    lens = [len(s) for s in inputs]
    for i, (a, b) in enumerate(zip(inputs, targets)):
        if len(a) != len(b) or len(a) == 0:
            raise ValueError(
                f"inputs[{i}] and targets[{i}] must have the same non-zero length, got "
                f"{len(a)} and {len(b)}"
            )
    T = max(lens)
    mask = np.zeros((len(lens), T))
    for i, n in enumerate(lens):
        mask[i, :n] = 1.0
    idx = None if index is None else np.asarray(index, dtype=int)
    return Batch(
        _stack_padded("inputs", inputs, T), _stack_padded("targets", targets, T), mask, idx
    )


def next_step_batch(sequences, index: Sequence[int] | None = None) -> Batch:
    """Next-step prediction batch: ``inputs = s[:-1]``, ``targets = s[1:]``.

    Parameters
    ----------
    sequences : ndarray (B, T, n) or list of ndarray (T_i, n)
        Whole sequences; a list may have unequal lengths (padded and masked).
    index : sequence of int, optional

    Returns
    -------
    Batch
        ``T - 1`` steps.
    """
    if isinstance(sequences, np.ndarray) and sequences.ndim == 3:
        s = check_finite_array("sequences", sequences)
        if s.shape[1] < 2:
            raise ValueError(f"sequences need at least 2 steps, got shape {s.shape}")
        idx = None if index is None else np.asarray(index, dtype=int)
        return Batch(s[:, :-1], s[:, 1:], None, idx)
    seqs = [np.asarray(s) for s in sequences]
    for i, s in enumerate(seqs):
        if len(s) < 2:
            raise ValueError(f"sequences[{i}] needs at least 2 steps, got {len(s)}")
    return pad_batch([s[:-1] for s in seqs], [s[1:] for s in seqs], index)
