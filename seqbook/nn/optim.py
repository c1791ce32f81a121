"""Optimisers that update a params dict in place from a grads dict.

* :class:`SGD` — the papers' rule with momentum (Tani et al. 2008, Eq. 4-5):
  ``Δw(n+1) = -η ∂E/∂w + m Δw(n)``, ``w(n+1) = w(n) + Δw(n+1)``.
* :class:`Adam` — Kingma & Ba (2015), a common modern alternative.

Both accept ``clip``: if the global gradient norm (over all updated parameters) exceeds it, the
gradients are scaled down to that norm before the update (the caller's grads are not modified).
``step(params, grads, keys=None)`` updates ``keys`` (default: every key of ``grads``).

Example
-------
>>> import numpy as np
>>> params = {"w": np.array([1.0, -2.0])}
>>> opt = SGD(lr=0.1, momentum=0.9, clip=1.0)
>>> opt.step(params, {"w": np.array([3.0, 4.0])})   # |g| = 5 > clip: scaled to norm 1
>>> params["w"]
array([ 0.94, -2.08])
>>> opt.step(params, {"w": np.zeros(2)})            # momentum carries on: Δw = 0.9 Δw
>>> params["w"]
array([ 0.886, -2.152])
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from seqbook._checks import check_positive


def grad_norm(grads: dict[str, np.ndarray], keys: Iterable[str] | None = None) -> float:
    """Global Euclidean norm of the gradients named by ``keys`` (default all)."""
    keys = list(grads) if keys is None else list(keys)
    return float(np.sqrt(sum(float(np.vdot(grads[k], grads[k]).real) for k in keys)))


class _Optimizer:
    def __init__(self, lr: float, clip: float | None):
        self.lr = check_positive("lr", lr)
        self.clip = None if clip is None else check_positive("clip", clip)
        self.state: dict[str, dict[str, np.ndarray]] = {}
        self.last_grad_norm = float("nan")

    def _keys(self, params, grads, keys):
        keys = list(grads) if keys is None else list(keys)
        for k in keys:
            if k not in params:
                raise ValueError(f"grads key {k!r} is not a parameter; params has {sorted(params)}")
            if k not in grads:
                raise ValueError(f"keys names {k!r}, which is not in grads ({sorted(grads)})")
            if np.shape(grads[k]) != np.shape(params[k]):
                raise ValueError(
                    f"grads[{k!r}] has shape {np.shape(grads[k])}, expected the parameter's "
                    f"shape {np.shape(params[k])}"
                )
        return keys

    def _scale(self, grads, keys) -> float:
        norm = grad_norm(grads, keys)
        self.last_grad_norm = norm
        if self.clip is not None and norm > self.clip:
            return self.clip / norm
        return 1.0

    def reset(self) -> None:
        """Forget momentum / moment estimates."""
        self.state.clear()


class SGD(_Optimizer):
    """Gradient descent with momentum, the rule of Tani et al. (2008), Eq. 4-5.

    Parameters
    ----------
    lr : float
        Learning rate η > 0.
    momentum : float
        Momentum m in [0, 1).
    clip : float, optional
        Global gradient-norm threshold.
    """

    def __init__(self, lr: float = 0.01, momentum: float = 0.0, clip: float | None = None):
        super().__init__(lr, clip)
        if not (0.0 <= momentum < 1.0):
            raise ValueError(f"momentum must be in [0, 1), got {momentum!r}")
        self.momentum = float(momentum)

    def step(
        self,
        params: dict[str, np.ndarray],
        grads: dict[str, np.ndarray],
        keys: Iterable[str] | None = None,
    ) -> None:
        """Update ``params[k]`` in place for every ``k`` in ``keys`` (default: all grads)."""
        keys = self._keys(params, grads, keys)
        s = self._scale(grads, keys)
        for k in keys:
            st = self.state.get(k)
            if st is None or st["dw"].shape != params[k].shape:  # new, or grown (add_sequences)
                st = self.state[k] = {"dw": np.zeros_like(params[k])}
            dw = st["dw"]
            # Tani et al. 2008, Eq. 4: Δw(n+1) = -η ∂E/∂w + m Δw(n)
            dw *= self.momentum
            dw -= (self.lr * s) * grads[k]
            params[k] += dw


class Adam(_Optimizer):
    """Adam (Kingma & Ba 2015).

    Parameters
    ----------
    lr : float
        Step size > 0.
    beta1, beta2 : float
        Decay rates of the first and second moment estimates, in [0, 1).
    eps : float
        Added to the root of the second moment.
    clip : float, optional
        Global gradient-norm threshold.
    """

    def __init__(
        self,
        lr: float = 1e-3,
        beta1: float = 0.9,
        beta2: float = 0.999,
        eps: float = 1e-8,
        clip: float | None = None,
    ):
        super().__init__(lr, clip)
        for name, b in (("beta1", beta1), ("beta2", beta2)):
            if not (0.0 <= b < 1.0):
                raise ValueError(f"{name} must be in [0, 1), got {b!r}")
        self.beta1, self.beta2 = float(beta1), float(beta2)
        self.eps = check_positive("eps", eps)

    def step(
        self,
        params: dict[str, np.ndarray],
        grads: dict[str, np.ndarray],
        keys: Iterable[str] | None = None,
    ) -> None:
        """Update ``params[k]`` in place for every ``k`` in ``keys`` (default: all grads)."""
        keys = self._keys(params, grads, keys)
        s = self._scale(grads, keys)
        for k in keys:
            st = self.state.get(k)
            if st is None or st["m"].shape != params[k].shape:  # new, or grown (add_sequences)
                st = self.state[k] = {
                    "m": np.zeros_like(params[k]),
                    "v": np.zeros_like(params[k]),
                    "t": 0,
                }
            g = grads[k] * s if s != 1.0 else grads[k]
            st["t"] += 1
            st["m"] *= self.beta1
            st["m"] += (1.0 - self.beta1) * g
            st["v"] *= self.beta2
            st["v"] += (1.0 - self.beta2) * (g * g)
            mhat = st["m"] / (1.0 - self.beta1 ** st["t"])
            vhat = st["v"] / (1.0 - self.beta2 ** st["t"])
            params[k] -= self.lr * mhat / (np.sqrt(vhat) + self.eps)


def make_optimizer(name: str | _Optimizer, lr: float, **kwargs) -> _Optimizer:
    """``"sgd"`` → :class:`SGD`, ``"adam"`` → :class:`Adam`; an optimiser instance is returned as is."""
    if isinstance(name, _Optimizer):
        return name
    if name == "sgd":
        return SGD(lr=lr, **kwargs)
    if name == "adam":
        return Adam(lr=lr, **kwargs)
    raise ValueError(f"optimizer must be 'sgd', 'adam' or an optimiser instance, got {name!r}")
