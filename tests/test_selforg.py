"""Tests of the self-organising sequence memory (Araújo & Barreto 2002)."""

from __future__ import annotations

import numpy as np
import pytest

from seqbook.selforg import SequenceMemory, continuation, lookup, recall, trajectory_mse
from seqbook.selforg.symbols import decode, encode


def toy_figure_eight(n: int) -> np.ndarray:
    """A closed planar figure-eight of n states (last = first) that crosses itself once."""
    ph = np.linspace(0, 2 * np.pi, n) + np.pi / 2  # starts at a lobe, away from the crossing
    x = np.stack([np.sin(ph), 0.5 * np.sin(2 * ph), np.zeros(n)], axis=1)
    x[-1] = x[0]
    return x


def letters_net(depth, fixed_context="auto", n=30):
    return SequenceMemory(n, 26, depth=depth, scaling="none", fixed_context=fixed_context, rng=1)


def test_worked_example_lateral_matrix():
    # Sec. II-F: lam = 1, K = 1; neurons 1 -> 3 -> 2 store the three states
    x = np.eye(3)
    W0 = np.zeros((3, 3 + 3 + 3))
    W0[0, :3], W0[2, :3], W0[1, :3] = [0.9, 0.1, 0.1], [0.1, 0.9, 0.1], [0.1, 0.1, 0.9]
    net = SequenceMemory(3, 3, K=1, depth=1, lam=1.0, scaling="none", W0=W0)
    (winners,) = net.learn(x)
    assert winners[:, 0].tolist() == [0, 2, 1]
    np.testing.assert_array_equal(net.M, [[0, 0, 0], [0, 0, 1], [1, 0, 0]])
    e = np.eye(3)
    np.testing.assert_array_equal(net.M @ e[0], e[2])  # M e1 = e3
    np.testing.assert_array_equal(net.M @ e[2], e[1])  # M e3 = e2
    np.testing.assert_array_equal(net.M @ e[1], 0)  # M e2 = 0: the end
    # one-shot: the winners copy the states exactly
    np.testing.assert_allclose(net.W_s[[0, 2, 1]], x, atol=1e-15)


def test_activations_decay_linearly():
    net = SequenceMemory(10, 2, K=5, a_max=1.0, a_min=0.8)
    np.testing.assert_allclose(net.activations, [1.0, 0.95, 0.9, 0.85, 0.8])
    assert SequenceMemory(10, 2, K=1).activations.tolist() == [1.0]


def test_repeated_and_shared_states_reuse_neurons():
    net = letters_net(depth=2)
    net.learn(encode("ABCDCE"))
    assert net.n_used == 5  # C is stored once
    net2 = letters_net(depth=2)
    net2.learn([encode("ABCDE"), encode("XYCWZ")])
    assert net2.n_used == 9  # the shared C is stored once
    # with K = 2 every new item takes two neurons, a repeat reuses only its first winner
    net3 = SequenceMemory(30, 26, K=2, depth=2, scaling="none", rng=1)
    net3.learn(encode("ABCDCE"))
    assert net3.n_used == 11


def test_open_trajectories_recalled_exactly():
    rng = np.random.default_rng(3)
    end = rng.uniform(size=4)
    seqs = [np.vstack([rng.uniform(size=(9, 4)), end]) for _ in range(3)]
    net = SequenceMemory(40, 4, K=1, depth=2, rng=0)
    net.learn(seqs)
    assert net.n_used == 28  # 3 x 10 states, the shared final state stored once
    for seq in seqs:
        r = recall(net, seq[0], 12)
        assert r.ended == 9
        np.testing.assert_allclose(r.states[1:], continuation(seq, 0, 12, False), atol=1e-12)
    # recall from an intermediate state, without being told its past
    r = recall(net, seqs[1][4], 5)
    np.testing.assert_allclose(r.states[1:], seqs[1][5:], atol=1e-12)


def test_crossing_resolved_by_context_only():
    seq = encode("ABCDCE")
    for depth, expect in ((0, False), (1, False), (2, True), (3, True)):
        net = letters_net(depth)
        net.learn(seq)
        r = recall(net, seq[0], 5)
        assert (decode(r.commands) == "B-C-D-C-E") is expect, depth
        assert r.tie.any() is not expect  # unresolved = an arbitrary choice between two
    # shared state of two sequences: the fixed context picks the right continuation
    seqs = [encode("ABCDE"), encode("XYCWZ")]
    for fc, expect in (("none", False), ("auto", True)):
        net = letters_net(0, fixed_context=fc)
        net.learn(seqs)
        got = [decode(recall(net, s[0], 4).commands) for s in seqs]
        assert (got == ["B-C-D-E", "Y-C-W-Z"]) is expect, fc


