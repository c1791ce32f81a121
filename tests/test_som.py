"""The Kohonen map of seqbook.nn.som: ordering, coding, decoding, checkpoints, errors."""

from __future__ import annotations

import numpy as np
import pytest

from seqbook.nn.som import KohonenMap


def _grid_data(n=600, seed=0):
    return np.random.default_rng(seed).uniform(size=(n, 2))


def _fitted(seed=0, **kw):
    X = _grid_data(seed=seed)
    kw.setdefault("n_epochs", 30)
    kw.setdefault("rate", (0.9, 0.1))
    kw.setdefault("width", (3.0, 0.5))
    return KohonenMap((6, 6), 2, rng=np.random.default_rng(seed)).fit(X, **kw), X


def test_shapes_and_lattice():
    som = KohonenMap((3, 4), 5, rng=np.random.default_rng(0))
    assert som.n_cells == 12 and som.prototypes.shape == (12, 5) and som.lattice.shape == (12, 2)
    assert som.lattice[:4].tolist() == [[0, 0], [0, 1], [0, 2], [0, 3]]
    assert "3x4" in repr(som)


def test_fit_reduces_quantization_error_and_orders_the_map():
    som = KohonenMap((6, 6), 2, rng=np.random.default_rng(0))
    X = 0.6 + 0.3 * _grid_data()  # a corner of the unit square the random start spans
    before = som.quantization_error(X)
    som.fit(X, n_epochs=30, rate=(0.9, 0.1), width=(3.0, 0.5), init="keep")
    after = som.quantization_error(X)
    assert after < 0.5 * before
    # a 6x6 map of a 0.3-wide square: mean spacing ~0.05, so the error is well below 0.03
    assert after < 0.03
    # topology preserved: lattice neighbours are neighbours in the data space
    assert som.topographic_error(X) < 0.05
    d = np.linalg.norm(som.prototypes[:, None] - som.prototypes[None], axis=-1)
    lat = np.abs(som.lattice[:, None] - som.lattice[None]).sum(-1)
    assert d[lat == 1].mean() < 0.5 * d[lat >= 4].mean()


def test_data_init_spans_the_data():
    X = 0.6 + 0.3 * _grid_data()
    som = KohonenMap((6, 6), 2, rng=np.random.default_rng(0))
    som.fit(X, n_epochs=1, rate=1e-9, width=1.0)  # the init alone (a negligible update)
    assert np.all(som.prototypes.min(0) < 0.62) and np.all(som.prototypes.max(0) > 0.88)


def test_a_map_without_neighbourhood_is_not_ordered():
    """The neighbourhood is what orders the map: with a width far below one cell (no
    cooperation) from a random start, lattice neighbours are not data neighbours."""
    X = _grid_data()
    som = KohonenMap((6, 6), 2, rng=np.random.default_rng(1))
    som.fit(
        X,
        n_epochs=30,
        rate=(0.9, 0.1),
        width=(0.05, 0.05),
        rng=np.random.default_rng(1),
        init="random",
    )
    assert som.topographic_error(X) > 0.2


def test_online_minibatches_also_organise():
    X = _grid_data()
    som = KohonenMap((6, 6), 2, rng=np.random.default_rng(0))
    som.fit(
        X,
        n_epochs=10,
        rate=(0.5, 0.05),
        width=(3.0, 0.5),
        batch_size=50,
        rng=np.random.default_rng(2),
    )
    assert som.quantization_error(X) < 0.1 and som.topographic_error(X) < 0.1


def test_encode_is_the_softmax_of_negative_squared_distance():
    som, X = _fitted()
    sigma = 0.02
    q = som.encode(X[:5], sigma=sigma)
    d2 = ((X[:5, None] - som.prototypes[None]) ** 2).sum(-1)
    ref = np.exp(-d2 / sigma)
    ref /= ref.sum(-1, keepdims=True)
    np.testing.assert_allclose(q, ref, rtol=1e-10, atol=1e-14)
    assert q.shape == (5, 36)
    # leading axes are kept
    assert som.encode(X[:6].reshape(2, 3, 2), sigma=sigma).shape == (2, 3, 36)


