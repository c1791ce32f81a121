"""The common tasks of chapter 13 (seqbook.tasks.benchmarks)."""

import numpy as np
import pytest

from seqbook.compare import metrics as M
from seqbook.tasks import benchmarks as B


@pytest.fixture(scope="module")
def tasks():
    return {n: B.make(n) for n in B.available()}


def test_every_task_is_listed_and_well_formed(tasks):
    assert B.available() == (
        "figure_eight", "shared_state", "goal_branching", "handwriting",
        "stochastic_branching", "puma_figure_eight",
    )  # fmt: skip
    for name, t in tasks.items():
        assert t.name == name
        assert t.sequences.ndim == 3 and np.all(np.isfinite(t.sequences))
        assert len(t.closed) == len(t.labels) == t.n_seq
        for j, c in enumerate(t.closed):
            if c:
                np.testing.assert_array_equal(t.sequences[j, -1], t.sequences[j, 0])
        assert name in repr(t)


def test_figure_eight_crossing_is_a_repeated_state_with_two_successors(tasks):
    t = tasks["figure_eight"]
    assert [(p.seq, p.step, p.alternatives) for p in t.ambiguous] == [
        (0, 6, ((0, 18),)), (0, 18, ((0, 6),)),
    ]  # fmt: skip
    x = t.sequences[0]
    np.testing.assert_array_equal(x[6], x[18])
    assert np.linalg.norm(x[7] - x[19]) > 0.1


def test_shared_state_and_goal_branching(tasks):
    s = tasks["shared_state"]
    mid = s.length // 2
    assert {(p.seq, p.step) for p in s.ambiguous} == {(0, mid), (1, mid), (2, mid)}
    assert np.all(s.sequences[:, mid] == s.sequences[0, mid])
    g = tasks["goal_branching"]
    assert {p.step for p in g.ambiguous} == {8}
    np.testing.assert_array_equal(g.sequences[0, :9], g.sequences[2, :9])  # identical prefix
    ends = g.sequences[:, -1]
    np.testing.assert_allclose(ends, np.array(list(B.GOALS.values())))


def test_handwriting_is_ten_lasa_shapes_with_another_demo(tasks):
    h = tasks["handwriting"]
    assert h.n_seq == 10 and h.labels == B.LASA_SHAPES
    assert h.ambiguous == ()  # the shared last state has no successor
    np.testing.assert_array_equal(h.sequences[:, -1], 0.0)
    assert h.test_sequences.shape == h.sequences.shape
    assert not np.allclose(h.test_sequences, h.sequences)  # another human stroke


def test_stochastic_paths_follow_their_chain():
    t = B.stochastic_branching(n_paths=4, n_laps=100, seed=3)
    assert t.stochastic and t.chain.P.tolist() == [list(r) for r in B.LOBE_P]
    assert M.transition_error(t, t.sequences) < 0.08
    # the hub is a state whose successor differs (the coin flip)
    assert t.ambiguous and all(np.allclose(t.sequences[p.seq, p.step], 0.5) for p in t.ambiguous)


def test_puma_eight_world_reads_its_own_states(tasks):
    t = tasks["puma_figure_eight"]
    x = t.sequences[0]
    np.testing.assert_allclose(t.world(x), x, atol=1e-9)
    assert t.judge.tolist() == [0, 1, 2]
    assert [(p.step, p.alternatives) for p in t.ambiguous] == [(6, ((0, 18),)), (18, ((0, 6),))]
    # a command whose joint angles differ: the world reads where the arm went, not the command
    cmd = x[:2].copy()
    cmd[:, 3] += 0.2
    assert np.linalg.norm(t.world(cmd)[:, :3] - x[:2, :3]) > 0.01


def test_bad_input():
    with pytest.raises(ValueError, match="divisible by 4"):
        B.figure_eight(24)
    with pytest.raises(ValueError, match="odd"):
        B.shared_state(12)
    with pytest.raises(ValueError, match="unknown benchmark task"):
        B.make("eight")
    with pytest.raises(ValueError, match="closed"):
        B._make("x", "x", np.zeros((1, 4, 2)) + np.arange(4)[None, :, None], (True,), ("a",))
    with pytest.raises(ValueError, match="shape \\(B, 15\\)|15"):
        B.puma_world(np.zeros((2, 14)))
