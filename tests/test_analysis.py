"""Known-answer tests of seqbook.analysis (scikit-learn, where installed, as a second reference)."""

from __future__ import annotations

import doctest

import numpy as np
import pytest
from scipy.signal import lfilter

import seqbook.analysis as an
from seqbook.analysis import (
    clustering,
    components,
    periodicity,
    probes,
    segments,
    templates,
    timescales,
)

MODULES = [clustering, components, periodicity, probes, segments, templates, timescales]


@pytest.mark.parametrize("module", MODULES, ids=lambda m: m.__name__.rsplit(".", 1)[-1])
def test_docstring_examples_run(module):
    res = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert res.attempted > 0 and res.failed == 0


def _ar1(phi: float, B: int, T: int, rng) -> np.ndarray:
    """AR(1) ``x_{t+1} = phi x_t + e_t`` started in its stationary law, shape (B, T)."""
    e = rng.normal(size=(B, T))
    e[:, 0] /= np.sqrt(1 - phi**2)
    return lfilter([1.0], [1.0, -phi], e, axis=1)


# ----------------------------------------------------------------------------- silhouette


def test_silhouette_hand_computed():
    X = np.array([[0.0], [1.0], [10.0], [11.0]])
    s = an.silhouette_samples(X, [0, 0, 1, 1])
    np.testing.assert_allclose(s, [9.5 / 10.5, 8.5 / 9.5, 8.5 / 9.5, 9.5 / 10.5], rtol=1e-12)
    # a wrong labelling: each point's "own" cluster is the far one
    s_bad = an.silhouette_samples(X, [0, 1, 1, 0])
    # point 0: a = d(0, 11) = 11, b = mean(d(0,1), d(0,10)) = 5.5 -> (5.5 - 11) / 11
    assert s_bad[0] == pytest.approx(-0.5)


def test_silhouette_well_separated_clusters_near_one_and_mixed_labels_near_zero():
    rng = np.random.default_rng(0)
    centres = np.array([[0.0, 0.0], [20.0, 0.0], [0.0, 20.0]])
    labels = np.repeat([0, 1, 2], 50)
    X = centres[labels] + rng.normal(size=(150, 2))
    assert an.silhouette_score(X, labels) > 0.9
    shuffled = rng.permutation(labels)
    assert abs(an.silhouette_score(X, shuffled)) < 0.1


def test_silhouette_singleton_zero_precomputed_and_blocks(monkeypatch):
    rng = np.random.default_rng(1)
    X = rng.normal(size=(30, 4))
    labels = np.r_[np.zeros(14, int), np.ones(15, int), [2]]
    s = an.silhouette_samples(X, labels)
    assert s[-1] == 0.0
    D = np.sqrt(((X[:, None] - X[None]) ** 2).sum(-1))
    np.testing.assert_allclose(
        an.silhouette_samples(D, labels, metric="precomputed"), s, atol=1e-12
    )
    monkeypatch.setattr(clustering, "_BLOCK", 7 * 30)  # blocks of 7 rows give the same answer
    np.testing.assert_allclose(an.silhouette_samples(X, labels), s, atol=1e-12)
    # string labels are clusters too
    names = np.array(["a", "b", "c"])[labels]
    np.testing.assert_allclose(an.silhouette_samples(X, names), s, atol=1e-12)


def test_silhouette_matches_sklearn():
    metrics = pytest.importorskip("sklearn.metrics")
    rng = np.random.default_rng(2)
    X = rng.normal(size=(200, 5)) + np.repeat(rng.normal(scale=2, size=(4, 5)), 50, axis=0)
    labels = np.repeat(np.arange(4), 50)
    np.testing.assert_allclose(
        an.silhouette_samples(X, labels), metrics.silhouette_samples(X, labels), atol=1e-10
    )


def test_silhouette_bad_input():
    X = np.zeros((4, 2))
    with pytest.raises(ValueError, match=r"shape \(4,\)"):
        an.silhouette_score(X, [0, 1, 1])
    with pytest.raises(ValueError, match="between 2 and"):
        an.silhouette_score(X, [0, 0, 0, 0])
    with pytest.raises(ValueError, match="between 2 and"):
        an.silhouette_score(X, [0, 1, 2, 3])
    with pytest.raises(ValueError, match="finite"):
        an.silhouette_score([[0.0], [np.nan], [1.0]], [0, 0, 1])
    with pytest.raises(ValueError, match="square distance matrix"):
        an.silhouette_score(np.zeros((4, 3)), [0, 0, 1, 1], metric="precomputed")
    with pytest.raises(ValueError, match="symmetric"):
        an.silhouette_score(np.ones((3, 3)), [0, 0, 1], metric="precomputed")
    with pytest.raises(ValueError, match="metric must be"):
        an.silhouette_score(X, [0, 0, 1, 1], metric="cosine")


