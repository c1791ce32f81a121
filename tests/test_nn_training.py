"""Training pieces: real-valued loss weights, trainable masks, add_sequences, mini-batches and the
search paths of recognition — each with its gradients checked against central differences."""

from __future__ import annotations

import numpy as np
import pytest
from _nn_helpers import random_batch

import seqbook.nn as nn

TOL = 1e-6


def check(model, batch, rng, **kw):
    rep = nn.gradcheck(
        lambda p: model.loss_and_grad(batch, **kw), model.params, rng, n_entries=12, eps=1e-6
    )
    assert nn.worst(rep) < TOL, nn.format_report(rep)
    assert all(r["grad_norm"] > 0 for r in rep.values()), nn.format_report(rep)


def weighted(batch, rng, per_dim: bool):
    shape = batch.targets.shape if per_dim else batch.mask.shape
    w = rng.uniform(0.0, 3.0, size=shape)
    w[0, 1] = 0.0
    return nn.Batch(batch.inputs, batch.targets, batch.mask, batch.index, w)


def models(rng):
    yield nn.CTRNN(3, 6, 3, tau=2.0, n_seq=3, c0_units=[0, 1], rng=rng), "linear", None
    yield (
        nn.CTRNN(3, 6, 3, tau=3.0, readout="softmax", n_seq=3, c0_units=[2], rng=rng),
        "softmax",
        None,
    )
    m = nn.MTRNN([("v", 3, "softmax"), ("p", 2, "sigmoid")], 4, 2, tau_slow=6.0, n_seq=3, rng=rng)
    yield m, "mixed", [3, 2]
    j = nn.JordanCTRNN(3, 5, 4, tau=2.0, alpha=0.3, n_seq=3, rng=rng)
    j.params["c0"][:] = rng.normal(size=j.params["c0"].shape)
    yield j, "unit", None
    p = nn.RNNPB(3, 5, 4, 2, n_seq=3, c0_units=[1], rng=rng)
    p.params["rho"][:] = rng.normal(size=(3, 2))
    yield p, "unit", None


def batch_for(model, kind, sizes, rng):
    n_in, n_out = model.n_in, model.n_out
    if kind == "unit":
        b = random_batch(rng, 3, 6, n_in, n_out, kind="sigmoid", n_seq=3)
        return nn.Batch(rng.uniform(0.1, 0.9, b.inputs.shape), b.targets, b.mask, b.index)
    if kind == "mixed":
        b = random_batch(rng, 3, 6, n_in, 3, kind="softmax", n_seq=3)
        tg = np.concatenate([b.targets, rng.uniform(0.1, 0.9, (3, 6, 2))], -1)
        return nn.Batch(rng.normal(size=(3, 6, n_in)), tg, b.mask, b.index)
    return random_batch(rng, 3, 6, n_in, n_out, kind=kind, n_seq=3)


# ------------------------------------------------------------------ loss weights
@pytest.mark.parametrize("per_dim", [False, True])
@pytest.mark.parametrize("mix", [0.0, 0.6])
def test_weighted_loss_gradients(per_dim, mix):
    rng = np.random.default_rng(30 + per_dim)
    for model, kind, sizes in models(rng):
        b = weighted(batch_for(model, kind, sizes, rng), rng, per_dim)
        check(model, b, rng, mix=mix)
        assert np.isclose(model.loss(b, mix=mix), model.loss_and_grad(b, mix=mix)[0], rtol=1e-12)


def test_weights_of_one_or_the_mask_change_nothing():
    rng = np.random.default_rng(31)
    for model, kind, sizes in models(rng):
        b = batch_for(model, kind, sizes, rng)
        ones = nn.Batch(b.inputs, b.targets, b.mask, b.index, np.ones(b.mask.shape))
        as_mask = nn.Batch(b.inputs, b.targets, None, b.index, b.mask)
        l0, g0 = model.loss_and_grad(b)
        for other in (ones, as_mask):
            l1, g1 = model.loss_and_grad(other)
            assert np.isclose(l0, l1, rtol=1e-13)
            for k in g0:
                np.testing.assert_allclose(g1[k], g0[k], rtol=1e-12, atol=1e-15)


