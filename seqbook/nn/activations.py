"""Activation functions and their derivatives.

Every function works elementwise on arrays of any shape (softmax: over groups of the last axis) and
accepts ``out=`` so hot loops can write into preallocated buffers. Derivatives are written in terms
of the *activation* ``a`` where that is cheaper (``sigmoid'(u) = a (1 - a)``, ``tanh'(u) = 1 - a^2``),
which is how BPTT uses them.

Public names
------------
``sigmoid, sigmoid_grad_from_a, tanh, tanh_grad_from_a, linear, softmax_groups,
log_softmax_groups, softmax_groups_backward, group_reduce, group_expand, ACTIVATIONS,
check_activation, apply, grad_from_a``

Example
-------
>>> import numpy as np
>>> a = softmax_groups(np.array([[0.0, 0.0, 1.0, 1.0, 1.0]]), [2, 3])   # two groups
>>> a.round(3)
array([[0.5  , 0.5  , 0.333, 0.333, 0.333]])
>>> float(tanh_grad_from_a(np.tanh(0.0)))
1.0
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np
from scipy.special import expit

#: Elementwise activations understood by the models (``softmax`` is handled by groups).
ACTIVATIONS = ("sigmoid", "tanh", "linear")


def check_activation(name: str, argument: str = "activation", allowed=ACTIVATIONS) -> str:
    """Return ``name`` if it is one of ``allowed``, else raise ``ValueError`` naming the argument."""
    if not isinstance(name, str) or name not in allowed:
        raise ValueError(f"{argument} must be one of {list(allowed)}, got {name!r}")
    return name


def sigmoid(u: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Logistic function ``1 / (1 + exp(-u))`` (overflow-free, via ``scipy.special.expit``)."""
    return expit(u, out=out) if out is not None else expit(u)


