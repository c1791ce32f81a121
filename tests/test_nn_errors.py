"""Bad input to seqbook.nn raises ValueError/TypeError naming the argument; divergence stops fit."""

from __future__ import annotations

import numpy as np
import pytest

import seqbook.nn as nn


def small_ctrnn(**kw):
    return nn.CTRNN(2, 4, 2, rng=np.random.default_rng(0), **kw)


def good_batch(B=2, T=5, n=2):
    rng = np.random.default_rng(0)
    return nn.Batch(rng.uniform(0.2, 0.8, (B, T, n)), rng.uniform(0.2, 0.8, (B, T, n)))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(tau=0.5), r"tau must be >= 1.*0\.5"),
        (dict(tau=[1.0, 2.0]), r"tau must be a scalar or have shape \(4,\)"),
        (dict(tau=np.nan), r"tau must be >= 1"),
        (dict(activation="relu"), r"activation must be one of \['tanh', 'sigmoid'\], got 'relu'"),
        (dict(readout="tanh"), r"readout must be one of"),
        (dict(W_mask=np.ones((3, 3))), r"W_mask must have shape \(4, 4\), got \(3, 3\)"),
        (dict(W_mask=np.full((4, 4), 0.5)), r"W_mask must contain only 0 and 1"),
        (dict(c0_units=[7]), r"c0_units must be distinct indices in \[0, 4\)"),
        (dict(dtype=np.int32), r"dtype must be float32 or float64"),
    ],
)
def test_ctrnn_constructor_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        small_ctrnn(**kwargs)


def test_other_constructor_errors():
    with pytest.raises(ValueError, match=r"tau must be >= 1"):
        nn.JordanCTRNN(2, 3, 2, tau=0.9)
    with pytest.raises(ValueError, match=r"alpha must be a finite number > 0"):
        nn.JordanCTRNN(2, 3, 2, alpha=0.0)
    with pytest.raises(ValueError, match=r"tau_slow must be >= 1"):
        nn.MTRNN([("v", 3, "softmax")], 2, 2, tau_slow=0.5)
    with pytest.raises(ValueError, match=r"kind of output group 'v' must be one of"):
        nn.MTRNN([("v", 3, "relu")], 2, 2)
    with pytest.raises(ValueError, match=r"n_pb must be an integer >= 1"):
        nn.RNNPB(2, 3, 2, 0)
    with pytest.raises(ValueError, match=r"output group names must be distinct"):
        nn.MTRNN([("slow", 3, "softmax")], 2, 2)


def test_batch_errors():
    x = np.zeros((2, 5, 2))
    with pytest.raises(ValueError, match=r"inputs must have 3 dimensions.*got shape \(5, 2\)"):
        nn.Batch(np.zeros((5, 2)), x)
    with pytest.raises(ValueError, match=r"targets must have shape \(2, 5, \?\), got \(2, 4, 2\)"):
        nn.Batch(x, np.zeros((2, 4, 2)))
    with pytest.raises(ValueError, match=r"mask must have shape \(2, 5\), got \(2, 4\)"):
        nn.Batch(x, x, np.ones((2, 4)))
    with pytest.raises(ValueError, match=r"mask must contain only 0 and 1"):
        nn.Batch(x, x, np.full((2, 5), 0.5))
    bad = x.copy()
    bad[1, 3, 0] = np.nan
    with pytest.raises(ValueError, match=r"inputs must be finite, got nan at index \(1, 3, 0\)"):
        nn.Batch(bad, x)
    bad[1, 3, 0] = np.inf
    with pytest.raises(ValueError, match=r"targets must be finite, got inf"):
        nn.Batch(x, bad)
    with pytest.raises(ValueError, match=r"index must be integers of shape \(2,\)"):
        nn.Batch(x, x, index=[0, 1, 2])