def test_figure_eight_cycles_and_faults_raise_error_in_order():
    x = toy_figure_eight(49)
    net = SequenceMemory(260, 3, K=5, depth=3, a_min=0.9, rng=0)
    (w,) = net.learn(x, closed=True)
    assert net.n_used == 49 * 5 - 2  # closure and crossing reuse their first winner
    T = 2 * 48
    desired = continuation(x, 0, T, True)

    def mse(n):
        r = recall(n, x[0], T)
        assert r.ended == T  # goes round twice
        return trajectory_mse(r.states[1:], desired)

    errs = [mse(net)]
    for dead in (w[[3, 13, 23, 33, 43], 0], w[:, 0], w[:, :2].ravel()):
        broken = net.copy()
        broken.disable(dead)
        errs.append(mse(broken))
    assert errs[0] < 1e-4
    assert errs[0] < errs[1] < errs[2] < errs[3]
    # the original network was not touched
    assert net.alive.all()
    # depth 0 (no time-varying context) cannot resolve the crossing
    net0 = SequenceMemory(260, 3, K=1, depth=0, rng=0)
    net0.learn(x, closed=True)
    r0 = recall(net0, x[0], T)
    assert trajectory_mse(r0.states[1:], desired) > 1e-2


def test_noise_batch_and_reproducible():
    x = toy_figure_eight(25)
    net = SequenceMemory(80, 3, K=1, depth=2, rng=0)
    net.learn(x, closed=True)

    def run(seed, sigma):
        rng = np.random.default_rng(seed)
        return recall(
            net,
            np.repeat(x[:1], 4, axis=0),
            24,
            sense=lambda s: s + sigma * rng.standard_normal(s.shape),
        )

    a, b = run(5, 0.01), run(5, 0.01)
    np.testing.assert_array_equal(a.states, b.states)
    assert a.states.shape == (4, 25, 3)
    mse_clean = trajectory_mse(run(0, 0.0).states[:, 1:], continuation(x, 0, 24, True))
    np.testing.assert_allclose(mse_clean, 0.0, atol=1e-20)
    mse_noisy = trajectory_mse(run(0, 0.3).states[:, 1:], continuation(x, 0, 24, True))
    assert np.all(mse_noisy >= 0) and mse_noisy.max() > 1e-3


def test_plant_and_projection_mapping():
    # a "plant" whose state is [p, q] with p = 2 q: search on p, read out q
    q = np.linspace(0.0, 1.0, 8)
    seq = np.stack([2 * q, q], axis=1)
    net = SequenceMemory(20, 2, K=1, depth=1, rng=0)
    net.learn(seq)
    sensed_p = np.stack([2 * q[:1], [np.nan]], axis=1)[0]
    with pytest.raises(ValueError, match="start"):
        recall(net, sensed_p, 3, search=[0])
    r = recall(net, np.array([0.0, 0.0]), 7, search=[0], plant=lambda c: c * [1.0, 1.0])
    np.testing.assert_allclose(r.commands[:, 1], q[1:], atol=1e-12)
    out = lookup(net, np.array([[2 * q[3], np.nan], [2 * q[5] + 1e-3, np.nan]]), search=[0])
    np.testing.assert_allclose(out[:, 1], [q[3], q[5]], atol=1e-12)


def test_positions_only_context_and_literal_window():
    seq = encode("ABCDCE")
    net = SequenceMemory(30, 26, depth=2, scaling="none", context_components=np.arange(26), rng=1)
    net.learn(seq)
    # the literal window [s(t-1); s(t-2)] is one step out of register with what the successors
    # stored ([s(t); s(t-1)]): at either C it is as far from both candidates, a tie
    r = recall(net, seq[0], 5, window="literal")
    assert r.tie.tolist() == [False, False, True, False, True]
    assert decode(recall(net, seq[0], 5).commands) == "B-C-D-C-E"
    net_p = SequenceMemory(30, 26, depth=2, scaling="none", context_components=[0, 1], rng=1)
    assert net_p.W_v.shape == (30, 4)


def test_scaling_stored_and_applied():
    seq = np.array([[0.0, 100.0], [1.0, 300.0], [2.0, 200.0]])
    net = SequenceMemory(10, 2, rng=0)
    net.learn(seq)
    np.testing.assert_allclose(net.lo, [0.0, 100.0])
    np.testing.assert_allclose(net.span, [2.0, 200.0])
    np.testing.assert_allclose(net.scale(seq).min(axis=0), 0.0)
    np.testing.assert_allclose(net.scale(seq).max(axis=0), 1.0)
    np.testing.assert_allclose(net.unscale(net.scale(seq)), seq)