def test_purity_known_counts():
    prim = np.repeat(["reach", "grasp", "lift"], [10, 5, 5])
    gate = np.r_[[0] * 8 + [1] * 2, [1] * 5, [2] * 4 + [0]]
    r = an.purity(prim, gate)
    assert r.overall == pytest.approx((8 + 5 + 4) / 20)
    assert r.per_label == {"grasp": 1.0, "lift": 0.8, "reach": 0.8}
    assert r.usual == {"grasp": 1, "lift": 2, "reach": 0}
    # one gate for everything is "pure" per primitive, but not the other way round
    assert an.purity(prim, np.zeros(20, int)).overall == 1.0
    assert an.purity(np.zeros(20, int), prim).overall == 0.5
    with pytest.raises(ValueError, match=r"assignments must have shape \(20,\)"):
        an.purity(prim, gate[:5])


# ----------------------------------------------------------------------------- PCA


def test_pca_known_covariance():
    rng = np.random.default_rng(3)
    R = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    var = np.array([9.0, 4.0, 1.0])
    X = rng.normal(size=(40000, 3)) * np.sqrt(var) @ R.T + [1.0, -2.0, 3.0]
    p = an.pca(X)
    np.testing.assert_allclose(p.explained_variance, var, rtol=0.03)
    np.testing.assert_allclose(np.abs(np.sum(p.components * R.T, axis=1)), 1.0, atol=0.01)
    np.testing.assert_allclose(p.mean, [1.0, -2.0, 3.0], atol=0.05)
    # exactly the eigen-decomposition of the sample covariance
    w, V = np.linalg.eigh(np.cov(X.T))
    np.testing.assert_allclose(p.explained_variance, w[::-1], rtol=1e-10)
    np.testing.assert_allclose(np.abs(p.components @ V[:, ::-1]), np.eye(3), atol=1e-8)
    assert p.explained_variance_ratio.sum() == pytest.approx(1.0)


def test_pca_leading_axes_sign_and_round_trip():
    rng = np.random.default_rng(4)
    H = rng.normal(size=(3, 50, 6))  # (batch, time, units)
    p = an.pca(H, n_components=6)
    Y = p.transform(H)
    assert Y.shape == (3, 50, 6)
    np.testing.assert_allclose(p.inverse_transform(Y), H, atol=1e-10)
    # orthonormal axes, projections uncorrelated with the stated variances
    np.testing.assert_allclose(p.components @ p.components.T, np.eye(6), atol=1e-12)
    np.testing.assert_allclose(
        np.cov(Y.reshape(-1, 6).T), np.diag(p.explained_variance), atol=1e-10
    )
    # sign convention: the largest loading of each axis is positive, also for -H's axes
    big = p.components[np.arange(6), np.argmax(np.abs(p.components), axis=1)]
    assert np.all(big > 0)
    np.testing.assert_allclose(an.pca(-H, 6).components, p.components, atol=1e-10)
    assert "n_components=2" in repr(an.pca(H, 2))


def test_pca_matches_sklearn():
    decomposition = pytest.importorskip("sklearn.decomposition")
    rng = np.random.default_rng(5)
    X = rng.normal(size=(100, 8)) @ rng.normal(size=(8, 8))
    ours = an.pca(X, 3)
    ref = decomposition.PCA(n_components=3, svd_solver="full").fit(X)
    np.testing.assert_allclose(ours.explained_variance, ref.explained_variance_, rtol=1e-10)
    np.testing.assert_allclose(
        ours.explained_variance_ratio, ref.explained_variance_ratio_, rtol=1e-10
    )
    np.testing.assert_allclose(np.abs(ours.components), np.abs(ref.components_), atol=1e-10)


