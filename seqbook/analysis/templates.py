"""Shapes compared by their geometry: arc-length resampling and a nearest-template classifier.

Two drawings of the digit 3 written at different speeds have different numbers of samples and
different spacings; resampled to ``n`` points equally spaced *along the path* they can be
compared point by point. The distance between two shapes is then the mean Euclidean distance of
corresponding points (in the data's units, e.g. cm: chapter 12's ``mean_shape_error``), and a
shape is classified by the nearest template (every training shape, or each class's mean shape).
This is the classifier Droniou, Ivaldi & Sigaud (2014) used to score generated digits; the
same code classifies the LASA handwriting shapes of chapter 13.

Optionally the shapes are normalised first: translated to their centroid (``"center"``) and
scaled to unit root-mean-square radius (``"center_scale"``), so that position and size do not
count.
"""

from __future__ import annotations

import numpy as np

from seqbook.analysis._checks import as_labels, positive_int

_NORMALIZE = ("none", "center", "center_scale")
_BLOCK = 1 << 22  # floats held at once in the pairwise point-distance array


def _as_path(path, name: str = "path") -> np.ndarray:
    arr = np.array(path, dtype=float)
    if arr.ndim != 2 or arr.shape[0] < 2 or arr.shape[1] < 1:
        raise ValueError(f"{name} must have shape (T, d) with T >= 2 points, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


def _as_paths(paths, name: str = "paths") -> list[np.ndarray]:
    """One path ``(T, d)``, a batch ``(B, T, d)`` or a list of ``(T_i, d)`` as a list of arrays."""
    if isinstance(paths, np.ndarray) and paths.ndim == 3:
        items = list(paths)
    elif isinstance(paths, np.ndarray) and paths.ndim == 2:
        raise ValueError(
            f"{name} must be a batch (B, T, d) or a list of (T_i, d) arrays; for one path of "
            f"shape {paths.shape} pass [path]"
        )
    else:
        items = list(paths)
    if not items:
        raise ValueError(f"{name} must hold at least one path")
    out = [_as_path(p, f"{name}[{i}]") for i, p in enumerate(items)]
    d = {p.shape[1] for p in out}
    if len(d) > 1:
        raise ValueError(f"every path in {name} must have the same dimension d, got {sorted(d)}")
    return out


def resample(path, n_points: int, *, arc_dims=None) -> np.ndarray:
    """Resample a path to ``n_points`` points equally spaced along its arc length.

    Parameters
    ----------
    path : array_like, shape (T, d)
        The points in order (repeated points, e.g. a pen at rest, are allowed).
    n_points : int
        At least 2; the first and last points are kept.
    arc_dims : sequence of int, optional
        Coordinates that measure the length (default: all). E.g. ``arc_dims=(0, 1)`` for a
        pen path ``(x, y, pen_up)`` whose third coordinate is interpolated but not measured.

    Returns
    -------
    ndarray, shape (n_points, d)

    Examples
    --------
    A line sampled unevenly becomes evenly spaced:

    >>> import numpy as np
    >>> resample([[0.0, 0.0], [0.1, 0.0], [4.0, 0.0]], 5)
    array([[0., 0.],
           [1., 0.],
           [2., 0.],
           [3., 0.],
           [4., 0.]])
    """
    p = _as_path(path)
    n_points = positive_int(n_points, "n_points", minimum=2)
    return _resample_batch(p[None], n_points, _arc_dims(arc_dims, p.shape[1]))[0]


def _arc_dims(arc_dims, d: int) -> np.ndarray:
    if arc_dims is None:
        return np.arange(d)
    dims = np.asarray(arc_dims, dtype=int).ravel()
    if dims.size == 0 or dims.min() < -d or dims.max() >= d:
        raise ValueError(
            f"arc_dims must index coordinates 0 .. {d - 1} of the path, got {arc_dims}"
        )
    return dims


def _resample_batch(P: np.ndarray, n_points: int, dims: np.ndarray) -> np.ndarray:
    """Resample equally long paths ``P`` of shape (B, T, d) at once: (B, n_points, d)."""
    B, T, _ = P.shape
    seg = np.linalg.norm(np.diff(P[:, :, dims], axis=1), axis=2)  # (B, T - 1)
    s = np.concatenate([np.zeros((B, 1)), np.cumsum(seg, axis=1)], axis=1)
    length = s[:, -1]
    if np.any(length <= 0):
        bad = np.flatnonzero(length <= 0)
        which = "path" if B == 1 else f"path(s) {bad.tolist()}"
        raise ValueError(f"{which} has zero length (all points coincide): nothing to resample")
    u = s / length[:, None]  # arc length as a fraction, 0 .. 1 along each path
    targets = np.linspace(0.0, 1.0, n_points)
    # one sorted search for all paths: path b's fractions are shifted to [2b, 2b + 1]
    offset = 2.0 * np.arange(B)
    j = np.searchsorted(
        (u + offset[:, None]).ravel(), (targets + offset[:, None]).ravel(), side="right"
    )
    j = np.clip(j.reshape(B, n_points) - 1 - T * np.arange(B)[:, None], 0, T - 2)
    # u[j] <= target < u[j + 1]: zero-length segments (repeated points) are never chosen,
    # except at the very end, where the weight is then 0 and the point the last one
    u0 = np.take_along_axis(u, j, axis=1)
    u1 = np.take_along_axis(u, j + 1, axis=1)
    den = u1 - u0
    w = np.where(den > 0, (targets[None] - u0) / np.where(den > 0, den, 1.0), 0.0)[..., None]
    p0 = np.take_along_axis(P, j[..., None], axis=1)
    p1 = np.take_along_axis(P, j[..., None] + 1, axis=1)
    return (1.0 - w) * p0 + w * p1


def resample_all(paths, n_points: int, *, arc_dims=None) -> np.ndarray:
    """:func:`resample` every path of a batch or list: shape ``(B, n_points, d)``.

    Parameters
    ----------
    paths : ndarray, shape (B, T, d), or list of array_like, shape (T_i, d)
        Paths of equal length are resampled together in one vectorised pass.
    n_points : int
    arc_dims : sequence of int, optional
        As :func:`resample`.

    Returns
    -------
    ndarray, shape (B, n_points, d)
    """
    items = _as_paths(paths)
    n_points = positive_int(n_points, "n_points", minimum=2)
    dims = _arc_dims(arc_dims, items[0].shape[1])
    out = np.empty((len(items), n_points, items[0].shape[1]))
    lengths = np.array([p.shape[0] for p in items])
    for T in np.unique(lengths):  # one batch per distinct length
        idx = np.flatnonzero(lengths == T)
        try:
            out[idx] = _resample_batch(np.stack([items[i] for i in idx]), n_points, dims)
        except ValueError:
            bad = [int(i) for i in idx if np.all(items[i] == items[i][:1])]
            raise ValueError(
                f"paths {bad} have zero length (all points coincide): nothing to resample"
            ) from None
    return out


def normalize(shapes, mode: str = "center_scale") -> np.ndarray:
    """Translate shapes to their centroid and (for ``"center_scale"``) scale to unit RMS radius.

    Parameters
    ----------
    shapes : array_like, shape (..., n_points, d)
    mode : {"none", "center", "center_scale"}

    Returns
    -------
    ndarray, same shape

    Examples
    --------
    >>> import numpy as np
    >>> normalize(np.array([[1.0, 1.0], [3.0, 1.0]]))
    array([[-1.,  0.],
           [ 1.,  0.]])
    """
    if mode not in _NORMALIZE:
        raise ValueError(f"mode must be one of {_NORMALIZE}, got {mode!r}")
    x = np.array(shapes, dtype=float)
    if x.ndim < 2:
        raise ValueError(f"shapes must have shape (..., n_points, d), got shape {x.shape}")
    if mode == "none":
        return x
    x = x - x.mean(axis=-2, keepdims=True)
    if mode == "center_scale":
        r = np.sqrt(np.mean(np.sum(x * x, axis=-1), axis=-1))[..., None, None]
        if np.any(r == 0):
            raise ValueError("a shape collapses to one point: it cannot be scaled")
        x = x / r
    return x


def pairwise_shape_distances(a, b) -> np.ndarray:
    """Mean point-to-point distance between every shape of ``a`` and every shape of ``b``.

    Parameters
    ----------
    a : array_like, shape (A, n_points, d)
    b : array_like, shape (K, n_points, d)
        Already resampled to the same ``n_points``.

    Returns
    -------
    ndarray, shape (A, K)
        ``D[i, j] = mean_m ||a[i, m] - b[j, m]||``.
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.ndim != 3 or b.ndim != 3 or a.shape[1:] != b.shape[1:]:
        raise ValueError(
            f"a and b must have shapes (A, n_points, d) and (K, n_points, d) with the same "
            f"n_points and d, got {a.shape} and {b.shape}"
        )
    A, n, d = a.shape
    K = b.shape[0]
    D = np.empty((A, K))
    rows = max(1, _BLOCK // max(1, K * n * d))
    for i in range(0, A, rows):
        diff = a[i : i + rows, None] - b[None]  # (rows, K, n, d)
        D[i : i + rows] = np.sqrt(np.sum(diff * diff, axis=-1)).mean(axis=-1)
    return D


def shape_distance(
    a, b, *, n_points: int = 100, normalize_mode: str = "none", arc_dims=None
) -> float:
    """Mean point-to-point distance of two paths after arc-length resampling.

    Parameters
    ----------
    a, b : array_like, shape (T_a, d) and (T_b, d)
    n_points : int
    normalize_mode : {"none", "center", "center_scale"}
    arc_dims : sequence of int, optional
        As :func:`resample`.

    Returns
    -------
    float
        In the paths' units when ``normalize_mode="none"``.

    Examples
    --------
    The same segment drawn at two speeds and moved by 3 units:

    >>> import numpy as np
    >>> t = np.linspace(0, 1, 50)
    >>> a = np.stack([t, 0 * t], axis=1)
    >>> b = np.stack([t**2, 0 * t + 3.0], axis=1)
    >>> round(shape_distance(a, b), 6), round(shape_distance(a, b, normalize_mode="center"), 6)
    (3.0, 0.0)
    """
    A = normalize(resample(a, n_points, arc_dims=arc_dims), normalize_mode)
    Bs = normalize(resample(b, n_points, arc_dims=arc_dims), normalize_mode)
    return float(pairwise_shape_distances(A[None], Bs[None])[0, 0])


class TemplateClassifier:
    """Nearest-template classification of paths resampled by arc length.

    Parameters
    ----------
    n_points : int
        Points per resampled shape.
    templates : {"all", "mean"}
        ``"all"``: every training shape is a template (1-nearest neighbour); ``"mean"``: one
        template per class, the mean of its resampled (and normalised) shapes.
    normalize_mode : {"none", "center", "center_scale"}
        Applied to every shape after resampling.
    arc_dims : sequence of int, optional
        As :func:`resample`.

    Attributes (after :meth:`fit`)
    ------------------------------
    classes : ndarray, shape (k,)
    templates_ : ndarray, shape (K, n_points, d)
    template_labels : ndarray, shape (K,)

    Examples
    --------
    A circle and a line, each drawn at another speed and place, are told apart:

    >>> import numpy as np
    >>> t = np.linspace(0, 1, 80)
    >>> circle = np.stack([np.cos(2 * np.pi * t), np.sin(2 * np.pi * t)], axis=1)
    >>> line = np.stack([2 * t - 1, 0 * t], axis=1)
    >>> clf = TemplateClassifier(n_points=40).fit([circle, line], ["O", "I"])
    >>> clf.predict([circle[::3] + 0.1, line**3]).tolist()
    ['O', 'I']
    """

    def __init__(
        self,
        n_points: int = 64,
        *,
        templates: str = "all",
        normalize_mode: str = "none",
        arc_dims=None,
    ):
        self.n_points = positive_int(n_points, "n_points", minimum=2)
        if templates not in ("all", "mean"):
            raise ValueError(f"templates must be 'all' or 'mean', got {templates!r}")
        if normalize_mode not in _NORMALIZE:
            raise ValueError(f"normalize_mode must be one of {_NORMALIZE}, got {normalize_mode!r}")
        self.templates, self.normalize_mode, self.arc_dims = templates, normalize_mode, arc_dims
        self.classes = None

    def __repr__(self) -> str:
        fitted = "unfitted" if self.classes is None else f"{len(self.template_labels)} templates"
        return (
            f"TemplateClassifier(n_points={self.n_points}, templates={self.templates!r}, "
            f"normalize_mode={self.normalize_mode!r}, {fitted})"
        )

    def _prepare(self, paths) -> np.ndarray:
        return normalize(
            resample_all(paths, self.n_points, arc_dims=self.arc_dims), self.normalize_mode
        )

    def fit(self, paths, labels) -> TemplateClassifier:
        """Build the templates from training paths (a list of ``(T_i, d)`` or ``(B, T, d)``)."""
        X = self._prepare(paths)
        classes, codes = as_labels(labels, X.shape[0], "labels")
        if self.templates == "mean":
            self.templates_ = np.stack([X[codes == c].mean(axis=0) for c in range(classes.size)])
            self.template_labels = classes
        else:
            self.templates_ = X
            self.template_labels = classes[codes]
        self.classes = classes
        return self

    def distances(self, paths) -> np.ndarray:
        """Distance of every path to every template, shape ``(B, K)``."""
        if self.classes is None:
            raise ValueError("the classifier is not fitted: call fit(paths, labels) first")
        X = self._prepare(paths)
        if X.shape[2] != self.templates_.shape[2]:
            raise ValueError(
                f"paths must have dimension d = {self.templates_.shape[2]} (as fitted), got {X.shape[2]}"
            )
        return pairwise_shape_distances(X, self.templates_)

    def predict(self, paths) -> np.ndarray:
        """Label of the nearest template of each path, shape ``(B,)``."""
        D = self.distances(paths)
        return self.template_labels[np.argmin(D, axis=1)]

    def score(self, paths, labels) -> float:
        """Recognition rate: the fraction of paths given their label."""
        pred = self.predict(paths)
        lab = np.asarray(labels)
        if lab.shape != pred.shape:
            raise ValueError(f"labels must have shape {pred.shape}, got {lab.shape}")
        return float(np.mean(pred == lab))


__all__ = [
    "TemplateClassifier",
    "normalize",
    "pairwise_shape_distances",
    "resample",
    "resample_all",
    "shape_distance",
]