def test_save_load_roundtrip(tmp_path):
    x = toy_figure_eight(25)
    net = SequenceMemory(130, 3, K=5, depth=3, rng=0)
    net.learn(x, closed=True)
    net.disable([7])
    path = tmp_path / "so.npz"
    net.save(path)
    net2 = SequenceMemory.load(path)
    for k in ("W_s", "W_f", "W_v", "M", "f", "alive", "lo", "span"):
        np.testing.assert_array_equal(getattr(net2, k), getattr(net, k))
    np.testing.assert_array_equal(net2.winners[0], net.winners[0])
    a = recall(net, x[0], 30).states
    np.testing.assert_array_equal(recall(net2, x[0], 30).states, a)


def test_bad_input_errors():
    with pytest.raises(ValueError, match="K"):
        SequenceMemory(3, 2, K=4)
    with pytest.raises(TypeError, match="n_neurons"):
        SequenceMemory(3.0, 2)
    with pytest.raises(ValueError, match="a_min"):
        SequenceMemory(3, 2, a_min=2.0)
    with pytest.raises(ValueError, match="fixed_context"):
        SequenceMemory(3, 2, fixed_context="middle")
    with pytest.raises(ValueError, match="W0"):
        SequenceMemory(3, 2, depth=1, W0=np.zeros((3, 2)))
    net = SequenceMemory(10, 2)
    with pytest.raises(ValueError, match="learned nothing"):
        recall(net, np.zeros(2), 3)
    with pytest.raises(ValueError, match=r"shape \(\?, 2\), got \(4, 3\)"):
        net.learn(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="finite, got nan"):
        net.learn(np.array([[0.0, np.nan], [1.0, 1.0]]))
    with pytest.raises(ValueError, match="closed"):
        net.learn(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]), closed=True)
    with pytest.raises(ValueError, match="closed must have one flag"):
        net.learn([np.zeros((3, 2)), np.ones((3, 2))], closed=[True])
    small = SequenceMemory(4, 2, K=2, rng=0)
    with pytest.raises(RuntimeError, match="too small"):
        small.learn(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]))
    net.learn(np.array([[0.0, 0.0], [1.0, 1.0]]))
    with pytest.raises(ValueError, match="n_steps"):
        recall(net, np.zeros(2), 0)
    with pytest.raises(ValueError, match="history"):
        recall(net, np.zeros(2), 2, history=np.zeros((1, 3)))
    with pytest.raises(ValueError, match="window"):
        recall(net, np.zeros(2), 2, window="future")
    with pytest.raises(ValueError, match="neurons"):
        net.disable([10])
    with pytest.raises(TypeError, match="letters"):
        encode(3)
    with pytest.raises(ValueError, match="alphabet"):
        encode("AB1")


# ------------------------------------------------------------------ the doors (#12.7)
def test_eps_zero_is_refused_at_construction_with_the_reason():
    with pytest.raises(ValueError, match=r"eps must be > 0.*bit for bit.*e\.g\. 1e-6"):
        SequenceMemory(10, 2, eps=0.0)
    with pytest.raises(ValueError, match="eps"):
        SequenceMemory(10, 2, eps=-1e-3)
    with pytest.raises(TypeError, match="eps must be a real number"):
        SequenceMemory(10, 2, eps="small")


def test_recall_from_a_start_far_from_everything_says_so():
    seq = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    # many free neurons with random weights: only the three that store items may recognise
    net = SequenceMemory(50, 2, depth=1, rng=0)
    net.learn(seq)
    r = recall(net, np.array([0.05, 0.95]), 2)
    stored = set(net.winners[0][:, 0].tolist())
    assert r.winner[0] in stored  # never a neuron that stores nothing
    # scaled units: the data span [0, 1] in both components; the nearest stored state is (1, 1)
    # or (0, 0) at distance ~0.95, so the start is far from all of them
    assert r.start_distance == pytest.approx(min(np.hypot(0.05, 0.95), np.hypot(0.95, 0.05)))
    assert recall(net, seq[0], 2).start_distance == pytest.approx(0.0, abs=1e-12)
    # the nearest stored state is the last one (no successor): the run ends at step 0, and the
    # result says which neuron recognised the start and how far it was
    r_end = recall(net, np.array([1.2, 1.1]), 3)
    assert r_end.ended == 0 and r_end.winner[0] == net.winners[0][2, 0]
    assert r_end.start_distance == pytest.approx(np.hypot(0.2, 0.1), rel=1e-9)
    assert r_end.output.tolist() == [-1, -1, -1]
    # every neuron that stores something disabled: nobody recognises, winner -1, ended 0
    broken = net.copy()
    broken.disable(net.winners[0][:, 0])
    r_none = recall(broken, seq[0], 2)
    assert r_none.ended == 0 and r_none.winner.tolist() == [-1, -1]
    assert np.isinf(r_none.start_distance)