def test_pca_bad_input():
    with pytest.raises(ValueError, match="at least 2 samples"):
        an.pca(np.zeros((1, 3)))
    with pytest.raises(ValueError, match="n_components must be <="):
        an.pca(np.zeros((5, 3)), 4)
    with pytest.raises(ValueError, match=r"\(n_samples, n_features\)"):
        an.pca(np.zeros(5))
    with pytest.raises(TypeError, match="integer"):
        an.pca(np.zeros((5, 3)), 1.5)
    p = an.pca(np.random.default_rng(0).normal(size=(5, 3)))
    with pytest.raises(ValueError, match="3 features"):
        p.transform(np.zeros((2, 4)))


# ----------------------------------------------------------------------------- probes


def _blobs(rng, n_per=40, k=3, d=4, spread=6.0):
    centres = rng.normal(scale=spread, size=(k, d))
    y = np.repeat(np.arange(k), n_per)
    return centres[y] + rng.normal(size=(k * n_per, d)), y


@pytest.mark.parametrize("kind", ["logistic", "ridge"])
def test_probe_separable_and_random_labels(kind):
    rng = np.random.default_rng(6)
    X, y = _blobs(rng)
    r = an.probe(X, y, rng=rng, kind=kind)
    assert r.test_accuracy == 1.0 and r.train_accuracy == 1.0 and r.n_test == 30
    assert r.chance == pytest.approx(1 / 3)
    # labels unrelated to X: held-out accuracy near chance (1/3; 5-fold over 300 points)
    Xr = rng.normal(size=(300, 4))
    yr = rng.integers(0, 3, 300)
    rr = an.probe(Xr, yr, rng=rng, kind=kind, n_folds=5)
    assert rr.n_test == 300 and abs(rr.test_accuracy - 1 / 3) < 0.1


def test_probe_leave_one_out_and_string_labels():
    rng = np.random.default_rng(7)
    y = np.repeat([0, 1, 2], 6)
    X = np.array([[0.0, 0.0], [8.0, 0.0], [0.0, 8.0]])[y] + rng.normal(size=(18, 2))
    names = np.array(["point", "push", "hit"])[y]
    r = an.probe(X, names, rng=rng, n_folds=18)
    assert r.n_test == 18 and r.test_accuracy == 1.0
    assert set(r.predicted.tolist()) == {"point", "push", "hit"}
    assert r.probe.predict(X).tolist() == names.tolist()


def test_ridge_probe_is_the_closed_form():
    rng = np.random.default_rng(8)
    X, y = _blobs(rng, k=3, d=3, spread=1.0)
    alpha = 2.5
    p = an.LinearProbe(kind="ridge", alpha=alpha, standardize=False).fit(X, y)
    Y = -np.ones((X.shape[0], 3))
    Y[np.arange(X.shape[0]), y] = 1.0
    # augmented normal equations with an unpenalised intercept
    A = np.c_[X, np.ones(len(X))]
    P = alpha * np.diag([1.0, 1.0, 1.0, 0.0])
    Wb = np.linalg.solve(A.T @ A + P, A.T @ Y)
    np.testing.assert_allclose(p.coef, Wb[:3], atol=1e-10)
    np.testing.assert_allclose(p.intercept, Wb[3], atol=1e-10)


def test_logistic_probe_is_a_stationary_point():
    rng = np.random.default_rng(9)
    X, y = _blobs(rng, k=3, d=3, spread=1.0)
    alpha = 0.7
    p = an.LinearProbe(kind="logistic", alpha=alpha, standardize=False).fit(X, y)
    P = p.predict_proba(X)
    Y = np.eye(3)[y]
    gW = X.T @ (P - Y) + alpha * p.coef
    gb = (P - Y).sum(axis=0)
    assert np.max(np.abs(gW)) < 1e-5 and np.max(np.abs(gb)) < 1e-5
    np.testing.assert_allclose(P.sum(axis=1), 1.0)


def test_probes_match_sklearn():
    lm = pytest.importorskip("sklearn.linear_model")
    rng = np.random.default_rng(10)
    X, y = _blobs(rng, k=3, d=3, spread=1.0)
    ours = an.LinearProbe(kind="logistic", alpha=0.5, standardize=False).fit(X, y)
    ref = lm.LogisticRegression(C=2.0, tol=1e-12, max_iter=10000).fit(X, y)
    np.testing.assert_allclose(ours.predict_proba(X), ref.predict_proba(X), atol=1e-5)
    ours_r = an.LinearProbe(kind="ridge", alpha=3.0, standardize=False).fit(X, y)
    ref_r = lm.RidgeClassifier(alpha=3.0).fit(X, y)
    np.testing.assert_allclose(ours_r.decision_function(X), ref_r.decision_function(X), atol=1e-8)
    Yc = X @ rng.normal(size=(3, 2)) + rng.normal(size=(len(X), 2))
    reg = an.regression_probe(X, Yc, rng=rng, alpha=1.5)
    ref_reg = lm.Ridge(alpha=1.5).fit(X, Yc)
    np.testing.assert_allclose(reg.coef, ref_reg.coef_.T, atol=1e-10)


