"""Principal component analysis of activity vectors (hidden, slow or PB units).

The data are centred and decomposed by the singular value decomposition
``X - mean = U S V^T``; the rows of ``V^T`` are the principal axes, ``S^2 / (n - 1)`` the
variances along them (the eigenvalues of the sample covariance). Each axis is given the sign
that makes its largest-magnitude loading positive, so that the same data always give the same
picture.

Unit activity usually comes as ``(batch, time, units)``; :func:`pca` flattens every leading
axis into samples and :meth:`PCA.transform` gives the projections back in the leading shape,
``(batch, time, k)``, ready to plot as trajectories in the plane of the first two components.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from seqbook.analysis._checks import as_samples, positive_int


def _flatten(X, name: str = "X") -> tuple[np.ndarray, tuple[int, ...]]:
    arr = np.asarray(X, dtype=float)
    if arr.ndim < 2:
        raise ValueError(
            f"{name} must have shape (n_samples, n_features) or (..., n_features), "
            f"got shape {arr.shape}"
        )
    lead = arr.shape[:-1]
    return as_samples(arr.reshape(-1, arr.shape[-1]), name), lead


@dataclass(frozen=True)
class PCA:
    """A fitted principal component analysis (made by :func:`pca`).

    Attributes
    ----------
    mean : ndarray, shape (n_features,)
    components : ndarray, shape (k, n_features)
        Orthonormal principal axes, by decreasing variance.
    explained_variance : ndarray, shape (k,)
        Sample variance along each axis (``ddof = 1``).
    explained_variance_ratio : ndarray, shape (k,)
        Each variance over the total variance of the data.
    """

    mean: np.ndarray
    components: np.ndarray
    explained_variance: np.ndarray
    explained_variance_ratio: np.ndarray

    @property
    def n_components(self) -> int:
        return self.components.shape[0]

    def transform(self, X) -> np.ndarray:
        """Project onto the principal axes.

        Parameters
        ----------
        X : array_like, shape (..., n_features)

        Returns
        -------
        ndarray, shape (..., k)
        """
        Z, lead = _flatten(X)
        if Z.shape[1] != self.mean.shape[0]:
            raise ValueError(
                f"X must have {self.mean.shape[0]} features (as fitted), got {Z.shape[1]}"
            )
        return ((Z - self.mean) @ self.components.T).reshape(*lead, self.n_components)

    def inverse_transform(self, Y) -> np.ndarray:
        """Map projections back to feature space (the best rank-``k`` reconstruction).

        Parameters
        ----------
        Y : array_like, shape (..., k)

        Returns
        -------
        ndarray, shape (..., n_features)
        """
        Z, lead = _flatten(Y, "Y")
        if Z.shape[1] != self.n_components:
            raise ValueError(f"Y must have {self.n_components} components, got {Z.shape[1]}")
        return (Z @ self.components + self.mean).reshape(*lead, self.mean.shape[0])

    def __repr__(self) -> str:
        r = np.array2string(self.explained_variance_ratio, precision=3, separator=", ")
        return (
            f"PCA(n_features={self.mean.shape[0]}, n_components={self.n_components}, "
            f"explained_variance_ratio={r})"
        )


def pca(X, n_components: int | None = None) -> PCA:
    """Fit a principal component analysis.

    Parameters
    ----------
    X : array_like, shape (n_samples, n_features) or (..., n_features)
        Leading axes (e.g. batch and time) are flattened into samples.
    n_components : int, optional
        Number of axes kept (default: ``min(n_samples - 1, n_features)``, all with variance).

    Returns
    -------
    PCA

    Examples
    --------
    Points on the line ``y = 2 x`` have one principal axis, along ``(1, 2) / sqrt(5)``:

    >>> import numpy as np
    >>> x = np.arange(5.0)
    >>> p = pca(np.stack([x, 2 * x], axis=1))
    >>> p.components[0].round(4), p.explained_variance_ratio.round(4)
    (array([0.4472, 0.8944]), array([1., 0.]))
    >>> p.explained_variance[0].round(4)  # var(x) + var(2x) = 2.5 + 10
    np.float64(12.5)
    """
    Z, _ = _flatten(X)
    n, d = Z.shape
    if n < 2:
        raise ValueError(f"X must hold at least 2 samples for a PCA, got {n}")
    k_max = min(n - 1, d)
    k = k_max if n_components is None else positive_int(n_components, "n_components")
    if k > k_max:
        raise ValueError(
            f"n_components must be <= min(n_samples - 1, n_features) = {k_max}, got {k}"
        )
    mean = Z.mean(axis=0)
    _, S, Vt = np.linalg.svd(Z - mean, full_matrices=False)
    Vt = Vt[:k]
    # fix the sign: the largest-magnitude loading of each axis is positive
    flip = np.sign(Vt[np.arange(k), np.argmax(np.abs(Vt), axis=1)])
    Vt = Vt * np.where(flip == 0, 1.0, flip)[:, None]
    var = S**2 / (n - 1)
    total = var.sum()
    ratio = var[:k] / total if total > 0 else np.zeros(k)
    return PCA(mean=mean, components=Vt, explained_variance=var[:k], explained_variance_ratio=ratio)


__all__ = ["PCA", "pca"]