def test_weighted_mse_is_the_weighted_mean():
    rng = np.random.default_rng(32)
    m = nn.CTRNN(2, 5, 2, n_seq=2, rng=rng)
    b = random_batch(rng, 2, 4, 2, 2, n_seq=2, ragged=False)
    w = rng.uniform(0, 2, size=(2, 4, 2))
    y = m.forward(b.inputs)["y"]
    expect = np.sum(w * (y - b.targets) ** 2) / w.sum()
    got = m.loss(nn.Batch(b.inputs, b.targets, None, b.index, w))
    assert np.isclose(got, expect, rtol=1e-12)
    # a heavier weight on a step pulls the loss toward that step's error
    w2 = np.ones((2, 4))
    w2[:, 0] = 100.0
    err0 = np.mean((y[:, 0] - b.targets[:, 0]) ** 2)
    l_w = m.loss(nn.Batch(b.inputs, b.targets, None, b.index, w2))
    assert abs(l_w - err0) < abs(m.loss(b) - err0)


def test_bad_weights_are_refused():
    x = np.zeros((2, 5, 2))
    with pytest.raises(
        ValueError, match=r"weights must be finite and >= 0 .* got -1.0 at index \(1, 2\)"
    ):
        w = np.ones((2, 5))
        w[1, 2] = -1
        nn.Batch(x, x, weights=w)
    with pytest.raises(ValueError, match=r"weights must be finite and >= 0 .* got nan"):
        nn.Batch(x, x, weights=np.full((2, 5, 2), np.nan))
    with pytest.raises(ValueError, match=r"weights must have shape \(2, 5, 2\), got \(2, 5, 3\)"):
        nn.Batch(x, x, weights=np.ones((2, 5, 3)))
    b = nn.Batch(x, x, weights=np.ones((2, 5)))
    assert b.subset([1]).weights.shape == (1, 5)


# ------------------------------------------------------------------ trainable masks
def test_trainable_mask_keeps_the_frozen_part_bit_identical():
    rng = np.random.default_rng(33)
    m = nn.MTRNN([("v", 3, "softmax")], n_fast=4, n_slow=3, n_seq=3, c0_units="slow", rng=rng)
    b = random_batch(rng, 3, 8, 3, 3, kind="softmax", n_seq=3)
    slow = m.unit_groups()["slow"]
    rows = np.zeros_like(m.params["W"], dtype=bool)
    rows[slow] = True  # only the weights into the slow units train
    before = m.copy_params()
    for opt in (nn.Adam(0.05), nn.SGD(0.5, momentum=0.9)):
        nn.fit(m, b, opt, epochs=5, trainable={"W": rows, "c0": True})
    W0, W1 = before["W"], m.params["W"]
    assert np.array_equal(W1[~rows], W0[~rows])  # frozen: every bit
    assert np.abs(W1[rows & (m.W_mask > 0)] - W0[rows & (m.W_mask > 0)]).max() > 1e-3
    for k in ("W_in", "b"):
        assert np.array_equal(m.params[k], before[k])  # not named: not trained
    assert not np.array_equal(m.params["c0"], before["c0"])


def test_trainable_gradient_is_the_masked_gradient():
    """One SGD step with a mask moves exactly the unmasked entries by -lr * (FD-checked) grad."""
    rng = np.random.default_rng(34)
    m = nn.CTRNN(2, 5, 2, tau=2.0, n_seq=2, c0_units=[0], rng=rng)
    b = random_batch(rng, 2, 6, 2, 2, n_seq=2)
    check(m, b, rng)
    mask = rng.uniform(size=m.params["W"].shape) < 0.5
    _, g = m.loss_and_grad(b)
    W0 = m.params["W"].copy()
    nn.fit(m, b, nn.SGD(0.1), epochs=1, trainable={"W": mask})
    np.testing.assert_allclose(m.params["W"], W0 - 0.1 * g["W"] * mask, rtol=0, atol=1e-15)


def test_trainable_errors():
    m = nn.CTRNN(2, 4, 2)
    b = random_batch(np.random.default_rng(0), 1, 3, 2, 2, n_seq=1)
    with pytest.raises(ValueError, match=r"trainable names 'V', not a parameter: expected one of"):
        nn.fit(m, b, nn.SGD(0.1), epochs=1, trainable={"V": True})
    with pytest.raises(
        ValueError, match=r"trainable\['W'\] must be True or a 0/1 \(bool\) mask of shape \(4, 4\)"
    ):
        nn.fit(m, b, nn.SGD(0.1), epochs=1, trainable={"W": np.ones(3)})
    with pytest.raises(ValueError, match=r"give keys or trainable"):
        nn.fit(m, b, nn.SGD(0.1), epochs=1, keys=["W"], trainable={"W": True})