def test_regression_probe_noise_level():
    rng = np.random.default_rng(11)
    X = rng.normal(size=(2000, 3))
    signal = X @ [1.0, 1.0, 1.0]  # variance 3
    Y = signal + rng.normal(size=2000)  # noise variance 1 -> R^2 = 3/4
    r = an.regression_probe(X, Y, rng=rng, alpha=0.0)
    assert r.test_r2 == pytest.approx(0.75, abs=0.03)
    assert r.train_r2 >= r.test_r2 - 0.01


def test_splits_are_stratified():
    rng = np.random.default_rng(12)
    y = np.repeat([0, 1, 2], [10, 4, 1])
    train, test = an.stratified_split(y, 0.3, rng=rng)
    assert np.bincount(y[test], minlength=3).tolist() == [3, 1, 0]
    assert sorted(np.r_[train, test].tolist()) == list(range(15))
    f = an.stratified_folds(y, 3, rng=rng)
    for c in range(3):
        counts = np.bincount(f[y == c], minlength=3)
        assert counts.max() - counts.min() <= 1


def test_probe_bad_input():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(10, 2))
    y = np.repeat([0, 1], 5)
    with pytest.raises(ValueError, match="alpha must be > 0"):
        an.LinearProbe(alpha=0.0)
    with pytest.raises(ValueError, match="kind must be"):
        an.LinearProbe(kind="svm")
    with pytest.raises(ValueError, match="at least 2 classes"):
        an.probe(X, np.zeros(10), rng=rng)
    with pytest.raises(ValueError, match=r"shape \(10,\)"):
        an.probe(X, y[:9], rng=rng)
    with pytest.raises(TypeError, match="numpy.random.Generator"):
        an.probe(X, y, rng=0)
    with pytest.raises(ValueError, match="test_fraction"):
        an.probe(X, y, rng=rng, test_fraction=1.0)
    with pytest.raises(ValueError, match="n_folds must be <="):
        an.probe(X, y, rng=rng, n_folds=11)
    with pytest.raises(ValueError, match="not fitted"):
        an.LinearProbe().predict(X)
    with pytest.raises(ValueError, match="predict_proba needs"):
        an.LinearProbe(kind="ridge").fit(X, y).predict_proba(X)
    with pytest.raises(ValueError, match="2 features"):
        an.LinearProbe().fit(X, y).predict(np.zeros((1, 3)))


# ----------------------------------------------------------------------------- timescales


def test_autocorrelation_direct_formula():
    rng = np.random.default_rng(13)
    x = rng.normal(size=(2, 30, 3))
    rho = an.autocorrelation(x, max_lag=5)
    z = x - x.mean(axis=1, keepdims=True)
    T = 30
    c = np.array(
        [
            [np.sum(z[:, : T - k, j] * z[:, k:, j]) / (2 * (T - k)) for j in range(3)]
            for k in range(6)
        ]
    )
    np.testing.assert_allclose(rho, c / c[0], atol=1e-12)
    # blocks of one sequence and one unit pool to the same numbers
    full = an.autocorrelation(x, max_lag=5)
    old = timescales._BLOCK
    try:
        timescales._BLOCK = 64  # the padded length: one (sequence, unit) pair per block
        np.testing.assert_allclose(an.autocorrelation(x, max_lag=5), full, atol=1e-12)
    finally:
        timescales._BLOCK = old
    # one unit given as (T,) equals the same unit in a (T, n) array
    np.testing.assert_allclose(
        an.autocorrelation(x[0, :, 1]), an.autocorrelation(x[0])[:, 1], atol=1e-12
    )


@pytest.mark.parametrize("phi", [0.5, 0.9, 0.98])
def test_autocorrelation_time_of_ar1(phi):
    rng = np.random.default_rng(14)
    x = _ar1(phi, B=40, T=20000, rng=rng)[:, :, None]
    tau_e = an.autocorrelation_time(x)[0]
    tau_int = an.autocorrelation_time(x, method="integrated")[0]
    assert tau_e == pytest.approx(-1.0 / np.log(phi), rel=0.04)
    assert tau_int == pytest.approx((1 + phi) / (1 - phi), rel=0.06)
    rho = an.autocorrelation(x, max_lag=3)[:, 0]
    np.testing.assert_allclose(rho, phi ** np.arange(4), atol=0.01)


