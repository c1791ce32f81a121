"""Small shared helpers for the seqbook.nn tests (toy data, batches)."""

from __future__ import annotations

import numpy as np

from seqbook.nn import Batch


def softmax_targets(rng, shape, sizes):
    """Random distributions per group of the last axis, some entries near 1e-300."""
    z = rng.normal(size=shape) * 3
    out = np.empty(shape)
    start = 0
    for s in sizes:
        e = np.exp(z[..., start : start + s])
        out[..., start : start + s] = e / e.sum(-1, keepdims=True)
        start += s
    out[..., 0] = np.where(out[..., 0] < 0.05, 1e-300, out[..., 0])
    start = 0
    for s in sizes:
        g = out[..., start : start + s]
        out[..., start : start + s] = g / g.sum(-1, keepdims=True)
        start += s
    return out


def random_batch(rng, B, T, n_in, n_out, kind="linear", sizes=None, n_seq=None, ragged=True):
    """Random inputs/targets; a padded row when ``ragged``; index drawn from ``n_seq``."""
    X = rng.normal(size=(B, T, n_in)) * 0.8
    if kind == "softmax":
        Tg = softmax_targets(rng, (B, T, n_out), sizes or [n_out])
    elif kind == "sigmoid":
        Tg = rng.uniform(0.1, 0.9, size=(B, T, n_out))
    else:
        Tg = rng.normal(size=(B, T, n_out)) * 0.5
    mask = np.ones((B, T))
    if ragged and B > 1:
        mask[1, T // 2 :] = 0
    n_seq = n_seq or B
    index = rng.integers(0, n_seq, size=B)
    return Batch(X, Tg, mask, index)


def toy_sequences(T=40):
    """Three distinct 2-D periodic sequences in [-0.8, 0.8], shape (3, T + 1, 2)."""
    t = np.arange(T + 1)
    return np.stack(
        [
            0.8 * np.stack([np.sin(2 * np.pi * t / 20), np.cos(2 * np.pi * t / 20)], -1),
            0.8 * np.stack([np.sin(2 * np.pi * t / 10), 0.5 * np.cos(2 * np.pi * t / 10)], -1),
            np.stack([0.8 * np.sin(2 * np.pi * t / 40), 0.4 * np.ones(T + 1)], -1),
        ]
    )
