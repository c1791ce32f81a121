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
    from seqbook.experiments import CLAIM_KEYS, check_declared

    check_declared(bb, quick)
    m = quick.metrics
    assert m["gradcheck_max_rel_error"] < 1e-6
    for key in ("open_trained_closed_loop_rmse", "closed_trained_closed_loop_rmse"):
        assert len(m[key]) == 4 and all(0 < v < 1 for v in m[key])
    # the quick scale trains too little for the claims, but what it computes is consistent:
    # the swapped initial states regenerate the wrong sequence, far from its own
    assert min(m["swapped_c0_closed_loop_rmse"]) > max(m["closed_trained_closed_loop_rmse"])
    assert quick.arrays["lag_nmse"].shape == (2, 2, 1)
    assert np.all((quick.arrays["lag_nmse"] > 0) & (quick.arrays["lag_nmse"] < 10))
    assert m["loop_seeds"] == [0]
    assert len(m["closed_vs_open_training_per_seed"]) == 1
    assert quick.claim_ids == bb.CLAIMS
    for c in quick.claims:
        assert set(c) == set(CLAIM_KEYS) and c["source"] and c["criterion"]
    # the gradient and the decay claims are properties of the code and the untrained networks:
    # they hold at every scale
    assert quick.claim("gradient_exact")["holds"]
    assert quick.claim("slow_units_carry_error")["holds"]


# ------------------------------------------------------------- each headline claim can fail
def _claims_with(quick, **changes):
    from seqbook.experiments import Result

    res = Result()
    res.metrics.update(quick.metrics)
    res.metrics.update(changes)
    bb._add_claims(res)
    return res


def test_gradient_claim_fails_for_a_wrong_gradient(quick):
    from seqbook.nn import gradcheck, worst

    rng = config.rng(0)
    net = bb.initial_state_net(0)
    batch = bb.next_step_batch(bb.sequences(12)[:, :8])

    def wrong(p):  # the backward pass without the leak term would be off by more; 1 % suffices
        loss, g = net.loss_and_grad(batch)
        return loss, {k: 1.01 * v for k, v in g.items()}

    err = worst(gradcheck(wrong, net.params, rng, n_entries=4))
    claim = _claims_with(quick, gradcheck_max_rel_error=err).claim("gradient_exact")
    assert err > 1e-3 and not claim["holds"]


def test_initial_state_claims_fail_without_training_or_with_one_shared_c0(quick):
    seqs = bb.sequences(60)
    net, _ = bb.train_initial_states(seqs, 1.0, 3, seed=0)  # (almost) untrained
    own = bb.closed_loop_rmse(net, seqs)
    res = _claims_with(quick, closed_trained_closed_loop_rmse=own.tolist())
    assert not res.claim("own_initial_state_regenerates")["holds"]
    # one c0 shared by all sequences: a swap changes nothing, so it cannot select
    net.params["c0"][:] = net.params["c0"].mean(axis=0)
    own = bb.closed_loop_rmse(net, seqs)
    swapped = bb.closed_loop_rmse(net, seqs, index=np.array([1, 0, 3, 2]))
    res = _claims_with(
        quick,
        closed_trained_closed_loop_rmse=own.tolist(),
        swapped_c0_closed_loop_rmse=swapped.tolist(),
    )
    assert not res.claim("initial_state_selects")["holds"]


def test_loop_claims_fail_when_their_ingredient_is_removed(quick):
    # compounding is about open-loop training: a closed-loop-trained net does not compound 3x
    res = _claims_with(quick, open_trained_compound_per_seed=[1.4, 2.0])
    assert not res.claim("open_loop_errors_compound")["holds"]
    # the same training twice: ratio 1, below the margin
    res = _claims_with(quick, closed_vs_open_training_per_seed=[1.0, 1.0, 1.0])
    assert not res.claim("closed_loop_training_helps")["holds"]
    # one lucky seed of four is not a majority
    res = _claims_with(quick, closed_vs_open_training_per_seed=[2.0, 0.8, 0.9, 1.1])
    assert not res.claim("closed_loop_training_helps")["holds"]
    res = _claims_with(quick, closed_vs_open_training_per_seed=[2.0, 1.3, 0.9])
    assert res.claim("closed_loop_training_helps")["holds"]


def test_recognition_claim_fails_without_the_search(quick):
    seqs = bb.sequences(60)
    net, _ = bb.train_initial_states(seqs, 1.0, 200, seed=0)
    u = net.initial_state(np.array([0]))
    u[:, bb.C0_UNITS] = 0.0  # the neutral start, never searched
    rmse = float(bb.closed_loop_rmse(net, seqs[2:3], u_init=u)[0])
    nearest = int(np.argmin(np.linalg.norm(net.params["c0"], axis=1)))
    res = _claims_with(quick, recognised_rmse=rmse, recognised_c0_nearest=nearest)
    assert not res.claim("recognition_by_initial_state")["holds"]


def test_tau_claims_fail_when_every_unit_has_the_same_tau(quick):
    x = config.rng(3).standard_normal((41, 1))
    slopes = [bb.decay_slope(bb.error_decay(bb.decay_network(2.0), x, 40)) for _ in range(5)]
    res = _claims_with(quick, decay_slope_per_step=slopes)
    assert not res.claim("slow_units_carry_error")["holds"]
    res = _claims_with(quick, lag_taus=[1.0, 1.0], longest_lag=[20.0, 20.0])
    assert not res.claim("slow_units_longer_lags")["holds"]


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
    # with recurrence the share is not the leak alone (the test above could not pass by accident)
    rec = bb.decay_network(4.0, seed=0, n_hidden=8)
    d2 = bb.error_decay(rec, config.rng(0).standard_normal((21, 1)), 20)
    assert np.max(np.abs(d2 / d2[0] - 0.75 ** np.arange(20))) > 1e-3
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


def test_the_trainings_are_one_resumable_sweep_whose_result_does_not_depend_on_workers(
    quick, tmp_path
):
    """Two loky workers and a cache give the in-process run's result bit for bit (the loop pairs
    and every lag cell are their own tasks), and a second run loads them."""
    tasks = bb.sweep_tasks("paper", 0)
    assert [t["kind"] for t in tasks].count("pair") == 6 and len(tasks) == 6 + 3 * 7
    with pytest.raises(ValueError, match="kind must be"):
        bb.train_task("decay", "quick", 0)
    with pytest.raises(ValueError, match="needs tau and lag"):
        bb.train_task("lag", "quick", 0)
    one = quick
    two = bb.run("quick", seed=0, progress=False, jobs=2, cache_dir=tmp_path)
    assert len(list(tmp_path.glob("*.npz"))) == len(bb.sweep_tasks("quick", 0))
    assert two.metrics == one.metrics
    for k in ("lag_nmse", "history_open", "generated_closed", "c0_recognised"):
        np.testing.assert_array_equal(two.arrays[k], one.arrays[k])
    again = bb.run("quick", seed=0, progress=False, cache_dir=tmp_path)
    np.testing.assert_array_equal(
        again.arrays["train_cpu_seconds"], two.arrays["train_cpu_seconds"]
    )
