"""A Kohonen map (self-organising map) and its softmax population code.

Yamashita & Tani (2008) and Tani (2014, §III-C) do not feed the robot's raw vision (2 camera-head
angles) and proprioception (8 arm joints) to the MTRNN: each is first quantised by a
topology-preserving map (Kohonen 1982), 6×6 = 36 cells for vision and 8×8 = 64 for
proprioception, trained beforehand and then frozen. A sensation ``x`` becomes a sparse
distribution over the map's cells, its *population code*, and the network predicts such
distributions (softmax output groups with a KL loss)::

    q_i = exp(-||x - k_i||² / σ) / Σ_j exp(-||x - k_j||² / σ)        (encode; σ ≈ 0.01)
    x̂   = Σ_i y_i k_i                                                (decode a prediction y)

Training (``fit``) is the classic map with a Gaussian neighbourhood on the 2-D lattice whose
learning rate and width both decay geometrically over the epochs; each epoch is one batch
update over all samples (the batch map of Kohonen 2001, §3.15, relaxed by the rate)::

    c(n)   = argmin_i ||x_n - k_i||                                  (best-matching cell)
    h_ni   = exp(-|r_i - r_c(n)|² / (2 w²))                          (lattice neighbourhood)
    k_i   <- k_i + η (Σ_n h_ni x_n / Σ_n h_ni - k_i)

``nn/`` knows no robot: this module maps vectors to codes; the humanoid adapters that use it
are in :mod:`seqbook.loop.coding`.

Example
-------
>>> import numpy as np
>>> rng = np.random.default_rng(0)
>>> X = rng.uniform(size=(400, 2))
>>> som = KohonenMap((6, 6), 2, rng=rng).fit(X, n_epochs=30, rate=(0.9, 0.1), width=(3.0, 0.5))
>>> som.n_cells, som.prototypes.shape
(36, (36, 2))
>>> bool(som.quantization_error(X) < 0.12)
True
>>> q = som.encode(X[:3], sigma=0.01)
>>> q.shape, bool(np.allclose(q.sum(-1), 1))
((3, 36), True)
>>> err = np.linalg.norm(som.decode(som.encode(X, sigma=0.01)) - X, axis=-1).mean()
>>> bool(err < som.quantization_error(X))      # the soft code decodes better than the winner
True
"""

from __future__ import annotations

import numpy as np

from seqbook._checks import (
    check_finite_array,
    check_generator,
    check_integer,
    check_positive,
    check_scalar,
)
from seqbook.io import Checkpointable

__all__ = ["KohonenMap"]


def _pair(name: str, value, *, maximum: float | None = None) -> tuple[float, float]:
    """A (start, end) pair of positive numbers (a scalar means constant)."""
    if isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool):
        value = (value, value)
    try:
        start, end = value
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number or a (start, end) pair, got {value!r}") from None
    start = check_scalar(f"{name}[0]", start, minimum=0.0, maximum=maximum, min_inclusive=False)
    end = check_scalar(f"{name}[1]", end, minimum=0.0, maximum=maximum, min_inclusive=False)
    return start, end


def _decay(start: float, end: float, n: int) -> np.ndarray:
    """``n`` values decaying geometrically from ``start`` to ``end``."""
    if n == 1:
        return np.array([start])
    return start * (end / start) ** (np.arange(n) / (n - 1))