def test_recall_fixed_context_of_the_wrong_length():
    net = SequenceMemory(10, 2, depth=1, rng=0)
    net.learn(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]))
    with pytest.raises(ValueError, match=r"c_f must have shape \(\?*.*2\)"):
        recall(net, np.zeros(2), 2, c_f=np.zeros(3))
    with pytest.raises(ValueError, match=r"c_f must have shape \(2,\) or \(2, 2\)"):
        recall(net, np.zeros((2, 2)), 2, c_f=np.zeros((3, 2)))
    ok = recall(net, np.zeros(2), 2, c_f=np.array([1.0, 1.0]))
    np.testing.assert_allclose(ok.commands, [[1.0, 0.0], [1.0, 1.0]])


def test_learn_of_a_3d_array_names_the_shape_or_takes_a_stack():
    net = SequenceMemory(40, 2, depth=1, rng=0)
    with pytest.raises(ValueError, match=r"got an array of shape \(2, 3, 4, 2\)"):
        net.learn(np.zeros((2, 3, 4, 2)))
    with pytest.raises(ValueError, match=r"shape \(\?, 2\), got \(4, 3\)"):
        net.learn(np.zeros((2, 4, 3)))
    stack = np.array([[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], [[0.5, 0.5], [0.2, 0.1], [1.0, 1.0]]])
    out = net.learn(stack)
    assert len(out) == 2 and net.n_used == 5  # the shared last state is stored once
    with pytest.raises(TypeError, match=r"got str"):
        net.learn("ABC")


def test_later_learn_outside_the_first_scaling_is_refused():
    net = SequenceMemory(40, 2, depth=1, rng=0)
    net.learn(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]))
    before = (net.W_s.copy(), net.M.copy(), net.n_used)
    with pytest.raises(ValueError, match=r"outside the scaling .* components \[1\].*fit_scaling"):
        net.learn(np.array([[0.5, 0.5], [0.5, 10.0]]))
    # the refused call changed nothing
    np.testing.assert_array_equal(net.W_s, before[0])
    np.testing.assert_array_equal(net.M, before[1])
    assert net.n_used == before[2] and len(net.sequences) == 1
    # inside the first range it learns; with the scaling fitted on everything first, too
    net.learn(np.array([[0.5, 0.5], [0.2, 0.9]]))
    wide = SequenceMemory(40, 2, depth=1, rng=0)
    wide.fit_scaling(np.array([[0.0, 0.0], [1.0, 10.0]]))
    wide.learn(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]))
    wide.learn(np.array([[0.5, 0.5], [0.5, 10.0]]))
    assert wide.n_used == 5


def test_a_refused_first_learn_leaves_no_scaling_behind():
    net = SequenceMemory(10, 2, rng=0)
    with pytest.raises(ValueError, match="closed"):
        net.learn(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]), closed=True)
    assert net.lo is None and net.n_used == 0


def test_repr_names_sizes_and_state():
    net = SequenceMemory(20, 3, K=2, depth=2, rng=0)
    assert repr(net).startswith("SequenceMemory(N=20, d=3, K=2, depth D=2")
    assert "W (20, 12) = [W_s 3 | W_f 3 | W_v 6]" in repr(net) and "0 sequence(s)" in repr(net)
    net.learn(toy_figure_eight(9), closed=True)
    assert "1 sequence(s) learned, 16 neurons used" in repr(net)  # 2 x 9 − 2 reused


def test_checkpoint_via_the_shared_mixin_refuses_a_foreign_file(tmp_path):
    from seqbook import io

    path = io.save(tmp_path / "other.npz", {"W": np.zeros((2, 2))}, {"model_class": "CTRNN"})
    with pytest.raises(ValueError, match="SequenceMemory"):
        SequenceMemory.load(path)


def test_overwrites_warn_once_per_sequence_with_the_count():
    import warnings

    net = SequenceMemory(4, 2, K=2, on_overwrite="warn", rng=0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        net.learn(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]]))
    msgs = [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)]
    assert len(msgs) == 1 and "of 4 items overwrote neurons" in msgs[0], msgs
    assert net.n_overwrites >= 1
