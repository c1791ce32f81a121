"""seqbook.nn.reference (the teaching path) against the fast engines and against finite differences."""

import numpy as np
import pytest

from seqbook import nn
from seqbook.nn import reference as ref


def _agree(a: dict, b: dict, tol=1e-12):
    assert set(a) == set(b)
    for k in a:
        scale = max(1.0, float(np.max(np.abs(b[k]))))
        assert np.max(np.abs(a[k] - b[k])) <= tol * scale, (k, np.max(np.abs(a[k] - b[k])))


def _ctrnn(activation="tanh", readout="linear", masks=False, seed=0):
    rng = np.random.default_rng(seed)
    N = 7
    net = nn.CTRNN(
        3, N, 3, tau=[1.0, 1.5, 2.0, 4.0, 8.0, 10.0, 20.0], activation=activation, readout=readout,
        n_seq=4, c0_units=[2, 5, 6], u0=0.1, weight_scale=1.3, rng=rng,
        W_mask=(rng.uniform(size=(N, N)) < 0.7).astype(float) if masks else None,
        W_in_mask=(rng.uniform(size=(N, 3)) < 0.7).astype(float) if masks else None,
    )  # fmt: skip
    for k in ("b", "b_out", "c0"):
        net.params[k][...] = 0.4 * rng.standard_normal(net.params[k].shape)
    X = rng.uniform(0.1, 0.9, (5, 13, 3))
    mask = np.ones((5, 12))
    mask[1, 9:] = 0.0  # a shorter sequence
    batch = nn.Batch(X[:, :-1], X[:, 1:], mask=mask, index=np.array([0, 1, 2, 3, 1]))
    return net, batch


@pytest.mark.parametrize("activation, readout", [("tanh", "linear"), ("sigmoid", "sigmoid")])
@pytest.mark.parametrize("mix", [0.0, 0.5, 1.0, np.array([0.2, 0.0, 0.9])])
def test_reference_ctrnn_equals_the_engine(activation, readout, mix):
    net, batch = _ctrnn(activation, readout)
    loss, grads = net.loss_and_grad(batch, mix=mix)
    r_loss, r_grads = ref.ctrnn_loss_and_grad(net, batch, mix=mix)
    assert abs(loss - r_loss) <= 1e-12 * max(1.0, abs(loss))
    _agree(r_grads, grads)


def test_reference_ctrnn_with_masks_weights_and_forward():
    net, batch = _ctrnn(masks=True, seed=1)
    _agree(ref.ctrnn_loss_and_grad(net, batch, mix=0.3)[1], net.loss_and_grad(batch, mix=0.3)[1])
    w = np.random.default_rng(2).uniform(0, 2, (batch.B, batch.T))
    wb = nn.Batch(batch.inputs, batch.targets, mask=batch.mask, index=batch.index, weights=w)
    _agree(ref.ctrnn_loss_and_grad(net, wb)[1], net.loss_and_grad(wb)[1])
    u0 = net.initial_state(batch.index)
    fast = net.forward(batch.inputs, u_init=u0, mix=0.5)
    slow = ref.ctrnn_forward(net, batch.inputs, u0, mix=0.5)
    for k in ("u", "y", "x"):
        np.testing.assert_allclose(slow[k], fast[k], rtol=0, atol=1e-12)


@pytest.mark.parametrize("mix", [0.0, 0.6])
def test_reference_jordan_equals_the_engine(mix):
    rng = np.random.default_rng(4)
    net = nn.JordanCTRNN(4, 6, 5, tau=np.linspace(1.5, 6, 9), alpha=0.3, n_seq=3, c0_units=(0, 3),
                         rng=rng)  # fmt: skip
    for k in ("b_H", "b_U", "c0"):
        net.params[k][...] = 0.5 * rng.standard_normal(net.params[k].shape)
    X = rng.uniform(0.1, 0.9, (3, 11, 4))
    batch = nn.Batch(X[:, :-1], X[:, 1:], index=np.array([2, 0, 1]))
    loss, grads = net.loss_and_grad(batch, mix=mix)
    r_loss, r_grads = ref.jordan_loss_and_grad(net, batch, mix=mix)
    assert abs(loss - r_loss) <= 1e-12 * max(1.0, abs(loss))
    _agree(r_grads, grads)


def test_reference_gradients_equal_finite_differences():
    """The independent oracle: the reference passes are checked by central differences."""
    net, batch = _ctrnn(seed=3)

    def fun(p):
        net.params.update(p)
        return ref.ctrnn_loss_and_grad(net, batch, mix=0.5)

    report = nn.gradcheck(fun, {k: v.copy() for k, v in net.params.items()},
                          np.random.default_rng(5), n_entries=10)  # fmt: skip
    assert nn.worst(report) < 1e-6, nn.format_report(report)
    rng = np.random.default_rng(6)
    jn = nn.JordanCTRNN(3, 5, 4, tau=3.0, alpha=0.5, n_seq=2, c0_units=(1, 2), rng=rng)
    X = rng.uniform(0.1, 0.9, (2, 9, 3))
    jb = nn.Batch(X[:, :-1], X[:, 1:], index=np.array([0, 1]))

    def jfun(p):
        jn.params.update(p)
        return ref.jordan_loss_and_grad(jn, jb, mix=0.4)

    report = nn.gradcheck(jfun, {k: v.copy() for k, v in jn.params.items()}, rng, n_entries=10)
    assert nn.worst(report) < 1e-6, nn.format_report(report)


def test_reference_refuses_what_it_does_not_cover():
    net = nn.CTRNN(2, 4, 3, readout="softmax", rng=np.random.default_rng(0))
    b = nn.Batch(np.zeros((1, 3, 2)), np.full((1, 3, 3), 1 / 3))
    with pytest.raises(ValueError, match="readouts"):
        ref.ctrnn_loss_and_grad(net, b)
    pb = nn.RNNPB(3, 5, 4, n_pb=2, rng=np.random.default_rng(0))
    with pytest.raises(ValueError, match="no PB"):
        ref.jordan_loss_and_grad(pb, nn.Batch(np.full((1, 3, 3), 0.5), np.full((1, 3, 3), 0.5)))
    net2, batch = _ctrnn()
    with pytest.raises(ValueError, match="mix"):
        ref.ctrnn_loss_and_grad(net2, batch, mix=1.5)