def test_autocorrelation_time_reads_a_leaky_units_tau():
    # u_{t+1} = (1 - 1/tau) u_t + (1/tau) input_t, for a slow and a fast unit
    rng = np.random.default_rng(15)
    taus = np.array([70.0, 5.0])
    inp = rng.normal(size=(20, 20000, 2))
    u = np.stack(
        [
            lfilter([1 / tau], [1.0, -(1 - 1 / tau)], inp[:, :, j], axis=1)
            for j, tau in enumerate(taus)
        ],
        axis=2,
    )
    tau_e = an.autocorrelation_time(u[:, 2000:])
    np.testing.assert_allclose(tau_e, -1.0 / np.log(1 - 1 / taus), rtol=0.06)
    assert an.timescale_ratio(u[:, 2000:, :1], u[:, 2000:, 1:]) == pytest.approx(
        np.log(1 - 1 / 5) / np.log(1 - 1 / 70), rel=0.08
    )


def test_autocorrelation_time_constant_and_undecayed_units():
    t = np.arange(200.0)
    x = np.stack([np.ones(200), t, np.sin(t / 3)], axis=1)
    tau = an.autocorrelation_time(x, max_lag=20)
    assert np.isnan(tau[0]) and np.isinf(tau[1]) and np.isfinite(tau[2])
    with pytest.raises(ValueError, match="at least one unit whose activity varies"):
        an.timescale_ratio(np.ones(50), np.sin(t[:50]))


def test_autocorrelation_bad_input():
    with pytest.raises(ValueError, match=r"\(B, T, n_units\)"):
        an.autocorrelation(np.zeros((2, 3, 4, 5)))
    with pytest.raises(ValueError, match="at least 3 time steps"):
        an.autocorrelation(np.zeros(2))
    with pytest.raises(ValueError, match="max_lag must be <="):
        an.autocorrelation(np.zeros(10), max_lag=10)
    with pytest.raises(ValueError, match="finite"):
        an.autocorrelation_time(np.array([0.0, np.nan, 1.0, 2.0]))
    with pytest.raises(ValueError, match="method must be"):
        an.autocorrelation_time(np.arange(10.0), method="fit")


# ----------------------------------------------------------------------------- periodicity


def test_find_period_known_sequences():
    r = an.find_period("ABCDABCDABCDABCD")
    assert (r.period, r.fraction, r.onset, r.tail_fraction) == (4, 1.0, 0, 1.0)
    # multiples of the period score as well but are not chosen
    assert r.fractions[7] == 1.0 and r.fractions[:3].max() < 0.5
    # a transient of 3 steps, then period 3
    r = an.find_period([9, 9, 9] + [1, 2, 3] * 10)
    assert (r.period, r.onset, r.cycle) == (3, 3, [1, 2, 3])
    assert r.fraction == pytest.approx(27 / 30)
    # labels, integers and characters give the same answer
    s = np.array(["L", "C", "R", "C"] * 8)
    ints = np.array([0, 1, 2, 1] * 8)
    assert (
        an.find_period(s).period
        == an.find_period(ints).period
        == an.find_period("".join(s)).period
        == 4
    )


def test_find_period_one_glitch_and_tol():
    s = np.array([0, 1] * 50)
    s[61] = 0  # one wrong symbol: two mismatching pairs (59, 61) and (61, 63) for p = 2
    r = an.find_period(s)
    assert r.period == 2 and r.fraction == pytest.approx(1 - 2 / 98)
    assert r.onset == 62  # exact from the step after the glitch
    assert not an.is_periodic(s, min_fraction=1.0) and an.is_periodic(s, min_fraction=0.95)
    # without a tolerance a multiple wins: p = 40 compares the glitch with one partner only
    r0 = an.find_period(s, tol=0.0)
    assert r0.period == 40 and r0.fraction == pytest.approx(1 - 1 / 60)