def test_model_input_errors():
    m = small_ctrnn(n_seq=2, c0_units=[0])
    with pytest.raises(
        ValueError, match=r"batch.inputs must have shape \(B, T, 2\), got \(2, 5, 3\)"
    ):
        m.loss_and_grad(good_batch(n=3))
    with pytest.raises(TypeError, match=r"batch must be a seqbook.nn.Batch"):
        m.loss_and_grad(np.zeros((2, 5, 2)))
    with pytest.raises(ValueError, match=r"index must lie in \[0, n_seq=2\)"):
        b = good_batch(B=3)
        m.loss_and_grad(nn.Batch(b.inputs, b.targets, index=[0, 1, 2]))
    with pytest.raises(ValueError, match=r"mix must lie in \[0, 1\]"):
        m.loss_and_grad(good_batch(), mix=1.5)
    with pytest.raises(ValueError, match=r"feedback_grad must be one of \['exact', 'paper'\]"):
        m.loss_and_grad(good_batch(), mix=0.5, feedback_grad="approx")
    with pytest.raises(ValueError, match=r"inputs must be finite"):
        m.forward(np.full((1, 3, 2), np.nan))
    with pytest.raises(ValueError, match=r"u_init must have shape \(1, 4\)"):
        m.forward(np.zeros((1, 3, 2)), u_init=np.zeros((1, 5)))
    with pytest.raises(ValueError, match=r"mask must have shape \(2,\) \(observed dims\)"):
        m.infer_initial_state(np.zeros((2, 6, 2)), mask=np.ones(3))
    m3 = nn.CTRNN(3, 4, 2)
    with pytest.raises(ValueError, match=r"needs n_in == n_out"):
        m3.loss_and_grad(nn.Batch(np.zeros((1, 3, 3)), np.zeros((1, 3, 2))), mix=0.5)
    with pytest.raises(ValueError, match=r"closed_loop_map without x needs n_in == n_out"):
        m3.closed_loop_map()


def test_jordan_and_mtrnn_input_errors():
    j = nn.JordanCTRNN(2, 3, 2)
    with pytest.raises(ValueError, match=r"inputs\[:, 0\] must lie in \(0, 1\)"):
        j.loss_and_grad(nn.Batch(np.zeros((1, 3, 2)), np.zeros((1, 3, 2))))
    mt = nn.MTRNN([("v", 3, "softmax")], 2, 2)
    with pytest.raises(ValueError, match=r"targets of softmax group 'v' must be distributions"):
        mt.loss_and_grad(nn.Batch(np.zeros((1, 3, 3)), np.full((1, 3, 3), 0.5)))
    r = nn.RNNPB(2, 3, 2, 2)
    with pytest.raises(ValueError, match=r"k_b > 0 needs pb_target"):
        r.regress_pb(np.full((1, 4, 2), 0.5), k_b=0.1)
    with pytest.raises(TypeError, match=r"model must be an RNNPB"):
        nn.OnlinePBRegressor(j)


def test_optimizer_and_gradcheck_errors():
    with pytest.raises(ValueError, match=r"lr must be a finite number > 0, got -1"):
        nn.SGD(lr=-1)
    with pytest.raises(ValueError, match=r"momentum must be in \[0, 1\)"):
        nn.SGD(lr=0.1, momentum=1.0)
    with pytest.raises(ValueError, match=r"grads\['W'\] has shape \(2,\), expected"):
        nn.Adam().step({"W": np.zeros(3)}, {"W": np.zeros(2)})
    with pytest.raises(TypeError, match=r"rng must be a numpy.random.Generator"):
        nn.gradcheck(lambda p: (0.0, p), {"W": np.zeros(2)}, rng=0)


def test_fit_stops_on_divergence_naming_epoch_and_parameter():
    m = small_ctrnn()
    batch = good_batch()

    class Poison(nn.SGD):
        """SGD that writes inf into W at its 3rd step (epoch 2)."""

        n = 0

        def step(self, params, grads, keys=None):
            super().step(params, grads, keys)
            self.n += 1
            if self.n == 3:
                params["W"][0, 0] = np.inf

    with pytest.raises(FloatingPointError, match=r"epoch 2: parameter 'W' became non-finite"):
        nn.fit(m, batch, Poison(lr=0.01), 10)
    # a huge learning rate makes the loss overflow: the error names the epoch and a parameter
    m2 = small_ctrnn(activation="sigmoid")
    with (
        np.errstate(all="ignore"),
        pytest.raises(FloatingPointError, match=r"epoch \d+: .*(parameter|gradient of)"),
    ):
        nn.fit(m2, nn.Batch(batch.inputs * 1e150, batch.targets), nn.SGD(lr=1e300), 20)


def test_checkpoint_of_another_model_is_refused(tmp_path):
    p = small_ctrnn().save(tmp_path / "c")
    with pytest.raises(ValueError, match=r"checkpoint holds model_class 'CTRNN', expected 'MTRNN'"):
        nn.MTRNN.load(p)