def test_encode_never_underflows_to_nan():
    som, X = _fitted()
    q = som.encode(X[:4] + 3.0, sigma=1e-4)  # far from every prototype
    assert np.all(np.isfinite(q)) and np.allclose(q.sum(-1), 1)


def test_small_sigma_is_one_hot_on_the_winner():
    som, X = _fitted()
    q = som.encode(X[:20], sigma=1e-6)
    assert np.array_equal(q.argmax(-1), som.best_matching(X[:20]))
    assert q.max(-1).min() > 0.99


def test_decode_is_the_weighted_prototype_and_inverts_encode():
    som, X = _fitted()
    Q = np.random.default_rng(3).dirichlet(np.ones(36), size=4)
    np.testing.assert_allclose(som.decode(Q), Q @ som.prototypes)
    err = np.linalg.norm(som.decode(som.encode(X, sigma=0.01)) - X, axis=-1).mean()
    assert err < som.quantization_error(X)
    # one-hot on cell i decodes to prototype i
    np.testing.assert_allclose(som.decode(np.eye(36)[7]), som.prototypes[7])


def test_decay_schedule_reaches_its_end():
    from seqbook.nn.som import _decay

    v = _decay(3.0, 0.5, 5)
    assert v[0] == 3.0 and np.isclose(v[-1], 0.5) and np.all(np.diff(v) < 0)


def test_same_seed_same_map():
    a, _ = _fitted(seed=4)
    b, _ = _fitted(seed=4)
    np.testing.assert_array_equal(a.prototypes, b.prototypes)


def test_checkpoint_round_trip(tmp_path):
    som, X = _fitted()
    path = som.save(tmp_path / "map")
    back = KohonenMap.load(path)
    np.testing.assert_array_equal(back.prototypes, som.prototypes)
    assert back.shape == som.shape and back.n_fit_epochs == 30
    np.testing.assert_array_equal(back.encode(X[:3], sigma=0.01), som.encode(X[:3], sigma=0.01))


def test_foreign_checkpoint_is_refused(tmp_path):
    from seqbook import io

    path = io.save(tmp_path / "x", {"prototypes": np.zeros((4, 2))}, {"model_class": "CTRNN"})
    with pytest.raises(ValueError, match="expected 'KohonenMap'"):
        KohonenMap.load(path)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda s: s.encode(np.zeros((3, 4)), sigma=0.1), r"shape \(\.\.\., 2\)"),
        (lambda s: s.encode(np.zeros((3, 2)), sigma=0.0), "sigma"),
        (lambda s: s.encode(np.full((1, 2), np.nan), sigma=0.1), "finite|NaN|nan"),
        (lambda s: s.decode(np.zeros((2, 35))), r"\(\.\.\., 36\)"),
        (lambda s: s.fit(np.zeros((0, 2)), n_epochs=2), "no samples"),
        (lambda s: s.fit(np.zeros((5, 2)), n_epochs=0), "n_epochs"),
        (lambda s: s.fit(np.zeros((5, 2)), n_epochs=2, rate=(1.5, 0.1)), r"rate\[0\]"),
        (lambda s: s.fit(np.zeros((5, 2)), n_epochs=2, width="wide"), "width"),
        (lambda s: s.fit(np.zeros((5, 2)), n_epochs=2, init="pca"), "init"),
        (lambda s: s.fit(np.zeros((5, 2)), n_epochs=2, batch_size=2), "rng"),
    ],
)
def test_bad_input_is_a_clear_value_error(call, match):
    som = KohonenMap((6, 6), 2, rng=np.random.default_rng(0))
    with pytest.raises(ValueError, match=match):
        call(som)


def test_bad_constructor_arguments():
    with pytest.raises(ValueError, match="shape"):
        KohonenMap(6, 2, rng=np.random.default_rng(0))
    with pytest.raises(TypeError, match="shape"):
        KohonenMap((6, 2.5), 2, rng=np.random.default_rng(0))
    with pytest.raises(TypeError, match="Generator"):
        KohonenMap((6, 6), 2, rng=0)