def test_find_period_random_sequences_and_batch():
    rng = np.random.default_rng(16)
    B, T, k = 50, 300, 3
    s = rng.integers(0, k, size=(B, T))
    r = an.find_period(s)
    assert r.period.shape == (B,) and r.fractions.shape == (B, 150)
    # fraction(p) of independent uniform symbols is 1/k for every p
    assert abs(r.fractions.mean() - 1 / k) < 0.01
    assert not an.is_periodic(s).any()
    # a batch equals sequence-by-sequence
    periodic = np.tile([0, 2, 1, 1, 2], 60)
    batch = np.stack([periodic, s[0]])
    rb = an.find_period(batch)
    assert rb.period[0] == 5 and rb.fraction[0] == 1.0 and rb.cycle[0] == [0, 2, 1, 1, 2]
    assert rb.period[1] == an.find_period(s[0]).period
    np.testing.assert_array_equal(an.is_periodic(batch), [True, False])


def test_find_period_blocks(monkeypatch):
    rng = np.random.default_rng(17)
    s = rng.integers(0, 2, size=(3, 40))
    full = an.find_period(s)
    monkeypatch.setattr(periodicity, "_BLOCK", 200)  # one period per block
    part = an.find_period(s)
    np.testing.assert_array_equal(full.fractions, part.fractions)
    np.testing.assert_array_equal(full.onset, part.onset)


def test_periodicity_bad_input():
    with pytest.raises(ValueError, match="T >= 2"):
        an.find_period([1])
    with pytest.raises(ValueError, match=r"max_period must be <= T // min_repeats = 5"):
        an.find_period(np.zeros(10, int), max_period=6)
    with pytest.raises(ValueError, match="min_repeats"):
        an.find_period(np.zeros(10, int), min_repeats=1)
    with pytest.raises(ValueError, match="NaN"):
        an.find_period([0.0, np.nan, 1.0])
    with pytest.raises(ValueError, match="min_fraction"):
        an.is_periodic("ABAB", min_fraction=0.0)


# ----------------------------------------------------------------------------- templates


def test_resample_equal_arc_length_on_a_circle():
    theta = np.sort(np.random.default_rng(18).uniform(0, 2 * np.pi, 3000))
    theta = np.r_[0.0, theta, 2 * np.pi]
    circle = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    r = an.resample(circle, 25)
    np.testing.assert_allclose(np.linalg.norm(r, axis=1), 1.0, atol=1e-4)
    ang = np.unwrap(np.arctan2(r[:, 1], r[:, 0]))
    np.testing.assert_allclose(np.diff(ang), 2 * np.pi / 24, atol=1e-3)
    np.testing.assert_allclose(r[[0, -1]], circle[[0, -1]])


def test_resample_square_corners_repeats_and_pen_coordinate():
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]], float)
    r = an.resample(np.repeat(sq, 3, axis=0), 9)  # repeated points are harmless
    expected = np.array(
        [[0, 0], [0.5, 0], [1, 0], [1, 0.5], [1, 1], [0.5, 1], [0, 1], [0, 0.5], [0, 0]]
    )
    np.testing.assert_allclose(r, expected, atol=1e-12)
    pen = np.array([[0, 0, 0], [2, 0, 0], [2, 0, 1], [4, 0, 1]], float)  # lift in place
    r = an.resample(pen, 5, arc_dims=(0, 1))
    np.testing.assert_allclose(r[:, 0], [0, 1, 2, 3, 4])
    assert r[0, 2] == 0 and r[-1, 2] == 1
    assert an.resample_all([sq, sq[::-1]], 9).shape == (2, 9, 2)


def test_resample_batch_equals_one_by_one():
    rng = np.random.default_rng(20)
    batch = rng.normal(size=(40, 30, 3)).cumsum(axis=1)
    batch[:, 10:13] = batch[:, 10:11]  # a pen at rest for a few steps
    batch[:, -2:] = batch[:, -3:-2]  # and at the end
    together = an.resample_all(batch, 17, arc_dims=(0, 1))
    one_by_one = np.stack([an.resample(p, 17, arc_dims=(0, 1)) for p in batch])
    np.testing.assert_allclose(together, one_by_one, atol=1e-10)
    # ragged lists mix lengths; each path keeps its first and last point
    ragged = [batch[0], batch[1, :20], batch[2, :25]]
    r = an.resample_all(ragged, 9)
    np.testing.assert_allclose(r[:, 0], [p[0] for p in ragged])
    np.testing.assert_allclose(r[:, -1], [p[-1] for p in ragged])
    dead = batch.copy()
    dead[3] = 1.0
    with pytest.raises(ValueError, match=r"paths \[3\] have zero length"):
        an.resample_all(dead, 9)


