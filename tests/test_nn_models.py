"""Behaviour of the seqbook.nn models: training, generation, recognition, closed-loop maps."""

from __future__ import annotations

import numpy as np
import pytest
from _nn_helpers import toy_sequences

import seqbook.nn as nn
from seqbook.nn import ClosedLoop


def fd_jacobian(step, x, eps=1e-6):
    n = x.shape[1]
    J = np.empty((x.shape[0], n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = eps
        J[:, :, j] = (step(x + e) - step(x - e)) / (2 * eps)
    return J


def check_closed_loop(cl: ClosedLoop, rng, n_samples=3):
    assert isinstance(cl, ClosedLoop)
    x = cl.sample_state(n_samples, rng)
    assert x.shape == (n_samples, cl.n) and np.all(np.isfinite(x))
    J = cl.jacobian(x)
    assert J.shape == (n_samples, cl.n, cl.n)
    Jn = fd_jacobian(cl.step, x)
    assert np.max(np.abs(J - Jn)) < 1e-6 * max(1.0, np.max(np.abs(Jn)))


# ---------------------------------------------------------------------------------------- CTRNN
@pytest.fixture(scope="module")
def trained_ctrnn():
    """A CTRNN that learned three sequences, each from its own initial state (closed loop)."""
    seqs = toy_sequences(40)
    m = nn.CTRNN(2, 16, 2, tau=2.0, n_seq=3, c0_units=range(16), rng=np.random.default_rng(0))
    batch = nn.next_step_batch(seqs)
    hist = nn.fit(m, batch, nn.Adam(0.01), 1500, loss_kwargs={"mix": 1.0})
    return m, seqs, hist


def test_ctrnn_training_reduces_loss(trained_ctrnn):
    _, _, hist = trained_ctrnn
    assert hist[-1] < 0.01 * hist[0]
    assert hist[-1] < 1e-3


def test_ctrnn_each_c0_regenerates_its_sequence(trained_ctrnn):
    m, seqs, _ = trained_ctrnn
    out = m.generate(seqs[:, 0], 40, index=[0, 1, 2])
    err = np.sqrt(((out["y"] - seqs[:, 1:]) ** 2).mean(axis=(1, 2)))
    assert np.all(err < 0.05), err
    # another sequence's c0 does not regenerate it
    swapped = m.generate(seqs[:, 0], 40, index=[1, 2, 0])
    err_sw = np.sqrt(((swapped["y"] - seqs[:, 1:]) ** 2).mean(axis=(1, 2)))
    assert np.all(err_sw > 0.2), err_sw


def test_ctrnn_recognition_recovers_the_right_initial_state(trained_ctrnn):
    m, seqs, _ = trained_ctrnn
    c0, hist = m.infer_initial_state(seqs, iterations=300, lr=0.05, closed_loop=True)
    assert hist[-1] < 0.05 * hist[0]
    d = np.linalg.norm(c0[:, None, :] - m.params["c0"][None, :, :], axis=-1)
    assert np.array_equal(d.argmin(axis=1), [0, 1, 2]), d


def test_ctrnn_closed_loop_map_matches_generate_and_jacobian(trained_ctrnn):
    m, seqs, _ = trained_ctrnn
    out = m.generate(seqs[:, 0], 10, index=[0, 1, 2])
    cl = m.closed_loop_map()
    for t in range(1, 10):
        assert np.allclose(cl.step(out["u"][:, t - 1]), out["u"][:, t], rtol=0, atol=1e-12)
    assert set(cl.groups) >= {"all", "hidden", "c0"}
    check_closed_loop(cl, np.random.default_rng(1))
    # constant-input version
    cl_x = m.closed_loop_map(x=np.array([0.3, -0.2]))
    check_closed_loop(cl_x, np.random.default_rng(2))


def test_ctrnn_sigmoid_closed_loop_jacobian_and_mask_respected():
    rng = np.random.default_rng(3)
    mask = (rng.random((6, 6)) < 0.5).astype(float)
    m = nn.CTRNN(
        3,
        6,
        3,
        tau=[1, 2, 3, 4, 5, 6],
        activation="sigmoid",
        readout="sigmoid",
        W_mask=mask,
        rng=rng,
    )
    check_closed_loop(m.closed_loop_map(), rng)
    # training keeps masked connections at zero
    seq = rng.uniform(0.2, 0.8, size=(2, 12, 3))
    nn.fit(m, nn.next_step_batch(seq), nn.SGD(0.5, momentum=0.9), 30)
    assert np.all(m.params["W"][mask == 0] == 0)


def test_ctrnn_float32_matches_float64():
    seqs = toy_sequences(20)
    batch = nn.next_step_batch(seqs)
    m64 = nn.CTRNN(2, 8, 2, tau=3.0, n_seq=3, c0_units=[0, 1], rng=np.random.default_rng(0))
    m32 = nn.CTRNN(
        2, 8, 2, tau=3.0, n_seq=3, c0_units=[0, 1], dtype=np.float32, rng=np.random.default_rng(0)
    )
    l64, g64 = m64.loss_and_grad(batch, mix=0.5)
    l32, g32 = m32.loss_and_grad(batch, mix=0.5)
    assert all(g.dtype == np.float32 for g in g32.values())
    assert l32 == pytest.approx(l64, rel=1e-5)
    for k in g64:
        assert np.allclose(g32[k], g64[k], rtol=1e-3, atol=1e-5), k


def test_ctrnn_checkpoint_round_trip(tmp_path, trained_ctrnn):
    m, seqs, _ = trained_ctrnn
    path = m.save(tmp_path / "ctrnn")
    m2 = nn.CTRNN.load(path)
    assert set(m2.params) == set(m.params)
    for k in m.params:
        assert np.array_equal(m.params[k], m2.params[k])
    assert np.array_equal(m2.tau, m.tau)
    a = m.generate(seqs[:, 0], 15, index=[0, 1, 2])["y"]
    b = m2.generate(seqs[:, 0], 15, index=[0, 1, 2])["y"]
    assert np.array_equal(a, b)


def test_pad_batch_builds_masks_for_unequal_lengths():
    rng = np.random.default_rng(0)
    seqs = [rng.normal(size=(n, 2)) for n in (5, 9, 7)]
    b = nn.next_step_batch(seqs)
    assert b.inputs.shape == (3, 8, 2)
    assert b.lengths.tolist() == [4, 8, 6]
    assert np.array_equal(b.targets[0, :4], seqs[0][1:])
    assert np.all(b.targets[0, 4:] == 0)


# ---------------------------------------------------------------------------------- JordanCTRNN
def sig_sequences(T=24):
    """Three 2-D sequences in (0.2, 0.8), shape (3, T + 1, 2)."""
    t = np.arange(T + 1)
    w = 2 * np.pi
    return 0.5 + 0.3 * np.stack(
        [
            np.stack([np.sin(w * t / 12), np.cos(w * t / 12)], -1),
            np.stack([np.sin(w * t / 24), -np.cos(w * t / 24)], -1),
            np.stack([np.sin(w * t / 8), 0 * t + 0.5], -1),
        ]
    )


@pytest.fixture(scope="module")
def trained_jordan():
    seqs = sig_sequences()
    m = nn.JordanCTRNN(2, 16, 6, tau=4.0, alpha=0.1, n_seq=3, c0_units=[0, 1],
                       rng=np.random.default_rng(0))  # fmt: skip
    batch = nn.next_step_batch(seqs)
    opt = nn.Adam(0.02)
    h_open = nn.fit(m, batch, opt, 300)
    h_closed = nn.fit(m, batch, opt, 700, loss_kwargs={"mix": 1.0})
    return m, seqs, h_open, h_closed


def test_jordan_training_reduces_loss(trained_jordan):
    _, _, h_open, h_closed = trained_jordan
    assert h_open[-1] < 0.1 * h_open[0]
    assert h_closed[-1] < 0.1 * h_closed[0]


def test_jordan_each_initial_context_regenerates_its_sequence(trained_jordan):
    m, seqs, _, _ = trained_jordan
    err = np.sqrt(
        ((m.generate(seqs[:, 0], 24, index=[0, 1, 2])["y"] - seqs[:, 1:]) ** 2).mean((1, 2))
    )
    assert np.all(err < 0.06), err
    err_sw = np.sqrt(
        ((m.generate(seqs[:, 0], 24, index=[1, 2, 0])["y"] - seqs[:, 1:]) ** 2).mean((1, 2))
    )
    assert np.all(err_sw > 2 * err), (err, err_sw)


def test_jordan_open_loop_uses_the_actual_sensation(trained_jordan):
    m, seqs, _, _ = trained_jordan
    out = m.forward(seqs[:, :-1], index=[0, 1, 2])
    err = np.sqrt(((out["y"] - seqs[:, 1:]) ** 2).mean())
    assert err < 0.06
    assert out["context"].shape == (3, 25, 6)
    # the initial context activations are σ(c0) on the adapted units, 0.5 elsewhere
    from scipy.special import expit

    assert np.allclose(out["context"][:, 0, :2], expit(m.params["c0"]))
    assert np.allclose(out["context"][:, 0, 2:], 0.5)


def test_jordan_recognition_recovers_the_initial_context(trained_jordan):
    """Search c0 from the neutral (0.5, 0.5) with weights frozen; it lands nearest the right one."""
    m, seqs, _, _ = trained_jordan
    c0, hist = m.infer_initial_state(seqs, iterations=300, lr=0.05)
    assert hist[-1] < 0.5 * hist[0]
    d = np.linalg.norm(c0[:, None, :] - m.params["c0"][None], axis=-1)
    assert np.array_equal(d.argmin(1), [0, 1, 2]), d


def test_jordan_recognition_fitting_only_some_dims(trained_jordan):
    """Only dim 0 counts (and dim 1 is fed from the own prediction): the dim-0 error is fitted.

    (In this toy task dim 0 alone is ambiguous, so we do not ask for the right cluster here.)
    """
    m, seqs, _, _ = trained_jordan
    c0, hist = m.infer_initial_state(seqs, mask=np.array([1, 0]), iterations=300, lr=0.05)
    assert hist[-1] < 0.3 * hist[0]
    obs = seqs.copy()
    obs[:, 1:, 1] = 0.5  # after step 0 the unobserved dim does not matter
    c0b, hist_b = m.infer_initial_state(obs, mask=np.array([1, 0]), iterations=300, lr=0.05)
    assert np.allclose(c0b, c0) and np.allclose(hist_b, hist)


def test_jordan_closed_loop_map(trained_jordan):
    m, seqs, _, _ = trained_jordan
    out = m.generate(seqs[:, 0], 8, index=[0, 1, 2])
    cl = m.closed_loop_map()
    for t in range(8):
        assert np.allclose(cl.step(out["state"][:, t]), out["state"][:, t + 1], atol=1e-12)
    assert {"io", "context", "c0"} <= set(cl.groups)
    check_closed_loop(cl, np.random.default_rng(0))


# ---------------------------------------------------------------------------------------- RNNPB
@pytest.fixture(scope="module")
def trained_rnnpb():
    seqs = sig_sequences()
    m = nn.RNNPB(2, 16, 6, 2, n_seq=3, rng=np.random.default_rng(0))
    hist = nn.fit(m, nn.next_step_batch(seqs), nn.Adam(0.02), 400)
    return m, seqs, hist


def test_rnnpb_training_learns_distinct_pb(trained_rnnpb):
    m, _, hist = trained_rnnpb
    assert hist[-1] < 0.05 * hist[0]
    pb = m.pb
    d = np.linalg.norm(pb[:, None] - pb[None], axis=-1)
    assert d[np.triu_indices(3, 1)].min() > 0.1, pb


def test_rnnpb_regression_recovers_the_pb(trained_rnnpb):
    m, seqs, _ = trained_rnnpb
    pb, hist = m.regress_pb(seqs, iterations=300, lr=0.05, optimizer="adam")
    assert hist[-1] < hist[0]
    d = np.linalg.norm(pb[:, None] - m.pb[None], axis=-1)
    assert np.array_equal(d.argmin(1), [0, 1, 2]), (pb, m.pb)


def test_rnnpb_online_regression_tracks_the_observed_sequence(trained_rnnpb):
    m, seqs, _ = trained_rnnpb
    reg = nn.OnlinePBRegressor(m, window=10, passes=20, lr=0.05, optimizer="adam")
    hist = reg.run(seqs)
    assert hist.shape == (3, 25, 2)
    d = np.linalg.norm(hist[:, -1][:, None] - m.pb[None], axis=-1)
    assert np.array_equal(d.argmin(1), [0, 1, 2]), (hist[:, -1], m.pb)


def test_rnnpb_online_dead_band(trained_rnnpb):
    """The dead band: a stream whose window error at its PB is below it keeps its PB; a stream
    above it is regressed exactly as without the band; 0 (the default) changes nothing."""
    m, seqs, _ = trained_rnnpb
    kw = dict(window=10, passes=5, lr=0.05, optimizer="adam", pb_init=np.array([0.5, 0.5]))
    plain = nn.OnlinePBRegressor(m, **kw)
    zero = nn.OnlinePBRegressor(m, dead_band=0.0, **kw)
    assert np.array_equal(plain.run(seqs), zero.run(seqs)) and zero.last_loss is None
    # every stream's window error, measured the way the band reads it (a regressor that cannot move)
    probe = nn.OnlinePBRegressor(
        m, window=10, passes=1, lr=1e-300, dead_band=1e-300, pb_init=kw["pb_init"]
    )
    losses = []
    for t in range(seqs.shape[1]):
        pooled = probe.window_loss(seqs[:, t])  # the public measure of the same window and PB
        probe.step(seqs[:, t])
        if t:
            losses.append(probe.last_loss.copy())
            # the band reads each stream's share of window_loss (equal steps per stream)
            assert np.isclose(probe.last_loss.mean(), pooled, rtol=1e-5), (t, pooled)
    losses = np.array(losses)  # (T - 1, B)
    assert np.all(losses > 0)
    # with a mask too: the band reads the masked error, as window_loss does
    mask = (np.arange(m.n_x) % 2 == 0).astype(float)
    masked = nn.OnlinePBRegressor(
        m, window=10, passes=1, lr=1e-300, dead_band=1e-300, mask=mask, pb_init=kw["pb_init"]
    )
    for t in range(seqs.shape[1]):
        pooled = masked.window_loss(seqs[:, t])
        masked.step(seqs[:, t])
        if t:
            assert np.isclose(masked.last_loss.mean(), pooled, rtol=1e-5), (t, pooled)
    huge = nn.OnlinePBRegressor(m, dead_band=10 * losses.max(), **kw)
    assert np.allclose(huge.run(seqs), 0.5)  # nothing rises above it: no PB moves
    # a band between the streams' errors at the first regressed step: only those above it move
    band = 0.5 * (losses[0].min() + losses[0].max())
    reg = nn.OnlinePBRegressor(m, dead_band=band, **kw)
    reg.step(seqs[:, 0])
    pb1, _ = reg.step(seqs[:, 1])
    above = reg.last_loss >= band
    assert above.any() and not above.all()
    assert np.allclose(pb1[~above], 0.5) and not np.allclose(pb1[above], 0.5)
    with pytest.raises(ValueError, match="dead_band"):
        nn.OnlinePBRegressor(m, dead_band=-1.0)


def test_rnnpb_online_optimizer_kwargs(trained_rnnpb):
    m, seqs, _ = trained_rnnpb
    kw = dict(window=10, passes=5, lr=0.05, optimizer="adam")
    a = nn.OnlinePBRegressor(m, **kw).run(seqs)
    b = nn.OnlinePBRegressor(m, optimizer_kwargs={"eps": 1e-8}, **kw).run(seqs)  # Adam's default
    c = nn.OnlinePBRegressor(m, optimizer_kwargs={"eps": 1e3}, **kw).run(seqs)  # tiny steps
    assert np.array_equal(a, b)
    assert np.abs(c - 0.5).max() < 0.1 * np.abs(a - 0.5).max()
    with pytest.raises(ValueError):
        nn.OnlinePBRegressor(m, optimizer_kwargs={"eps": -1.0}, **kw)


def test_rnnpb_binding_pulls_pb_toward_the_other_module(trained_rnnpb):
    m, seqs, _ = trained_rnnpb
    target = np.array([0.9, 0.1])
    free, _ = m.regress_pb(seqs[:1], iterations=100, lr=0.05, optimizer="adam")
    bound, _ = m.regress_pb(seqs[:1], iterations=100, lr=0.05, optimizer="adam",
                            pb_target=target, k_b=0.5)  # fmt: skip
    assert np.linalg.norm(bound - target) < np.linalg.norm(free - target)
    # bind_pb on the learned PB: Δρ = k_b (p_other - p)
    m2 = nn.RNNPB.from_checkpoint(*m.to_checkpoint())
    rho_before = m2.params["rho"].copy()
    m2.bind_pb(np.tile(target, (3, 1)), 0.1)
    assert np.allclose(m2.params["rho"], rho_before + 0.1 * (target - m.pb))


def test_rnnpb_closed_loop_map_and_generation(trained_rnnpb):
    m, seqs, _ = trained_rnnpb
    out = m.generate(seqs[:, 0], 8, index=[0, 1, 2])
    for k in range(3):
        cl = m.closed_loop_map(index=k)
        for t in range(8):
            assert np.allclose(cl.step(out["state"][k : k + 1, t]), out["state"][k : k + 1, t + 1])
    check_closed_loop(m.closed_loop_map(pb=np.array([0.3, 0.6])), np.random.default_rng(0))


# ---------------------------------------------------------------------------------------- MTRNN
def kohonen_like(seqs, n_cells):
    """Code a 1-D signal in [0, 1] as a softmax over n_cells prototypes (sharp: σ = 0.01)."""
    k = np.linspace(0, 1, n_cells)
    z = -((seqs[..., None] - k) ** 2) / 0.01
    e = np.exp(z - z.max(-1, keepdims=True))
    return e / e.sum(-1, keepdims=True)


@pytest.fixture(scope="module")
def trained_mtrnn():
    raw = sig_sequences(24)
    coded = np.concatenate([kohonen_like(raw[..., 0], 6), kohonen_like(raw[..., 1], 6)], -1)
    m = nn.MTRNN([("vision", 6, "softmax"), ("proprio", 6, "softmax")], n_fast=16, n_slow=4,
                 tau_io=2, tau_fast=3, tau_slow=12, n_seq=3, c0_units="slow",
                 rng=np.random.default_rng(0))  # fmt: skip
    batch = nn.next_step_batch(coded)
    opt = nn.Adam(0.03, clip=5.0)
    h1 = nn.fit(m, batch, opt, 300)
    h2 = nn.fit(m, batch, opt, 500, loss_kwargs={"mix": 0.9})
    return m, coded, h1, h2


def test_mtrnn_training_reduces_kl(trained_mtrnn):
    _, _, h1, h2 = trained_mtrnn
    assert h1[-1] < 0.1 * h1[0]
    assert h2[-1] < 0.5 * h2[0]


def test_mtrnn_closed_loop_regeneration_from_learned_intention(trained_mtrnn):
    m, coded, _, _ = trained_mtrnn
    y = m.generate(coded[:, 0], 24, index=[0, 1, 2])["y"]
    k = np.linspace(0, 1, 6)
    dec = np.stack([y[..., :6] @ k, y[..., 6:] @ k], -1)
    ref = np.stack([coded[:, 1:, :6] @ k, coded[:, 1:, 6:] @ k], -1)
    err = np.sqrt(((dec - ref) ** 2).mean((1, 2)))
    assert np.all(err < 0.08), err


def test_mtrnn_connectivity_and_closed_loop_map(trained_mtrnn):
    m, coded, _, _ = trained_mtrnn
    g = m.groups()
    W = m.params["W"]
    assert np.all(W[np.ix_(g["slow"], g["io"])] == 0) and np.all(W[np.ix_(g["io"], g["slow"])] == 0)
    assert np.all(W[np.ix_(g["vision"], g["proprio"])] == 0)
    assert np.all(m.params["W_in"][g["slow"]] == 0)
    out = m.generate(coded[:, 0], 6, index=[0, 1, 2])
    cl = m.closed_loop_map()
    for t in range(1, 6):
        assert np.allclose(cl.step(out["u"][:, t - 1]), out["u"][:, t], atol=1e-12)
    assert {"io", "fast", "slow", "vision", "proprio", "c0"} <= set(cl.groups)
    check_closed_loop(cl, np.random.default_rng(0))


def test_mtrnn_recognition_and_checkpoint(trained_mtrnn, tmp_path):
    m, coded, _, _ = trained_mtrnn
    c0, hist = m.infer_initial_state(coded, iterations=200, lr=0.1)
    assert hist[-1] < hist[0]
    m2 = nn.MTRNN.load(m.save(tmp_path / "mtrnn.npz"))
    for k in m.params:
        assert np.array_equal(m.params[k], m2.params[k])
    assert np.array_equal(m2.W_mask, m.W_mask)
    assert m2.loss(nn.next_step_batch(coded)) == m.loss(nn.next_step_batch(coded))


# ------------------------------------------------------------------------------ all models
def _models(dtype):
    rng = np.random.default_rng(0)
    return {
        "ctrnn": nn.CTRNN(2, 5, 2, tau=2.0, n_seq=3, c0_units=[0, 1], dtype=dtype, rng=rng),
        "jordan": nn.JordanCTRNN(
            2, 5, 3, tau=3.0, alpha=0.2, n_seq=3, dtype=dtype, rng=np.random.default_rng(1)
        ),  # fmt: skip
        "rnnpb": nn.RNNPB(2, 5, 3, 2, n_seq=3, dtype=dtype, rng=np.random.default_rng(2)),
        "mtrnn": nn.MTRNN(
            [("a", 2, "sigmoid")], 3, 2, n_seq=3, dtype=dtype, rng=np.random.default_rng(3)
        ),  # fmt: skip
    }


@pytest.mark.parametrize("name", ["ctrnn", "jordan", "rnnpb", "mtrnn"])
def test_float32_matches_float64_and_checkpoint_round_trip(name, tmp_path):
    batch = nn.next_step_batch(sig_sequences(12))
    m64, m32 = _models(np.float64)[name], _models(np.float32)[name]
    l64, g64 = m64.loss_and_grad(batch, mix=0.5)
    l32, g32 = m32.loss_and_grad(batch, mix=0.5)
    assert all(g.dtype == np.float32 for g in g32.values())
    assert l32 == pytest.approx(l64, rel=1e-4)
    assert m64.loss(batch, mix=0.5) == pytest.approx(l64, rel=1e-12)
    for k in g64:
        scale = np.abs(g64[k]).max()
        assert np.allclose(g32[k], g64[k], rtol=0, atol=1e-4 * max(scale, 1e-3)), k
    m2 = type(m64).load(m64.save(tmp_path / name))
    assert m2.loss_and_grad(batch, mix=0.5)[0] == l64
