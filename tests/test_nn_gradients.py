"""Hand-written BPTT against central differences (float64, relative error < 1e-6)."""

from __future__ import annotations

import numpy as np
import pytest
from _nn_helpers import random_batch

import seqbook.nn as nn

TOL = 1e-6


def check(model, batch, rng, eps=1e-6, **kw):
    rep = nn.gradcheck(
        lambda p: model.loss_and_grad(batch, **kw), model.params, rng, n_entries=12, eps=eps
    )
    assert set(rep) == set(model.params)
    assert nn.worst(rep) < TOL, nn.format_report(rep)
    # the check must see real gradients, not zeros
    assert all(r["grad_norm"] > 0 for r in rep.values()), nn.format_report(rep)
    return rep


CTRNN_CASES = [
    dict(tau=1.0, activation="tanh", readout="linear"),
    dict(tau=3.0, activation="sigmoid", readout="sigmoid"),
    dict(tau="per-unit", activation="tanh", readout="softmax"),
    dict(tau=2.5, activation="tanh", readout="linear", W_mask=True, W_in_mask=True),
]


@pytest.mark.parametrize("case", range(len(CTRNN_CASES)))
@pytest.mark.parametrize("mix", [0.0, 0.5, 1.0])
def test_ctrnn_gradients(case, mix):
    rng = np.random.default_rng(10 + case)
    kw = dict(CTRNN_CASES[case])
    N, n_io = 7, 3
    if kw["tau"] == "per-unit":
        kw["tau"] = rng.uniform(1.0, 6.0, N)
    if kw.pop("W_mask", False):
        kw["W_mask"] = (rng.random((N, N)) < 0.6).astype(float)
    if kw.pop("W_in_mask", False):
        kw["W_in_mask"] = (rng.random((N, n_io)) < 0.7).astype(float)
    m = nn.CTRNN(n_io, N, n_io, n_seq=3, c0_units=[0, 2, 5], rng=rng, **kw)
    batch = random_batch(rng, 3, 6, n_io, n_io, kind=kw["readout"], n_seq=3)
    check(m, batch, rng, mix=mix)


def test_ctrnn_gradients_per_dim_mix_and_inputs_differ_from_outputs():
    rng = np.random.default_rng(3)
    m = nn.CTRNN(2, 5, 2, tau=[1, 2, 3, 4, 5], n_seq=2, c0_units=[1], rng=rng)
    check(m, random_batch(rng, 2, 5, 2, 2, n_seq=2), rng, mix=np.array([0.0, 0.7]))
    m2 = nn.CTRNN(4, 5, 2, tau=2.0, rng=rng)  # no c0, n_in != n_out
    check(m2, random_batch(rng, 3, 5, 4, 2, n_seq=1), rng)


def test_ctrnn_paper_feedback_gradient_is_an_approximation():
    """ "paper" drops the path through the fed-back prediction: it differs from FD, 'exact' does not."""
    rng = np.random.default_rng(4)
    m = nn.CTRNN(3, 6, 3, tau=2.0, n_seq=3, c0_units=[0], rng=rng)
    batch = random_batch(rng, 3, 6, 3, 3, n_seq=3)
    _, g_exact = m.loss_and_grad(batch, mix=0.8)
    _, g_paper = m.loss_and_grad(batch, mix=0.8, feedback_grad="paper")
    rel = np.linalg.norm(g_exact["W"] - g_paper["W"]) / np.linalg.norm(g_exact["W"])
    assert rel > 1e-3
    _, g0 = m.loss_and_grad(batch, mix=0.0)
    _, g0p = m.loss_and_grad(batch, mix=0.0, feedback_grad="paper")
    assert np.allclose(g0["W"], g0p["W"], rtol=1e-12, atol=0)


def test_masked_steps_do_not_change_loss_or_gradient():
    rng = np.random.default_rng(5)
    m = nn.CTRNN(2, 5, 2, tau=2.0, rng=rng)
    batch = random_batch(rng, 2, 8, 2, 2, n_seq=1)
    l1, g1 = m.loss_and_grad(batch)
    tg = batch.targets.copy()
    tg[1, 4:] += 100.0  # padded part of row 1
    inp = batch.inputs.copy()
    inp[1, 4:] = 5.0
    l2, g2 = m.loss_and_grad(nn.Batch(inp, tg, batch.mask, batch.index))
    assert l1 == pytest.approx(l2, rel=1e-12)
    for k in g1:
        assert np.allclose(g1[k], g2[k], rtol=1e-10, atol=1e-14)