def sigmoid_grad_from_a(a: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """``d sigmoid / du`` written with the activation: ``a (1 - a)``."""
    if out is None:
        return a * (1.0 - a)
    np.subtract(1.0, a, out=out)
    out *= a
    return out


def tanh(u: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Hyperbolic tangent."""
    return np.tanh(u, out=out) if out is not None else np.tanh(u)


def tanh_grad_from_a(a: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """``d tanh / du`` written with the activation: ``1 - a^2``."""
    if out is None:
        return 1.0 - a * a
    np.multiply(a, a, out=out)
    np.subtract(1.0, out, out=out)
    return out


def linear(u: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Identity."""
    if out is None:
        return np.array(u, copy=True)
    out[...] = u
    return out


def apply(name: str, u: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Apply the elementwise activation ``name`` (``"sigmoid"``, ``"tanh"``, ``"linear"``)."""
    if name == "sigmoid":
        return sigmoid(u, out)
    if name == "tanh":
        return tanh(u, out)
    if name == "linear":
        return linear(u, out)
    check_activation(name)
    raise AssertionError  # pragma: no cover


def grad_from_a(name: str, a: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Derivative of the elementwise activation ``name`` at the point whose activation is ``a``."""
    if name == "sigmoid":
        return sigmoid_grad_from_a(a, out)
    if name == "tanh":
        return tanh_grad_from_a(a, out)
    if name == "linear":
        if out is None:
            return np.ones_like(a)
        out[...] = 1.0
        return out
    check_activation(name)
    raise AssertionError  # pragma: no cover


def _slices(sizes: Sequence[int]) -> list[slice]:
    edges = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
    return [slice(int(edges[i]), int(edges[i + 1])) for i in range(len(sizes))]


@functools.lru_cache(maxsize=64)
def _group_index(sizes: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """``(starts, sizes)`` as index arrays: first index of each group (the ``indices`` of
    ``np.ufunc.reduceat``) and the sizes (the ``repeats`` of ``np.repeat``). Cached: hot loops
    call this with the same few size tuples on every time step."""
    sz = np.asarray(sizes, dtype=np.intp)
    starts = np.concatenate([[0], np.cumsum(sz)[:-1]]).astype(np.intp)
    starts.flags.writeable = sz.flags.writeable = False
    return starts, sz


def group_reduce(ufunc: np.ufunc, x: np.ndarray, sizes: Sequence[int]) -> np.ndarray:
    """``ufunc`` reduced over each group of the last axis, shape (..., len(sizes)).

    One ``reduceat`` call for all groups (e.g. ``np.add`` for group sums, ``np.maximum`` for maxima).
    """
    if len(sizes) == 1:
        return ufunc.reduce(x, axis=-1, keepdims=True)
    return ufunc.reduceat(x, _group_index(tuple(sizes))[0], axis=-1)


def group_expand(g: np.ndarray, sizes: Sequence[int]) -> np.ndarray:
    """Per-group values (..., G) repeated over the units of each group: (..., sum(sizes))."""
    if len(sizes) == 1:
        return g
    return g.repeat(_group_index(tuple(sizes))[1], axis=-1)


def softmax_groups(
    z: np.ndarray,
    sizes: Sequence[int],
    out: np.ndarray | None = None,
    *,
    work: np.ndarray | None = None,
) -> np.ndarray:
    """Softmax over consecutive groups of the last axis.

    Parameters
    ----------
    z : ndarray, shape (..., sum(sizes))
        Logits (for the MTRNN: the membrane potentials of the output units).
    sizes : sequence of int
        Group sizes; each group is normalised separately (e.g. ``(36, 64)`` for vision and
        proprioception maps).
    out : ndarray, optional
        Buffer of the same shape.
    work : ndarray, optional
        A C-contiguous scratch array of the same shape (not ``z`` or ``out``). When ``out`` is a
        strided view (a column block of a larger array, as in the engines' time loop), the
        intermediate steps then run over one contiguous block instead of row by row; the result
        is the same to the bit (the same operations on the same numbers).

    Returns
    -------
    ndarray, same shape as ``z``
        Non-negative, summing to 1 over each group.
    """
    if out is None:
        out = np.empty_like(z)
    e = out if work is None else work
    # shift each group by its own maximum (no overflow; the largest entry of a group is exp(0))
    np.subtract(z, group_expand(group_reduce(np.maximum, z, sizes), sizes), out=e)
    np.exp(e, out=e)
    np.divide(e, group_expand(group_reduce(np.add, e, sizes), sizes), out=out)
    return out


def softmax_one(z: np.ndarray, out: np.ndarray) -> np.ndarray:
    """Softmax over the whole last axis of ``z`` into ``out`` (one group; no temporaries kept)."""
    return softmax_groups(z, [z.shape[-1]], out)


def softmax_one_backward(y: np.ndarray, dy: np.ndarray, out: np.ndarray) -> np.ndarray:
    """``out = y * (dy - sum(dy * y))`` over the last axis (one group)."""
    return softmax_groups_backward(y, dy, [y.shape[-1]], out)


def log_softmax_groups(z: np.ndarray, sizes: Sequence[int]) -> np.ndarray:
    """``log softmax`` over consecutive groups of the last axis (stable: no ``log(0)``)."""
    shifted = z - group_expand(group_reduce(np.maximum, z, sizes), sizes)
    lse = np.log(group_reduce(np.add, np.exp(shifted), sizes))
    shifted -= group_expand(lse, sizes)
    return shifted


def softmax_groups_backward(
    y: np.ndarray,
    dy: np.ndarray,
    sizes: Sequence[int],
    out: np.ndarray | None = None,
    *,
    work: np.ndarray | None = None,
) -> np.ndarray:
    """Vector-Jacobian product of the grouped softmax: ``dz = y * (dy - sum_group(dy * y))``.

    Parameters
    ----------
    y : ndarray, shape (..., sum(sizes))
        Softmax outputs.
    dy : ndarray, same shape
        ``dE/dy``.
    sizes : sequence of int
        Group sizes.
    out : ndarray, optional
        Buffer of the same shape (must not be ``y`` or ``dy``).
    work : ndarray, optional
        A C-contiguous scratch array of the same shape (not ``y``, ``dy`` or ``out``): the
        intermediate steps run on it (see :func:`softmax_groups`; the same result to the bit).

    Returns
    -------
    ndarray
        ``dE/dz``, same shape.
    """
    if out is None:
        out = np.empty_like(dy)
    p = out if work is None else work
    np.multiply(dy, y, out=p)
    np.subtract(dy, group_expand(group_reduce(np.add, p, sizes), sizes), out=p)
    np.multiply(p, y, out=out)
    return out


def softmax_groups_jacobian(y: np.ndarray, sizes: Sequence[int]) -> np.ndarray:
    """Jacobian ``dy/dz`` of the grouped softmax, block diagonal: shape (..., n, n)."""
    n = y.shape[-1]
    J = np.zeros(y.shape[:-1] + (n, n), dtype=y.dtype)
    for sl in _slices(sizes):
        yg = y[..., sl]
        J[..., sl, sl] = -yg[..., :, None] * yg[..., None, :]
        idx = np.arange(sl.start, sl.stop)
        J[..., idx, idx] += yg
    return J
