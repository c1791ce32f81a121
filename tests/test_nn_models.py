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