def sig_batch(rng, B, T, n, n_seq):
    """Inputs and targets in (0.1, 0.9) (sigmoid-coded sensation), one padded row."""
    X = rng.uniform(0.1, 0.9, (B, T, n))
    Tg = rng.uniform(0.1, 0.9, (B, T, n))
    mask = np.ones((B, T))
    mask[1, T // 2 :] = 0
    return nn.Batch(X, Tg, mask, rng.integers(0, n_seq, B))


@pytest.mark.parametrize("mix", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("tau", ["per-unit", 1.0])
def test_jordan_ctrnn_gradients(mix, tau):
    rng = np.random.default_rng(20)
    n_x, n_c = 3, 4
    tau = rng.uniform(1.0, 4.0, n_x + n_c) if tau == "per-unit" else tau
    m = nn.JordanCTRNN(n_x, 5, n_c, tau=tau, alpha=0.7, n_seq=3, c0_units=[0, 2], rng=rng)
    check(m, sig_batch(rng, 3, 6, n_x, 3), rng, mix=mix, eps=1e-5)


@pytest.mark.parametrize("mix", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("integrate", [False, True])
def test_rnnpb_gradients(mix, integrate):
    rng = np.random.default_rng(30)
    kw = dict(integrate=True, tau=3.0, c0_units=[1]) if integrate else {}
    m = nn.RNNPB(3, 5, 4, 2, n_seq=3, rng=rng, **kw)
    m.params["rho"] = rng.normal(size=m.params["rho"].shape)
    check(m, sig_batch(rng, 3, 6, 3, 3), rng, mix=mix, eps=1e-5)


MTRNN_GROUPS = [
    [("vision", 3, "softmax"), ("proprio", 4, "softmax")],
    [("vision", 3, "softmax"), ("joint", 2, "sigmoid"), ("lin", 2, "linear")],
]


@pytest.mark.parametrize("mix", [0.0, 0.9])
@pytest.mark.parametrize("g", range(len(MTRNN_GROUPS)))
def test_mtrnn_gradients(mix, g):
    from _nn_helpers import softmax_targets

    rng = np.random.default_rng(40 + g)
    og = MTRNN_GROUPS[g]
    m = nn.MTRNN(og, n_fast=4, n_slow=3, tau_io=2, tau_fast=3, tau_slow=7, n_seq=3,
                 c0_units="slow", weight_scale=2.0, rng=rng)  # fmt: skip
    b = random_batch(rng, 3, 6, m.n_in, m.n_out, n_seq=3)
    tg = b.targets.copy()
    start = 0
    for _, size, kind in og:
        sl = slice(start, start + size)
        if kind == "softmax":
            tg[..., sl] = softmax_targets(rng, tg[..., sl].shape, [size])
        elif kind == "sigmoid":
            tg[..., sl] = rng.uniform(0.1, 0.9, tg[..., sl].shape)
        start += size
    check(m, nn.Batch(b.inputs, tg, b.mask, b.index), rng, mix=mix, eps=1e-5)


@pytest.mark.parametrize("mix", [0.0, 0.9])
def test_potential_hook_perturbs_the_forward_pass_and_bptt_follows_it_exactly(mix):
    """``potential_hook``: an additive change of the slow potentials at every step of the time
    loop (the public way to inject training noise); BPTT is then the exact gradient of the
    perturbed forward pass, the hook is restored after its block, and None changes nothing."""
    from _nn_helpers import softmax_targets

    rng = np.random.default_rng(50)
    og = MTRNN_GROUPS[0]
    m = nn.MTRNN(og, n_fast=4, n_slow=3, tau_io=2, tau_fast=3, tau_slow=7, n_seq=3,
                 c0_units="slow", weight_scale=2.0, rng=rng)  # fmt: skip
    b = random_batch(rng, 3, 6, m.n_in, m.n_out, n_seq=3)
    tg = np.concatenate(
        [softmax_targets(rng, b.targets[..., :3].shape, [3]),
         softmax_targets(rng, b.targets[..., 3:].shape, [4])], axis=-1,
    )  # fmt: skip
    batch = nn.Batch(b.inputs, tg, b.mask, b.index)
    slow = m.groups()["slow"]
    offset = rng.normal(0.0, 0.5, (6, 3, len(slow)))  # a fixed "noise" draw per step
    seen = []

    def add(t, u):
        seen.append(t)
        u[:, slow] += offset[t]

    clean = m.forward(b.inputs, index=b.index, mix=mix)
    with m.potential_hook_set(add) as same:
        assert same is m and m.potential_hook is add
        hooked = m.forward(b.inputs, index=b.index, mix=mix)
        assert seen == list(range(6))
        rep = nn.gradcheck(lambda p: m.loss_and_grad(batch, mix=mix), m.params, rng,
                           n_entries=12, eps=1e-5)  # fmt: skip
        assert nn.worst(rep) < TOL, nn.format_report(rep)
        assert "potential_hook" not in vars(m.copy())  # not copied with the model
    assert m.potential_hook is None and "potential_hook" not in vars(m)
    du = np.abs(hooked["u"] - clean["u"])
    np.testing.assert_allclose(du[:, 0][:, slow], np.abs(offset[0]), rtol=1e-9)
    assert du[:, 0][:, m.groups()["fast"]].max() == 0  # step 0: only the hooked units
    assert np.array_equal(m.forward(b.inputs, index=b.index, mix=mix)["u"], clean["u"])
    with m.potential_hook_set(None):
        assert np.array_equal(m.forward(b.inputs, index=b.index, mix=mix)["u"], clean["u"])
    with pytest.raises(RuntimeError), m.potential_hook_set(add):
        raise RuntimeError("restored on the way out")
    assert m.potential_hook is None
    with pytest.raises(TypeError):
        m.potential_hook_set(3)
    state = m.initial_state(index=[0])  # the step-by-step API does not call the hook
    seen.clear()
    with m.potential_hook_set(add):
        m.step(b.inputs[:1, 0], state)
    assert seen == []
