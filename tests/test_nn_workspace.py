"""The models reuse work arrays across calls; what they return must never alias them."""

import numpy as np
import pytest

import seqbook.nn as snn
from seqbook.nn.activations import softmax_groups


def _models(rng):
    groups = [("v", 4, "softmax"), ("p", 3, "softmax")]
    return [
        (snn.CTRNN(2, 5, 2, tau=3.0, rng=rng), 0.3),
        (snn.MTRNN(groups, n_fast=4, n_slow=2, rng=rng), None),
        (snn.RNNPB(2, 5, 3, 2, n_seq=2, rng=rng), 0.3),
        (snn.JordanCTRNN(2, 5, 3, tau=2.0, n_seq=2, rng=rng), 0.3),
    ]


@pytest.mark.parametrize("k", range(4))
@pytest.mark.parametrize("B", [1, 3])
def test_forward_results_survive_the_next_call(k, B):
    rng = np.random.default_rng(0)
    model, x_val = _models(rng)[k]
    n_in = model.n_in
    if x_val is None:  # MTRNN: softmax inputs
        x1 = softmax_groups(rng.normal(size=(B, 6, n_in)), [4, 3])
        x2 = softmax_groups(rng.normal(size=(B, 6, n_in)), [4, 3])
    else:
        x1 = rng.uniform(0.2, 0.8, size=(B, 6, n_in))
        x2 = rng.uniform(0.2, 0.8, size=(B, 6, n_in))
    idx = np.zeros(B, dtype=int)
    out1 = model.forward(x1, index=idx)
    kept = {key: np.array(v, copy=True) for key, v in out1.items()}
    out2 = model.forward(x2, index=idx)
    for key, v in out1.items():
        np.testing.assert_array_equal(v, kept[key], err_msg=f"{type(model).__name__} {key}")
    assert any(not np.allclose(out1[key], out2[key]) for key in out1)


def test_loss_and_grad_is_repeatable_and_leaves_returned_grads_alone():
    rng = np.random.default_rng(1)
    for model, _ in _models(rng):
        seqs = rng.uniform(0.2, 0.8, size=(2, 8, model.n_in))
        if isinstance(model, snn.MTRNN):
            seqs = softmax_groups(seqs * 3.0, [4, 3])
        batch = snn.next_step_batch(seqs, index=[0, 0])
        loss1, g1 = model.loss_and_grad(batch)
        kept = {key: v.copy() for key, v in g1.items()}
        other = snn.next_step_batch(seqs[:, ::-1].copy(), index=[0, 0])
        model.loss_and_grad(other)
        loss2, g2 = model.loss_and_grad(batch)
        assert loss1 == loss2
        for key in g1:
            np.testing.assert_array_equal(g1[key], kept[key])
            np.testing.assert_array_equal(g1[key], g2[key])


def test_online_pb_regressor_context_is_not_overwritten():
    rng = np.random.default_rng(2)
    net = snn.RNNPB(2, 6, 3, 2, n_seq=1, rng=rng)
    reg = snn.OnlinePBRegressor(net, window=4, passes=2, lr=0.1)
    obs = rng.uniform(0.2, 0.8, size=(1, 8, 2))
    for t in range(6):
        reg.step(obs[:, t])
    ctx = [c.copy() for c in reg.ctx]
    net.forward(rng.uniform(0.2, 0.8, size=(1, 4, 2)))  # same shapes: reuses the work arrays
    for a, b in zip(ctx, reg.ctx):
        np.testing.assert_array_equal(a, b)