class KohonenMap(Checkpointable):
    """A 2-D Kohonen map of ``shape[0] × shape[1]`` cells with prototypes in ``R^dim``.

    Parameters
    ----------
    shape : (int, int)
        Lattice rows and columns (paper: (6, 6) for vision, (8, 8) for proprioception).
    dim : int
        Dimension of the coded vectors (2 and 8 in the paper).
    rng : numpy.random.Generator
        Draws the initial prototypes, uniform in [0, 1]^dim (the scaled sensations' range;
        ``fit`` re-initialises them along the data's bounding box).

    Attributes
    ----------
    prototypes : ndarray, shape (n_cells, dim)
        The cells' reference vectors ``k_i``.
    lattice : ndarray, shape (n_cells, 2)
        Row and column of each cell on the lattice (row-major order).
    """

    def __init__(self, shape: tuple[int, int], dim: int, *, rng: np.random.Generator):
        try:
            rows, cols = shape
        except (TypeError, ValueError):
            raise ValueError(f"shape must be (rows, cols), got {shape!r}") from None
        self.shape = (
            check_integer("shape[0]", rows, minimum=1),
            check_integer("shape[1]", cols, minimum=1),
        )
        self.dim = check_integer("dim", dim, minimum=1)
        rng = check_generator("rng", rng)
        r, c = np.meshgrid(np.arange(self.shape[0]), np.arange(self.shape[1]), indexing="ij")
        self.lattice = np.stack([r.ravel(), c.ravel()], axis=1).astype(float)
        self.prototypes = rng.uniform(size=(self.n_cells, self.dim))
        self.n_fit_epochs = 0

    @property
    def n_cells(self) -> int:
        """Number of cells, ``shape[0] * shape[1]``."""
        return self.shape[0] * self.shape[1]

    # ------------------------------------------------------------------ checks
    def _check_x(self, X, name: str = "X") -> np.ndarray:
        X = check_finite_array(name, X, dtype=float)
        if X.ndim == 0 or X.shape[-1] != self.dim:
            raise ValueError(
                f"{name} must have shape (..., {self.dim}) for this {self.shape[0]}x"
                f"{self.shape[1]} map of dim {self.dim}, got shape {X.shape}"
            )
        return X

    def _sqdist(self, X: np.ndarray) -> np.ndarray:
        """Squared distances ``||x - k_i||²``, shape (..., n_cells)."""
        K = self.prototypes
        d = (X * X).sum(-1)[..., None] - 2.0 * X @ K.T + (K * K).sum(-1)
        return np.maximum(d, 0.0)

    # ------------------------------------------------------------------ training
    def fit(
        self,
        X,
        *,
        n_epochs: int,
        rate=(0.5, 0.02),
        width=None,
        rng: np.random.Generator | None = None,
        batch_size: int | None = None,
        init: str = "data",
    ) -> KohonenMap:
        """Self-organise the prototypes on samples ``X``.

        Parameters
        ----------
        X : array_like, shape (..., dim)
            Samples (leading axes are flattened, e.g. (sequences, time, dim)).
        n_epochs : int
            Passes over the samples.
        rate : float or (start, end)
            Learning rate η in (0, 1], decaying geometrically from start to end.
        width : float or (start, end), optional
            Neighbourhood width w in lattice units, decaying geometrically; default
            ``(max(shape) / 2, 0.5)``.
        rng : numpy.random.Generator, optional
            Orders the samples into mini-batches (only with ``batch_size``) and draws the
            initial prototypes for ``init="random"``.
        batch_size : int, optional
            ``None`` (default): one batch update over all samples per epoch. An int: updates
            over shuffled mini-batches of this size (an online map for ``batch_size=1``).
        init : {"data", "random", "keep"}
            ``"data"``: prototypes on a regular grid spanning the data's two widest principal
            directions (a well-ordered start, so a short schedule suffices); ``"random"``:
            uniform in the data's bounding box; ``"keep"``: continue from the current ones.

        Returns
        -------
        KohonenMap
            ``self``.
        """
        X = self._check_x(X).reshape(-1, self.dim)
        if len(X) == 0:
            raise ValueError("X holds no samples")
        n_epochs = check_integer("n_epochs", n_epochs, minimum=1)
        r0, r1 = _pair("rate", rate, maximum=1.0)
        w0, w1 = _pair("width", (max(self.shape) / 2.0, 0.5) if width is None else width)
        if batch_size is not None:
            batch_size = check_integer("batch_size", batch_size, minimum=1)
        if init not in ("data", "random", "keep"):
            raise ValueError(f"init must be 'data', 'random' or 'keep', got {init!r}")
        if rng is not None:
            rng = check_generator("rng", rng)
        elif batch_size is not None or init == "random":
            raise ValueError("fit needs rng= for batch_size or init='random' (explicit randomness)")
        if init == "data":
            self.prototypes = self._grid_init(X)
        elif init == "random":
            lo, hi = X.min(0), X.max(0)
            self.prototypes = lo + rng.uniform(size=self.prototypes.shape) * (hi - lo)
        rates, widths = _decay(r0, r1, n_epochs), _decay(w0, w1, n_epochs)
        for eta, w in zip(rates, widths):
            if batch_size is None:
                self._batch_update(X, eta, w)
            else:
                order = rng.permutation(len(X))
                for s in range(0, len(X), batch_size):
                    self._batch_update(X[order[s : s + batch_size]], eta, w)
        self.n_fit_epochs += n_epochs
        return self

    def _grid_init(self, X: np.ndarray) -> np.ndarray:
        """Prototypes on a grid over the data's mean ± 2 std along its top principal axes."""
        mean = X.mean(0)
        Xc = X - mean
        _, s, vt = np.linalg.svd(Xc, full_matrices=False)
        std = s / np.sqrt(max(1, len(X) - 1))
        axes = [(vt[k], std[k]) if k < len(std) else (np.zeros(self.dim), 0.0) for k in (0, 1)]
        out = np.tile(mean, (self.n_cells, 1))
        for k, (v, sd) in enumerate(axes):
            n = self.shape[k]
            frac = self.lattice[:, k] / (n - 1) - 0.5 if n > 1 else np.zeros(self.n_cells)
            out += np.outer(frac * 4.0 * sd, v)
        return out

    def _batch_update(self, X: np.ndarray, eta: float, w: float) -> None:
        """One relaxed batch-map update on samples ``X`` (n, dim)."""
        bmu = self._sqdist(X).argmin(-1)  # (n,)
        lat = self.lattice
        d2 = ((lat[:, None, :] - lat[None, :, :]) ** 2).sum(-1)  # (n_cells, n_cells)
        h = np.exp(-d2[bmu] / (2.0 * w * w))  # (n, n_cells)
        mass = h.sum(0)  # (n_cells,)
        target = (h.T @ X) / np.maximum(mass, 1e-300)[:, None]
        # Kohonen's batch map, relaxed by the rate: k_i <- k_i + η (mean_h(x) - k_i)
        self.prototypes += eta * (target - self.prototypes) * (mass > 1e-12)[:, None]

    # ------------------------------------------------------------------ coding
    def best_matching(self, X) -> np.ndarray:
        """Index of the nearest cell for each sample, shape (...)."""
        return self._sqdist(self._check_x(X)).argmin(-1)

    def encode(self, X, *, sigma: float) -> np.ndarray:
        """Population code ``q_i = softmax_i(-||x - k_i||² / σ)``, shape (..., n_cells).

        Parameters
        ----------
        X : array_like, shape (..., dim)
        sigma : float
            Temperature σ > 0 (paper ≈ 0.01 for sensations scaled to [0, 1]); small σ gives a
            code close to one-hot on the best-matching cell. Computed with a log-sum-exp, so it
            never underflows to NaN.
        """
        X = self._check_x(X)
        sigma = check_positive("sigma", sigma)
        z = -self._sqdist(X) / sigma
        z -= z.max(-1, keepdims=True)
        e = np.exp(z)
        return e / e.sum(-1, keepdims=True)

    def decode(self, Q) -> np.ndarray:
        """The expected prototype ``x̂ = Σ_i q_i k_i`` of codes ``Q`` (..., n_cells) → (..., dim).

        ``Q`` is a distribution over the cells (a softmax output); it is not renormalised.
        """
        Q = check_finite_array("Q", Q, dtype=float)
        if Q.ndim == 0 or Q.shape[-1] != self.n_cells:
            raise ValueError(
                f"Q must have shape (..., {self.n_cells}) (one weight per cell of this "
                f"{self.shape[0]}x{self.shape[1]} map), got shape {Q.shape}"
            )
        return Q @ self.prototypes

    def quantization_error(self, X) -> float:
        """Mean distance from each sample to its best-matching prototype."""
        X = self._check_x(X).reshape(-1, self.dim)
        if len(X) == 0:
            raise ValueError("X holds no samples")
        return float(np.sqrt(self._sqdist(X).min(-1)).mean())

    def topographic_error(self, X) -> float:
        """Share of samples whose two nearest cells are not lattice neighbours (8-neighbourhood)."""
        X = self._check_x(X).reshape(-1, self.dim)
        if self.n_cells < 2:
            return 0.0
        two = np.argsort(self._sqdist(X), axis=-1)[:, :2]
        gap = np.abs(self.lattice[two[:, 0]] - self.lattice[two[:, 1]]).max(-1)
        return float((gap > 1).mean())

    # ------------------------------------------------------------------ checkpoints
    def to_checkpoint(self):
        return (
            {"prototypes": self.prototypes, "lattice": self.lattice},
            {"shape": list(self.shape), "dim": self.dim, "n_fit_epochs": self.n_fit_epochs},
        )

    @classmethod
    def from_checkpoint(cls, arrays, meta):
        cls.check_checkpoint_class(meta)
        som = cls(tuple(meta["shape"]), int(meta["dim"]), rng=np.random.default_rng(0))
        if arrays["prototypes"].shape != som.prototypes.shape:
            raise ValueError(
                f"checkpoint prototypes have shape {arrays['prototypes'].shape}, a "
                f"{som.shape} map of dim {som.dim} needs {som.prototypes.shape}"
            )
        som.prototypes = np.array(arrays["prototypes"], dtype=float)
        som.n_fit_epochs = int(meta.get("n_fit_epochs", 0))
        return som

    def __repr__(self) -> str:
        return (
            f"KohonenMap({self.shape[0]}x{self.shape[1]} = {self.n_cells} cells, dim={self.dim}, "
            f"trained {self.n_fit_epochs} epochs)"
        )
