"""Losses of the recurrent models, with their gradients.

Two losses, as in the papers:

* mean squared error for linear / sigmoid outputs (Tani et al. 2008, §3.1; Tani & Ito 2003);
* Kullback-Leibler divergence ``E = sum_t sum_i y*_i log(y*_i / y_i)`` for softmax output groups
  (Tani 2014, Eq. 4). It is computed from logits with ``log_softmax`` and ``scipy.special.xlogy``
  so that targets of ``1e-300`` (the sharp Kohonen-map codes) neither underflow nor give ``0 log 0``.

Normalisation (a textbook choice, so that numbers are comparable across batch sizes):
MSE is the mean over the counted entries (time mask x dimension weights); KL is summed over the
units of each softmax group and over the groups, then averaged over the counted time steps.

Public names
------------
``mse, kl_softmax, output_loss, OUTPUT_KINDS``
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.special import xlogy

from seqbook.nn.activations import _slices

#: Kinds of output group: elementwise ones use MSE, ``softmax`` uses KL.
OUTPUT_KINDS = ("linear", "sigmoid", "softmax")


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
    dim_weight : ndarray, shape (n,), optional
        Per-unit weights (e.g. 0 for a group that is not observed).
    y : ndarray, shape (T, B, n), optional
        ``softmax_groups(z, sizes)`` if already computed.

    Returns
    -------
    loss : float
        ``sum_{t,b} m_tb sum_i d_i y*_i (log y*_i - log y_i) / sum m``.
    dz : ndarray, shape (T, B, n)
        ``dE/dz``, computed in logit space: ``(-w y* + y sum_group(w y*)) / sum m``.
    """
    total = float(step_weight.sum())
    dz = np.empty_like(z)
    if total == 0.0:
        dz[...] = 0.0
        return 0.0, dz
    sw = step_weight[..., None]
    loss = 0.0
    for sl in _slices(sizes):
        zg, tg = z[..., sl], target[..., sl]
        # stable log softmax: log y = (z - max z) - log sum exp(z - max z)
        logy = zg - zg.max(axis=-1, keepdims=True)
        if y is None:
            yg = np.exp(logy)
            ssum = yg.sum(axis=-1, keepdims=True)
            yg /= ssum
            logy -= np.log(ssum)
        else:  # the max of y sits where z is largest: log y_max = -log sum exp(z - max z)
            yg = y[..., sl]
            logy += np.log(yg.max(axis=-1, keepdims=True))
        wt = tg * sw if dim_weight is None else tg * (sw * dim_weight[sl])
        # Tani 2014, Eq. 4: sum w y* (log y* - log y), with xlogy so that 0 log 0 = 0
        loss += float(xlogy(wt, tg).sum()) - float(np.vdot(wt, logy))
        dzg = dz[..., sl]
        np.multiply(yg, wt.sum(axis=-1, keepdims=True), out=dzg)
        dzg -= wt
    dz /= total
    return loss / total, dz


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
    dim_weight : ndarray, shape (n_out,), optional

    Returns
    -------
    loss : float
    dz : ndarray, shape (T, B, n_out)
    """
    n = z.shape[-1]
    dw = np.ones(n, dtype=z.dtype) if dim_weight is None else dim_weight
    dz = np.zeros_like(z)
    loss = 0.0
    sls = _slices([g[1] for g in groups])
    sm = [(sl, g) for sl, g in zip(sls, groups) if g[2] == "softmax"]
    el = [(sl, g) for sl, g in zip(sls, groups) if g[2] != "softmax"]
    if el:
        # one MSE over all elementwise units together
        total = sum(float((step_weight[..., None] * dw[sl]).sum() * 1.0) for sl, _ in el)
        total = total if total > 0 else 1.0
        for sl, g in el:
            w = step_weight[..., None] * dw[sl]
            diff = (y[..., sl] - target[..., sl]) * w
            loss += float(np.vdot(diff, y[..., sl] - target[..., sl])) / total
            d = diff * (2.0 / total)
            if g[2] == "sigmoid":
                ys = y[..., sl]
                d *= ys * (1.0 - ys)
            dz[..., sl] = d
    if sm:
        for sl, g in sm:
            l_k, d = kl_softmax(
                z[..., sl], target[..., sl], [g[1]], step_weight,
                None if dim_weight is None else dw[sl], y[..., sl],
            )  # fmt: skip
            loss += l_k
            dz[..., sl] = d
    return loss, dz
