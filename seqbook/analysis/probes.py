"""Linear probes: can a linear read-out recover a label from activity vectors, on held-out data?

A probe asks whether some variable (a task, a verb, a goal) is *linearly decodable* from a
representation (PB vectors, slow units at a time step). It is fitted on one part of the data
and scored on the rest, so that a probe that merely memorises its training points does not
count. Two read-outs, both in closed form or with an exact gradient, numpy and scipy only:

- ``"logistic"``: multinomial logistic regression; minimises
  ``sum_i -log softmax(x_i W + b)[y_i] + (alpha / 2) ||W||^2`` with L-BFGS (the intercept is
  not penalised; ``alpha = 1 / C`` of scikit-learn's ``LogisticRegression``);
- ``"ridge"``: least squares on ``{-1, +1}`` one-hot targets,
  ``||Y - X W - b||^2 + alpha ||W||^2``, predicting the largest output (scikit-learn's
  ``RidgeClassifier``).

Features are standardised on the training part by default (``standardize=True``), so one
``alpha`` suits units of any scale. :func:`regression_probe` does the same for a continuous
target with ridge regression and reports the held-out ``R^2``.

Splits are stratified: every class with at least two samples has members on both sides. With
one split a class with a single sample stays in training; with ``n_folds`` every sample is held
out once, so a class with a single sample is always missed (its label was never trained on).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from seqbook.analysis._checks import (
    as_labels,
    as_samples,
    check_rng,
    nonnegative_float,
    positive_int,
)


def _ridge_solve(X: np.ndarray, Y: np.ndarray, alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """``argmin ||Y - X W - b||^2 + alpha ||W||^2``: ``(W (d, m), b (m,))``."""
    xm, ym = X.mean(axis=0), Y.mean(axis=0)
    Xc, Yc = X - xm, Y - ym
    d = X.shape[1]
    if alpha > 0:
        W = np.linalg.solve(Xc.T @ Xc + alpha * np.eye(d), Xc.T @ Yc)
    else:
        W = np.linalg.lstsq(Xc, Yc, rcond=None)[0]
    return W, ym - xm @ W


def _softmax(z: np.ndarray) -> np.ndarray:
    z = z - z.max(axis=1, keepdims=True)
    e = np.exp(z)
    return e / e.sum(axis=1, keepdims=True)


def _logistic_solve(
    X: np.ndarray, codes: np.ndarray, k: int, alpha: float
) -> tuple[np.ndarray, np.ndarray]:
    """Multinomial logistic regression with an L2 penalty on ``W``: ``(W (d, k), b (k,))``."""
    n, d = X.shape
    Y = np.zeros((n, k))
    Y[np.arange(n), codes] = 1.0

    def f(theta):
        W = theta[: d * k].reshape(d, k)
        b = theta[d * k :]
        Z = X @ W + b
        zmax = Z.max(axis=1, keepdims=True)
        lse = zmax[:, 0] + np.log(np.exp(Z - zmax).sum(axis=1))
        loss = np.sum(lse - Z[np.arange(n), codes]) + 0.5 * alpha * np.sum(W * W)
        G = _softmax(Z) - Y  # d loss / d Z
        gW = X.T @ G + alpha * W
        return loss, np.concatenate([gW.ravel(), G.sum(axis=0)])

    res = minimize(
        f,
        np.zeros(d * k + k),
        jac=True,
        method="L-BFGS-B",
        options={"maxiter": 2000, "gtol": 1e-9, "ftol": 1e-13},
    )
    return res.x[: d * k].reshape(d, k), res.x[d * k :]


class LinearProbe:
    """A linear classifier for probing representations.

    Parameters
    ----------
    kind : {"logistic", "ridge"}
    alpha : float
        L2 penalty (``> 0`` for ``"logistic"``, ``>= 0`` for ``"ridge"``).
    standardize : bool
        Scale every feature to zero mean and unit variance on the training data.

    Attributes (after :meth:`fit`)
    ------------------------------
    classes : ndarray, shape (k,)
    coef : ndarray, shape (n_features, k)
        On the standardised features when ``standardize=True``.
    intercept : ndarray, shape (k,)

    Examples
    --------
    >>> import numpy as np
    >>> X = np.array([[0.0, 0.0], [0.1, 0.2], [1.0, 1.0], [0.9, 1.1]])
    >>> probe = LinearProbe().fit(X, ["lift", "lift", "move", "move"])
    >>> probe.predict([[0.05, 0.1], [1.0, 0.9]]).tolist()
    ['lift', 'move']
    >>> probe.score(X, ["lift", "lift", "move", "move"])
    1.0
    """

    def __init__(self, kind: str = "logistic", alpha: float = 1.0, standardize: bool = True):
        if kind not in ("logistic", "ridge"):
            raise ValueError(f"kind must be 'logistic' or 'ridge', got {kind!r}")
        alpha = nonnegative_float(alpha, "alpha")
        if kind == "logistic" and alpha == 0:
            raise ValueError(
                "alpha must be > 0 for the logistic probe (without a penalty the weights of "
                "separable classes grow without bound)"
            )
        self.kind, self.alpha, self.standardize = kind, alpha, bool(standardize)
        self.classes = None

    def __repr__(self) -> str:
        fitted = "unfitted" if self.classes is None else f"classes={self.classes.tolist()}"
        return f"LinearProbe(kind={self.kind!r}, alpha={self.alpha:g}, {fitted})"

    def _features(self, X) -> np.ndarray:
        if self.classes is None:
            raise ValueError("the probe is not fitted: call fit(X, y) first")
        Z = as_samples(X, "X")
        if Z.shape[1] != self._mu.shape[0]:
            raise ValueError(
                f"X must have {self._mu.shape[0]} features (as fitted), got {Z.shape[1]}"
            )
        return (Z - self._mu) / self._sd

    def fit(self, X, y) -> LinearProbe:
        """Fit on ``X`` (shape ``(n_samples, n_features)``) and labels ``y`` (shape ``(n_samples,)``)."""
        X = as_samples(X, "X", min_samples=2)
        classes, codes = as_labels(y, X.shape[0], "y")
        if classes.size < 2:
            raise ValueError(f"y must hold at least 2 classes, got {classes.tolist()}")
        if self.standardize:
            self._mu, sd = X.mean(axis=0), X.std(axis=0)
            self._sd = np.where(sd > 0, sd, 1.0)
        else:
            self._mu, self._sd = np.zeros(X.shape[1]), np.ones(X.shape[1])
        Z = (X - self._mu) / self._sd
        k = classes.size
        if self.kind == "ridge":
            Y = -np.ones((Z.shape[0], k))
            Y[np.arange(Z.shape[0]), codes] = 1.0
            self.coef, self.intercept = _ridge_solve(Z, Y, self.alpha)
        else:
            self.coef, self.intercept = _logistic_solve(Z, codes, k, self.alpha)
        self.classes = classes
        return self

    def decision_function(self, X) -> np.ndarray:
        """Linear scores, shape ``(n_samples, k)``."""
        return self._features(X) @ self.coef + self.intercept

    def predict_proba(self, X) -> np.ndarray:
        """Class probabilities of the logistic probe, shape ``(n_samples, k)``."""
        if self.kind != "logistic":
            raise ValueError(
                "predict_proba needs kind='logistic' (a ridge probe has no probabilities)"
            )
        return _softmax(self.decision_function(X))

    def predict(self, X) -> np.ndarray:
        """Predicted labels, shape ``(n_samples,)``."""
        return self.classes[np.argmax(self.decision_function(X), axis=1)]

    def score(self, X, y) -> float:
        """Accuracy: the fraction of samples whose label is predicted."""
        yy = np.asarray(y)
        pred = self.predict(X)
        if yy.shape != pred.shape:
            raise ValueError(f"y must have shape {pred.shape}, got {yy.shape}")
        return float(np.mean(pred == yy))


def stratified_folds(labels, n_folds: int, *, rng: np.random.Generator) -> np.ndarray:
    """Assign every sample to one of ``n_folds`` folds, dealing each class out in turn.

    Parameters
    ----------
    labels : array_like, shape (n_samples,)
    n_folds : int
        At least 2.
    rng : numpy.random.Generator
        Shuffles the samples within each class.

    Returns
    -------
    ndarray of int, shape (n_samples,)
        Fold of each sample; each class is spread as evenly as its size allows.

    Examples
    --------
    >>> import numpy as np
    >>> f = stratified_folds(["a"] * 4 + ["b"] * 4, 2, rng=np.random.default_rng(0))
    >>> sorted(np.bincount(f[:4]).tolist()), sorted(np.bincount(f[4:]).tolist())
    ([2, 2], [2, 2])
    """
    check_rng(rng)
    n_folds = positive_int(n_folds, "n_folds", minimum=2)
    lab = np.asarray(labels)
    if lab.ndim != 1:
        raise ValueError(f"labels must have shape (n_samples,), got shape {lab.shape}")
    _, codes = np.unique(lab, return_inverse=True)
    fold = np.empty(lab.size, dtype=int)
    start = 0  # continue the deal across classes so that small classes fill different folds
    for c in range(codes.max() + 1):
        members = rng.permutation(np.flatnonzero(codes == c))
        fold[members] = (start + np.arange(members.size)) % n_folds
        start = (start + members.size) % n_folds
    return fold


def stratified_split(labels, test_fraction: float, *, rng: np.random.Generator):
    """Indices ``(train, test)`` with about ``test_fraction`` of every class held out.

    A class with ``m >= 2`` samples puts ``max(1, round(test_fraction * m))`` of them (at most
    ``m - 1``) in the test part; a class with one sample stays in training.

    Parameters
    ----------
    labels : array_like, shape (n_samples,)
    test_fraction : float
        In ``(0, 1)``.
    rng : numpy.random.Generator

    Returns
    -------
    train, test : ndarray of int
        Sorted, disjoint, together ``arange(n_samples)``.

    Examples
    --------
    >>> import numpy as np
    >>> train, test = stratified_split([0, 0, 0, 0, 1, 1, 1, 1], 0.25, rng=np.random.default_rng(1))
    >>> len(train), len(test)
    (6, 2)
    """
    check_rng(rng)
    tf = float(test_fraction)
    if not 0.0 < tf < 1.0:
        raise ValueError(f"test_fraction must be in (0, 1), got {test_fraction}")
    lab = np.asarray(labels)
    if lab.ndim != 1:
        raise ValueError(f"labels must have shape (n_samples,), got shape {lab.shape}")
    _, codes = np.unique(lab, return_inverse=True)
    test = []
    for c in range(codes.max() + 1):
        members = np.flatnonzero(codes == c)
        m = members.size
        if m < 2:
            continue
        n_test = min(m - 1, max(1, int(round(tf * m))))
        test.append(rng.choice(members, size=n_test, replace=False))
    test = np.sort(np.concatenate(test)) if test else np.zeros(0, dtype=int)
    train = np.setdiff1d(np.arange(lab.size), test)
    return train, test


@dataclass(frozen=True)
class ProbeResult:
    """Outcome of :func:`probe`.

    Attributes
    ----------
    test_accuracy : float
        Fraction of held-out samples classified correctly (pooled over folds).
    train_accuracy : float
        Mean accuracy on the training parts.
    chance : float
        Accuracy of always answering the most frequent class.
    n_test : int
        Number of held-out predictions.
    predicted : ndarray, shape (n_samples,)
        Held-out prediction of every tested sample (``None`` entries for untested ones).
    probe : LinearProbe
        Refitted on all the data (for plotting its decision regions).
    """

    test_accuracy: float
    train_accuracy: float
    chance: float
    n_test: int
    predicted: np.ndarray
    probe: LinearProbe


def probe(
    X,
    y,
    *,
    rng: np.random.Generator,
    kind: str = "logistic",
    alpha: float = 1.0,
    test_fraction: float = 0.25,
    n_folds: int | None = None,
    standardize: bool = True,
) -> ProbeResult:
    """Held-out accuracy of a linear probe that reads ``y`` from ``X``.

    Parameters
    ----------
    X : array_like, shape (n_samples, n_features)
        Representations (e.g. PB vectors, or slow units at one step of every sequence).
    y : array_like, shape (n_samples,)
        Labels to decode (integers or strings).
    rng : numpy.random.Generator
        Draws the split (or the folds).
    kind, alpha, standardize
        As :class:`LinearProbe`.
    test_fraction : float
        Held-out fraction of one stratified split (ignored when ``n_folds`` is given).
    n_folds : int, optional
        Stratified ``n_folds``-fold cross-validation instead of one split: every sample is held
        out once. ``n_folds = n_samples`` is leave-one-out (for small sets such as 18 PB vectors).

    Returns
    -------
    ProbeResult

    Examples
    --------
    Twelve points on either side of ``x_0 = 0``, labelled by their side:

    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> X = rng.uniform(-1, 1, size=(12, 2)) + np.repeat([[-2, 0], [2, 0]], 6, axis=0)
    >>> side = np.repeat(["left", "right"], 6)
    >>> probe(X, side, rng=rng, n_folds=4).test_accuracy
    1.0
    """
    X = as_samples(X, "X", min_samples=2)
    classes, codes = as_labels(y, X.shape[0], "y")
    if classes.size < 2:
        raise ValueError(f"y must hold at least 2 classes, got {classes.tolist()}")
    y = np.asarray(y)
    template = LinearProbe(kind=kind, alpha=alpha, standardize=standardize)
    if n_folds is None:
        train, test = stratified_split(y, test_fraction, rng=rng)
        splits = [(train, test)]
    else:
        n_folds = positive_int(n_folds, "n_folds", minimum=2)
        if n_folds > X.shape[0]:
            raise ValueError(f"n_folds must be <= n_samples = {X.shape[0]}, got {n_folds}")
        fold = stratified_folds(y, n_folds, rng=rng)
        splits = [(np.flatnonzero(fold != f), np.flatnonzero(fold == f)) for f in range(n_folds)]
    predicted = np.full(X.shape[0], None, dtype=object)
    train_acc = []
    for train, test in splits:
        if test.size == 0:
            continue
        if np.unique(codes[train]).size < 2:
            raise ValueError(
                "a training part holds a single class: use fewer folds or a smaller test_fraction"
            )
        p = LinearProbe(kind=kind, alpha=alpha, standardize=standardize).fit(X[train], y[train])
        predicted[test] = p.predict(X[test])
        train_acc.append(p.score(X[train], y[train]))
    tested = np.array([v is not None for v in predicted])
    if not tested.any():
        raise ValueError("no sample could be held out: every class has a single sample")
    correct = np.array([predicted[i] == y[i] for i in np.flatnonzero(tested)])
    return ProbeResult(
        test_accuracy=float(correct.mean()),
        train_accuracy=float(np.mean(train_acc)),
        chance=float(np.bincount(codes).max() / codes.size),
        n_test=int(tested.sum()),
        predicted=predicted,
        probe=template.fit(X, y),
    )


@dataclass(frozen=True)
class RegressionProbeResult:
    """Outcome of :func:`regression_probe`: held-out and training ``R^2``, the weights on all data."""

    test_r2: float
    train_r2: float
    coef: np.ndarray
    intercept: np.ndarray


def _r2(Y: np.ndarray, P: np.ndarray, mean: np.ndarray) -> float:
    ss_res = np.sum((Y - P) ** 2)
    ss_tot = np.sum((Y - mean) ** 2)
    return float(1.0 - ss_res / ss_tot) if ss_tot > 0 else float("nan")


def regression_probe(
    X,
    Y,
    *,
    rng: np.random.Generator,
    alpha: float = 1.0,
    n_folds: int = 5,
) -> RegressionProbeResult:
    """Held-out ``R^2`` of a ridge regression that reads a continuous ``Y`` from ``X``.

    Parameters
    ----------
    X : array_like, shape (n_samples, n_features)
    Y : array_like, shape (n_samples,) or (n_samples, n_targets)
    rng : numpy.random.Generator
        Draws the folds.
    alpha : float
        Ridge penalty ``alpha ||W||^2`` (on the raw features), ``>= 0``.
    n_folds : int
        Cross-validation folds (``>= 2``); every sample is predicted once, out of fold.

    Returns
    -------
    RegressionProbeResult
        ``test_r2 = 1 - sum (Y - Yhat_out_of_fold)^2 / sum (Y - mean Y)^2`` (pooled over all
        targets): 1 for a perfect linear read-out, about 0 or below for none.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(40, 3))
    >>> r = regression_probe(X, X @ [1.0, -2.0, 0.5] + 3.0, rng=rng, alpha=0.0)
    >>> round(r.test_r2, 6), r.coef.ravel().round(6).tolist()
    (1.0, [1.0, -2.0, 0.5])
    """
    check_rng(rng)
    X = as_samples(X, "X", min_samples=2)
    Yarr = np.array(Y, dtype=float)
    if Yarr.ndim == 1:
        Yarr = Yarr[:, None]
    if Yarr.ndim != 2 or Yarr.shape[0] != X.shape[0]:
        raise ValueError(
            f"Y must have shape ({X.shape[0]},) or ({X.shape[0]}, n_targets), got {np.shape(Y)}"
        )
    if not np.all(np.isfinite(Yarr)):
        raise ValueError("Y must be finite")
    alpha = nonnegative_float(alpha, "alpha")
    n_folds = positive_int(n_folds, "n_folds", minimum=2)
    n = X.shape[0]
    if n_folds > n:
        raise ValueError(f"n_folds must be <= n_samples = {n}, got {n_folds}")
    fold = rng.permutation(np.arange(n) % n_folds)
    P = np.empty_like(Yarr)
    train_r2 = []
    for f in range(n_folds):
        tr, te = fold != f, fold == f
        W, b = _ridge_solve(X[tr], Yarr[tr], alpha)
        P[te] = X[te] @ W + b
        train_r2.append(_r2(Yarr[tr], X[tr] @ W + b, Yarr[tr].mean(axis=0)))
    W, b = _ridge_solve(X, Yarr, alpha)
    return RegressionProbeResult(
        test_r2=_r2(Yarr, P, Yarr.mean(axis=0)),
        train_r2=float(np.mean(train_r2)),
        coef=W,
        intercept=b,
    )


__all__ = [
    "LinearProbe",
    "ProbeResult",
    "RegressionProbeResult",
    "probe",
    "regression_probe",
    "stratified_folds",
    "stratified_split",
]
