"""Chapter 03 experiment (bptt_basics): measurements at quick scale, agreement checks, errors."""

from __future__ import annotations

import numpy as np
import pytest

from seqbook import config
from seqbook.experiments import EXPERIMENTS
from seqbook.experiments import bptt_basics as bb


@pytest.fixture(scope="module")
def quick():
    return bb.run("quick", seed=0, progress=False)


def test_registered():
    assert "bptt_basics" in EXPERIMENTS
    assert bb.DESCRIPTION


def test_quick_run_measures_everything(quick):
    m = quick.metrics
    assert m["gradcheck_max_rel_error"] < 1e-6
    for key in ("open_trained_closed_loop_rmse", "closed_trained_closed_loop_rmse"):
        assert len(m[key]) == 4 and np.all(np.isfinite(m[key]))
    assert np.isfinite(m["recognised_rmse"])
    assert len(m["decay_slope_per_step"]) == len(m["decay_taus"])
    assert quick.arrays["lag_nmse"].shape == (2, 2, 1)
    assert len(quick.claims) == 8
    assert quick.claims[0]["holds"]
    # the decay claim is a property of the untrained networks and holds at every scale
    assert quick.claims[6]["holds"]


def test_sequences_share_their_first_point():
    s = bb.sequences(40)
    assert s.shape == (4, 41, 2)
    np.testing.assert_allclose(s[:, 0], 0.0, atol=1e-12)
    assert np.min(np.abs(s[:, 5] - s[0, 5]).sum(-1)[1:]) > 0.05  # they part early


def test_error_decay_equals_jacobian_products():
    net = bb.decay_network(5.0, seed=1, n_hidden=12)
    x = config.rng(2).standard_normal((31, 1))
    d = bb.error_decay(net, x, 30)
    out = net.forward(x[None])
    U, Y = out["u"][0], out["y"][0]
    clm = net.closed_loop_map(np.zeros(1))
    a = np.tanh(U[-1])
    delta = (net.params["W_out"].T @ (2.0 * (Y[-1] - (Y[-1] - 1.0)))) * (1 - a**2)
    ref = []
    for k in range(1, 31):
        delta = clm.jacobian(U[-1 - k][None])[0].T @ delta
        ref.append(np.linalg.norm(delta))
    np.testing.assert_allclose(d, ref, rtol=1e-9)


def test_error_decay_without_recurrence_is_the_leak():
    net = bb.decay_network(4.0, seed=0, n_hidden=8)
    net.params["W"][:] = 0.0
    d = bb.error_decay(net, config.rng(0).standard_normal((21, 1)), 20)
    np.testing.assert_allclose(d / d[0], 0.75 ** np.arange(20), rtol=1e-10)
    assert bb.decay_slope(d) == pytest.approx(np.log(0.75), rel=1e-9)


def test_longest_lag():
    lags = np.array([5, 10, 20])
    nmse = np.array([[[0.1, 0.2, 0.9], [0.1, 0.9, 0.8], [0.1, 0.1, 0.1]], [[0.9] * 3] * 3])
    np.testing.assert_array_equal(bb.longest_lag(lags, nmse), [5, 0])


def test_recall_task_shapes_and_mask():
    batch, cue = bb.recall_task(config.rng(0), 5, 7)
    assert batch.inputs.shape == (5, 8, 1)
    np.testing.assert_array_equal(batch.inputs[:, 0, 0], cue)
    np.testing.assert_array_equal(batch.mask.sum(axis=1), 1)
    np.testing.assert_array_equal(batch.targets[:, -1, 0], cue)


def test_bad_input_is_refused():
    net = bb.decay_network(2.0, n_hidden=4)
    with pytest.raises(ValueError, match="k_max"):
        bb.error_decay(net, np.zeros((5, 1)), 5)
    with pytest.raises(ValueError, match="inputs"):
        bb.error_decay(net, np.zeros((5, 2)), 2)
    with pytest.raises(TypeError, match="net"):
        bb.error_decay("net", np.zeros((5, 1)), 2)
    with pytest.raises(ValueError, match="lag"):
        bb.recall_task(config.rng(0), 3, 0)
    with pytest.raises(ValueError, match="T"):
        bb.sequences(1)


def test_rnn_figures_draw_and_refuse_bad_shapes():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from seqbook.viz import rnn as rv

    fig, axes = plt.subplots(1, 5)
    s = bb.sequences(20)
    rv.trajectory_2d(axes[0], s[0], s[0, 1:])
    assert len(axes[0].lines) == 3
    rv.error_over_time(axes[1], {"a": np.linspace(1, 2, 5)})
    rv.error_decay(axes[2], np.arange(1, 4), np.array([[2.0, 1.0, 0.5]]), [1.0])
    np.testing.assert_allclose(axes[2].lines[0].get_ydata(), [1.0, 0.5, 0.25])
    rv.lag_sweep(axes[3], [5, 10], np.ones((2, 2, 3)), [1.0, 4.0])
    rv.initial_states(axes[4], np.zeros((3, 4)), recognised=np.ones(4))
    with pytest.raises(ValueError, match="norms"):
        rv.error_decay(axes[2], np.arange(3), np.ones((2, 3)), [1.0])
    with pytest.raises(ValueError, match="nmse"):
        rv.lag_sweep(axes[3], [5, 10], np.ones((2, 3, 1)), [1.0, 4.0])
    with pytest.raises(ValueError, match="target"):
        rv.trajectory_2d(axes[0], np.zeros(5))
    plt.close(fig)
