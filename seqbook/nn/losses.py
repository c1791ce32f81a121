"""Losses of the recurrent models, with their gradients.

Two losses, as in the papers:

* mean squared error for linear / sigmoid outputs (Tani et al. 2008, §3.1; Tani & Ito 2003);
* Kullback-Leibler divergence ``E = sum_t sum_i y*_i log(y*_i / y_i)`` for softmax output groups
  (Tani 2014, Eq. 4). It is computed from logits with a stable ``log_softmax`` and with
  ``0 log 0 = 0``, so that targets of ``1e-300`` (the sharp Kohonen-map codes) neither underflow
  nor give ``0 log 0``.

Normalisation (a textbook choice, so that numbers are comparable across batch sizes):
MSE is the mean over the counted entries (time mask x dimension weights); KL is summed over the
units of each softmax group and over the groups, then averaged over the counted time steps.

Public names
------------
``mse, kl_softmax, output_loss, OUTPUT_KINDS``

Example
-------
>>> import numpy as np
>>> loss, dy = mse(np.array([[1.0, 2.0]]), np.array([[0.0, 2.0]]), np.array([[1.0, 1.0]]))
>>> loss, dy
(0.5, array([[1., 0.]]))
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from seqbook.nn.activations import group_expand, group_reduce, softmax_groups

#: Kinds of output group: elementwise ones use MSE, ``softmax`` uses KL.
OUTPUT_KINDS = ("linear", "sigmoid", "softmax")

#: :func:`kl_softmax` works through the time axis in blocks of this many steps, so that its
#: temporaries stay in the CPU cache (about twice as fast on long sequences; same result).
BLOCK_STEPS = 32


def mse(y: np.ndarray, target: np.ndarray, weight: np.ndarray) -> tuple[float, np.ndarray]:
    """Weighted mean squared error.

    Parameters
    ----------
    y, target : ndarray, shape (..., n)
        Prediction and teaching signal.
    weight : ndarray, broadcastable to ``y``
        1 where an entry counts, 0 where not (time mask times dimension mask).

    Returns
    -------
    loss : float
        ``sum(w (y - y*)^2) / sum(w)`` (0 if nothing counts).
    dy : ndarray, shape of ``y``
        ``dE/dy``.
    """
    w = np.broadcast_to(weight, y.shape)
    total = float(w.sum())
    if total == 0.0:
        return 0.0, np.zeros_like(y)
    diff = (y - target) * w
    loss = float(np.vdot(diff, y - target)) / total
    return loss, diff * (2.0 / total)


def kl_softmax(
    z: np.ndarray,
    target: np.ndarray,
    sizes: Sequence[int],
    step_weight: np.ndarray,
    dim_weight: np.ndarray | None = None,
    y: np.ndarray | None = None,
) -> tuple[float, np.ndarray]:
    """KL divergence between target distributions and the grouped softmax of logits ``z``.

    Parameters
    ----------
    z : ndarray, shape (T, B, n)
        Logits (the potentials of the softmax output units).
    target : ndarray, shape (T, B, n)
        Target distributions (each group sums to 1 where counted).
    sizes : sequence of int
        Softmax group sizes, summing to ``n``.
    step_weight : ndarray, shape (T, B)
        1 where a time step counts.
    dim_weight : ndarray, shape (n,) or (T, B, n), optional
        Per-unit weights (e.g. 0 for a group that is not observed), or per step and unit.
    y : ndarray, shape (T, B, n), optional
        ``softmax_groups(z, sizes)`` if already computed (the forward pass has it).

    Returns
    -------
    loss : float
        ``sum_{t,b} m_tb sum_i d_i y*_i (log y*_i - log y_i) / sum m``.
    dz : ndarray, shape (T, B, n)
        ``dE/dz``, computed in logit space: ``(-w y* + y sum_group(w y*)) / sum m``.
    """
    total = float(step_weight.sum())
    if total == 0.0:
        return 0.0, np.zeros_like(z)
    if y is None:
        y = softmax_groups(z, sizes)
    dz = np.empty_like(z)
    loss = 0.0
    for t0 in range(0, z.shape[0], BLOCK_STEPS):
        blk = slice(t0, t0 + BLOCK_STEPS)
        dw = dim_weight if dim_weight is None or dim_weight.ndim == 1 else dim_weight[blk]
        loss += _kl_block(
            z[blk],
            target[blk],
            sizes=sizes,
            step_weight=step_weight[blk],
            dim_weight=dw,
            y=y[blk],
            dz=dz[blk],
        )
    dz /= total
    return loss / total, dz


def _kl_block(z, target, *, sizes, step_weight, dim_weight, y, dz) -> float:
    """KL sum over one block of steps (not normalised); writes its unnormalised dE/dz into dz."""
    sw = step_weight[..., None]
    wt = target * sw if dim_weight is None else target * (sw * dim_weight)
    # stable log softmax, all groups at once: the largest y of a group sits where z is largest,
    # so log sum exp z = max z - log max y, and log y = z - log sum exp z
    lse = group_reduce(np.maximum, z, sizes) - np.log(group_reduce(np.maximum, y, sizes))
    logy = z - group_expand(lse, sizes)
    # log y* where y* > 0, 0 elsewhere (y* log y* = 0 log 0 = 0, as scipy.special.xlogy)
    log_ratio = np.zeros_like(wt)
    np.log(target, out=log_ratio, where=target != 0)
    log_ratio -= logy
    np.multiply(y, group_expand(group_reduce(np.add, wt, sizes), sizes), out=dz)
    dz -= wt
    # Tani 2014, Eq. 4: sum w y* (log y* - log y)
    return float(np.vdot(wt, log_ratio))


def _runs(groups: Sequence[tuple[str, int, str]]) -> list[tuple[slice, str, list[int]]]:
    """Adjacent output groups of the same kind merged: ``[(slice, kind, sizes)]``."""
    runs, start = [], 0
    for _, size, kind in groups:
        if runs and runs[-1][1] == kind:
            sl, _, sizes = runs.pop()
            runs.append((slice(sl.start, start + size), kind, sizes + [size]))
        else:
            runs.append((slice(start, start + size), kind, [size]))
        start += size
    return runs


def output_loss(
    z: np.ndarray,
    y: np.ndarray,
    target: np.ndarray,
    groups: Sequence[tuple[str, int, str]],
    step_weight: np.ndarray,
    dim_weight: np.ndarray | None = None,
) -> tuple[float, np.ndarray]:
    """Loss of a model with output groups, and its gradient w.r.t. the output pre-activations.

    Parameters
    ----------
    z : ndarray, shape (T, B, n_out)
        Output pre-activations (logits / potentials).
    y : ndarray, shape (T, B, n_out)
        Outputs ``g(z)``.
    target : ndarray, shape (T, B, n_out)
    groups : sequence of (name, size, kind)
        ``kind`` in ``OUTPUT_KINDS``. MSE over all ``linear``/``sigmoid`` units together, plus KL
        over the ``softmax`` groups.
    step_weight : ndarray, shape (T, B)
    dim_weight : ndarray, shape (n_out,) or (T, B, n_out), optional
        Weights per output unit, or per step and unit (real-valued loss weights, >= 0). The MSE
        normaliser is the sum of ``step_weight * dim_weight`` over the elementwise units; KL is
        averaged over ``sum(step_weight)``.

    Returns
    -------
    loss : float
    dz : ndarray, shape (T, B, n_out)
    """
    n = z.shape[-1]
    dw = np.ones(n, dtype=z.dtype) if dim_weight is None else dim_weight
    runs = _runs(groups)
    if len(runs) == 1 and runs[0][1] == "softmax":  # only softmax groups (the MTRNN of the paper)
        return kl_softmax(z, target, runs[0][2], step_weight, dim_weight=dim_weight, y=y)
    dz = np.empty_like(z)
    loss = 0.0
    el = [(sl, kind) for sl, kind, _ in runs if kind != "softmax"]
    if el:
        # one MSE over all elementwise units together
        if dw.ndim == 1:
            total = float(step_weight.sum()) * sum(float(dw[sl].sum()) for sl, _ in el)
        else:  # step x dim weights
            total = sum(float((step_weight[..., None] * dw[..., sl]).sum()) for sl, _ in el)
        total = total if total > 0 else 1.0
        for sl, kind in el:
            err = y[..., sl] - target[..., sl]
            diff = err * step_weight[..., None]  # the weighted error w (y - y*)
            if dim_weight is not None:
                diff *= dw[..., sl]
            loss += float(np.vdot(diff, err)) / total
            d = np.multiply(diff, 2.0 / total, out=dz[..., sl])
            if kind == "sigmoid":
                ys = y[..., sl]
                d *= ys * (1.0 - ys)
    for sl, kind, sizes in runs:
        if kind == "softmax":
            l_k, dz[..., sl] = kl_softmax(
                z[..., sl],
                target[..., sl],
                sizes,
                step_weight,
                dim_weight=None if dim_weight is None else dw[..., sl],
                y=y[..., sl],
            )
            loss += l_k
    return loss, dz