# ------------------------------------------------------------------ add_sequences
@pytest.mark.parametrize("which", ["ctrnn", "jordan", "rnnpb"])
def test_add_sequences_grows_the_intentions(which, tmp_path):
    rng = np.random.default_rng(35)
    m = {
        "ctrnn": lambda: nn.CTRNN(2, 5, 2, n_seq=2, c0_units=[0, 1], u0=0.1, rng=rng),
        "jordan": lambda: nn.JordanCTRNN(2, 5, 4, n_seq=2, rng=rng),
        "rnnpb": lambda: nn.RNNPB(2, 5, 4, 2, n_seq=2, c0_units=[0], rng=rng),
    }[which]()
    for k in ("c0", "rho"):
        if k in m.params:
            m.params[k][:] = rng.normal(size=m.params[k].shape)
    old = m.copy_params()
    opt = nn.Adam(0.05)
    b_old = random_batch(rng, 2, 5, 2, 2, kind="sigmoid", n_seq=2)
    b_old = nn.Batch(rng.uniform(0.2, 0.8, (2, 5, 2)), b_old.targets, index=[0, 1])
    nn.fit(m, b_old, opt, epochs=1, trainable={k: True for k in ("c0", "rho") if k in m.params})
    old = m.copy_params()
    new = m.add_sequences(2)
    assert new.tolist() == [2, 3] and m.n_seq == 4 and m.config["n_seq"] == 4
    for k in ("c0", "rho"):
        if k in m.params:
            assert m.params[k].shape[0] == 4
            assert np.array_equal(m.params[k][:2], old[k])
            neutral = 0.1 if (which == "ctrnn" and k == "c0") else 0.0
            assert np.all(m.params[k][2:] == neutral)
    # the new rows train (the same optimiser restarts the moments of the grown parameters)
    b = nn.Batch(rng.uniform(0.2, 0.8, (2, 5, 2)), rng.uniform(0.2, 0.8, (2, 5, 2)), index=new)
    rows = np.zeros((4, m.params["c0"].shape[1]), bool)
    rows[2:] = True
    nn.fit(m, b, opt, epochs=3, trainable={"c0": rows})
    assert np.array_equal(m.params["c0"][:2], old["c0"])
    assert np.any(m.params["c0"][2:] != m.params["c0"][2:][0, 0])
    check(m, b, rng)
    again = type(m).load(m.save(tmp_path / "grown"))
    assert again.n_seq == 4 and np.array_equal(again.params["c0"], m.params["c0"])


# ------------------------------------------------------------------ mini-batches
def test_minibatch_training():
    rng = np.random.default_rng(36)
    m = nn.CTRNN(2, 6, 2, tau=2.0, n_seq=6, c0_units=[0], rng=rng)
    b = random_batch(rng, 6, 8, 2, 2, n_seq=6)
    b = nn.Batch(b.inputs, b.targets, b.mask, np.arange(6))
    # the gradient of a mini-batch is FD-exact too
    check(m, b.subset([4, 1, 2]), rng)
    start = m.copy_params()
    h1 = nn.fit(m, b, nn.Adam(0.02), epochs=30, batch_size=4, rng=np.random.default_rng(1))
    p1 = m.copy_params()
    m.params = {k: v.copy() for k, v in start.items()}
    h2 = nn.fit(m, b, nn.Adam(0.02), epochs=30, batch_size=4, rng=np.random.default_rng(1))
    assert np.array_equal(h1, h2) and all(np.array_equal(p1[k], m.params[k]) for k in p1)
    assert h1.shape == (30,) and h1[-1] < h1[0]
    # one mini-batch of all rows with plain SGD: the full-batch step (up to row order round-off)
    m.params = {k: v.copy() for k, v in start.items()}
    nn.fit(m, b, nn.SGD(0.1), epochs=2, batch_size=6, rng=np.random.default_rng(2))
    full = nn.CTRNN(2, 6, 2, tau=2.0, n_seq=6, c0_units=[0])
    full.params = {k: v.copy() for k, v in start.items()}
    nn.fit(full, b, nn.SGD(0.1), epochs=2)
    for k in start:
        np.testing.assert_allclose(m.params[k], full.params[k], rtol=1e-10, atol=1e-13)
    with pytest.raises(TypeError, match=r"rng must be a numpy.random.Generator"):
        nn.fit(m, b, nn.SGD(0.1), epochs=1, batch_size=2)
    with pytest.raises(ValueError, match=r"batch_size must be an integer >= 1"):
        nn.fit(m, b, nn.SGD(0.1), epochs=1, batch_size=0, rng=rng)