def test_shape_distance_known_offsets_and_normalisation():
    t = np.linspace(0, 1, 60)
    a = np.stack([np.cos(2 * np.pi * t), np.sin(2 * np.pi * t)], axis=1)
    assert an.shape_distance(a, a + [3.0, 4.0]) == pytest.approx(5.0)
    assert an.shape_distance(a, a + [3.0, 4.0], normalize_mode="center") == pytest.approx(
        0, abs=1e-12
    )
    assert an.shape_distance(a, 2 * a) == pytest.approx(1.0, abs=1e-3)  # radius 1 vs 2
    assert an.shape_distance(a, 2 * a, normalize_mode="center_scale") == pytest.approx(0, abs=1e-12)
    D = an.pairwise_shape_distances(an.resample_all([a, a + 1], 30), an.resample_all([a], 30))
    np.testing.assert_allclose(D[:, 0], [0.0, np.sqrt(2)], atol=1e-12)


def _shape(kind: str, rng, n: int) -> np.ndarray:
    """A noisy drawing of a shape at a random speed, place and sample count."""
    s = np.sort(rng.uniform(0, 1, n)) ** rng.uniform(0.5, 2)  # uneven speed
    s = np.r_[0.0, s, 1.0]
    if kind == "circle":
        p = np.stack([np.cos(2 * np.pi * s), np.sin(2 * np.pi * s)], axis=1)
    elif kind == "line":
        p = np.stack([2 * s - 1, 0.3 * s], axis=1)
    elif kind == "vee":
        p = np.stack([2 * s - 1, np.abs(2 * s - 1)], axis=1)
    else:  # "zig": a z
        p = an.resample(np.array([[-1, 1], [1, 1], [-1, -1], [1, -1]], float), 200)
        p = p[np.clip((s * 199).astype(int), 0, 199)]
    return p + rng.normal(scale=0.05, size=p.shape) + rng.normal(scale=0.3, size=2)


@pytest.mark.parametrize("templates_kind", ["all", "mean"])
def test_template_classifier_recognises_shapes(templates_kind):
    rng = np.random.default_rng(19)
    kinds = ["circle", "line", "vee", "zig"]
    train = [_shape(k, rng, int(rng.integers(40, 120))) for k in kinds for _ in range(5)]
    train_y = np.repeat(kinds, 5)
    test = [_shape(k, rng, int(rng.integers(40, 120))) for k in kinds for _ in range(10)]
    test_y = np.repeat(kinds, 10)
    clf = an.TemplateClassifier(32, templates=templates_kind, normalize_mode="center")
    clf.fit(train, train_y)
    assert clf.score(test, test_y) == 1.0
    assert clf.templates_.shape == ((20 if templates_kind == "all" else 4), 32, 2)
    D = clf.distances(test)
    assert D.shape == (40, len(clf.template_labels))
    np.testing.assert_array_equal(clf.template_labels[D.argmin(axis=1)], test_y)


def test_templates_bad_input():
    with pytest.raises(ValueError, match="zero length"):
        an.resample(np.ones((5, 2)), 10)
    with pytest.raises(ValueError, match=r"\(T, d\) with T >= 2"):
        an.resample(np.zeros((1, 2)), 10)
    with pytest.raises(ValueError, match="arc_dims"):
        an.resample(np.eye(3), 4, arc_dims=(5,))
    with pytest.raises(ValueError, match="pass \\[path\\]"):
        an.resample_all(np.eye(3), 4)
    with pytest.raises(ValueError, match="same dimension"):
        an.resample_all([np.eye(2), np.eye(3)], 4)
    with pytest.raises(ValueError, match="not fitted"):
        an.TemplateClassifier().predict([np.eye(2)])
    with pytest.raises(ValueError, match="templates must be"):
        an.TemplateClassifier(templates="median")
    with pytest.raises(ValueError, match="dimension d = 2"):
        an.TemplateClassifier(8).fit([np.eye(2)], ["a"]).predict([np.eye(3)])


def test_label_runs():
    assert an.label_runs([0, 0, 1, 0]) == [(0, 2, 0), (2, 3, 1), (3, 4, 0)]
    assert an.label_runs(["a"]) == [(0, 1, "a")]
    with pytest.raises(ValueError, match="non-empty 1-D"):
        an.label_runs([])