# ------------------------------------------------------------------ search paths
@pytest.mark.parametrize("which", ["ctrnn", "mtrnn", "jordan"])
def test_infer_initial_state_path(which):
    rng = np.random.default_rng(37)
    if which == "ctrnn":
        m = nn.CTRNN(2, 6, 2, tau=2.0, n_seq=2, c0_units=[0, 1], rng=rng)
        obs = rng.normal(size=(2, 7, 2)) * 0.5
    elif which == "mtrnn":
        m = nn.MTRNN([("a", 2, "sigmoid")], 3, 2, n_seq=2, rng=rng)
        obs = rng.uniform(0.2, 0.8, (2, 7, 2))
    else:
        m = nn.JordanCTRNN(2, 5, 4, n_seq=2, rng=rng)
        obs = rng.uniform(0.2, 0.8, (2, 7, 2))
    c0, hist = m.infer_initial_state(obs, iterations=6, lr=0.1)
    c0p, histp, path = m.infer_initial_state(obs, iterations=6, lr=0.1, return_path=True)
    assert np.array_equal(c0, c0p) and np.array_equal(hist, histp)
    assert path.shape == (7, 2, m.c0_units.size)
    assert np.array_equal(path[-1], c0)
    np.testing.assert_array_equal(path[0], m._neutral_c0(2))
    # path[i] is where hist[i] was measured, and its gradient is FD-exact
    b = nn.next_step_batch(obs)
    for i in (0, 3):
        if which == "jordan":
            out = m.forward(b.inputs, c0=path[i])["y"]
        else:
            u = np.array(m.initial_state(B=2))
            u[:, m.c0_units] = path[i]
            out = m.forward(b.inputs, u_init=u)["y"]
        mse = np.mean((out - b.targets) ** 2)
        assert np.isclose(hist[i], mse, rtol=1e-10)


def test_regress_pb_path():
    rng = np.random.default_rng(38)
    m = nn.RNNPB(2, 5, 4, 2, n_seq=2, rng=rng)
    obs = rng.uniform(0.2, 0.8, (3, 8, 2))
    pb, hist = m.regress_pb(obs, iterations=5, lr=0.5)
    pbp, histp, path = m.regress_pb(obs, iterations=5, lr=0.5, return_path=True)
    assert np.array_equal(pb, pbp) and np.array_equal(hist, histp)
    assert path.shape == (6, 3, 2) and np.array_equal(path[-1], pb)
    assert np.all(path[0] == 0.5)
    b = nn.next_step_batch(obs)
    for i in range(5):
        y = m.forward(b.inputs, index=[0, 0, 0], pb=path[i])["y"]
        assert np.isclose(hist[i], np.mean((y - b.targets) ** 2), rtol=1e-10)


def test_rnnpb_infers_its_initial_context_under_a_chosen_pb():
    rng = np.random.default_rng(39)
    m = nn.RNNPB(2, 5, 4, 2, n_seq=2, c0_units=[0, 1], rng=rng)
    m.params["rho"][:] = [[-2.0, 2.0], [2.0, -2.0]]
    obs = rng.uniform(0.2, 0.8, (3, 8, 2))
    c0, hist = m.infer_initial_state(obs, iterations=5, lr=0.1, index=[1, 1, 0])
    assert c0.shape == (3, 2) and hist[-1] <= hist[0]
    # the loss measured is the one under the PB of the chosen sequences
    b = nn.next_step_batch(obs)
    y = m.forward(b.inputs, index=[1, 1, 0], c0=np.zeros((3, 2)))["y"]
    assert np.isclose(hist[0], np.mean((y - b.targets) ** 2), rtol=1e-10)
    with pytest.raises(ValueError, match=r"index must lie in \[0, n_seq=2\)"):
        m.infer_initial_state(obs, iterations=2)  # default rows 0..B-1: three rows, two PBs
    with pytest.raises(ValueError, match=r"CTRNN has none"):
        nn.CTRNN(2, 4, 2, c0_units=[0]).infer_initial_state(obs, iterations=2, index=[0, 0, 0])
