"""The tasks of chapter 10 (seqbook.tasks.mtrnn_tasks): the tutor performs them, the judge reads
them from the world's record, and a broken performance is judged as broken."""

from __future__ import annotations

import numpy as np
import pytest

from seqbook.robots import humanoid as hum
from seqbook.tasks import mtrnn_tasks as mt


def _judge(task, d, **kw):
    return mt.judge(task, obj_pos=d.obj_pos, events=d.events, held=d.held, sense=d.sense,
                    hands=d.hands, lengths=d.lengths, **kw)  # fmt: skip


@pytest.fixture(scope="module")
def demos():
    rng = np.random.default_rng(0)
    return {k: mt.demonstrations(k, rng, positions=["4"]) for k in mt.TASKS}


@pytest.mark.parametrize("task", sorted(mt.TASKS))
def test_the_tutor_performs_every_task(demos, task):
    j = _judge(task, demos[task])
    assert j["success"].all(), j["symbols"]
    assert j["symbols"][0] == mt.EXPECTED[task]
    assert (j["count_error"] == 0).all() and (j["aborted"] == 0).all()


def test_a_task_is_not_mistaken_for_another(demos):
    for task in mt.TASKS:
        for other in mt.TASKS:
            if other != task:
                assert not _judge(other, demos[task])["success"].any(), (task, other)


def _synthetic(z_bumps, *, T=200, amp=0.05):
    """An object that is grasped, lifted ``len(z_bumps)`` times to ``amp * bump``, released."""
    B = 1
    obj = np.zeros((B, T, 3))
    obj[..., 0], obj[..., 2] = 0.16, 0.7
    held = np.zeros((B, T), bool)
    held[:, 10:190] = True
    ev = {e: np.zeros((B, T), bool) for e in hum.EVENTS}
    ev["grasp"][:, 10] = True
    ev["release"][:, 190] = True
    for i, b in enumerate(z_bumps):
        t0 = 20 + 40 * i
        obj[:, t0 : t0 + 20, 2] += amp * b * np.sin(np.linspace(0, np.pi, 20))
    sense = np.tile(hum.scale_joints(np.r_[0.0, 0.0, hum.HOME]), (B, T, 1))
    return dict(obj_pos=obj, events=ev, held=held, sense=sense)


def test_counts_are_read_from_the_object_height():
    assert mt.judge(1, **_synthetic([1, 1, 1]))["success"].all()
    j = mt.judge(1, **_synthetic([1, 1, 1, 1]))
    assert not j["success"].any() and j["count_error"].tolist() == [1]
    j = mt.judge(1, **_synthetic([1, 1]))
    assert not j["success"].any() and j["count_error"].tolist() == [1]


def test_an_unfinished_primitive_is_counted_as_aborted():
    j = mt.judge(1, **_synthetic([1, 0.52, 1, 1]))  # one lift stops short of 60 %
    assert j["aborted"].tolist() == [1] and j["success"].all()
    j = mt.judge(1, **_synthetic([1, 0.3, 1, 1]))  # a twitch is no primitive at all
    assert j["aborted"].tolist() == [0]


def test_a_robot_that_does_not_return_home_fails():
    rec = _synthetic([1, 1, 1])
    rec["sense"][:, -5:, 2:] = hum.scale_joints(np.r_[0.0, 0.0, hum.IK_REST])[2:]
    j = mt.judge(1, **rec)
    assert not j["success"].any() and j["sequence_ok"].all() and not j["home"].any()


def test_a_dropped_object_breaks_the_sequence():
    rec = _synthetic([1, 1, 1])
    rec["events"]["release"][:, 50] = True  # let go during the second lift
    assert not mt.judge(1, **rec)["success"].any()


@pytest.mark.parametrize("name", ["single", "chained"])
def test_no_basic_set_teaches_a_novel_transition(name):
    try:
        mt.use_basic_set(name)
        basic = set().union(*(mt.transitions(k) for k in mt.BASIC_TASKS))
        assert ("UD", "LR") in mt.transitions(6) and ("R", "TL") in mt.transitions(7)
        assert ("UD", "LR") not in basic and ("R", "TL") not in basic
        for k in mt.BASIC_TASKS:  # in the tutor's chain too: no hover right after a release
            names = [p if isinstance(p, str) else p[0] for p in mt.TASKS[k]]
            assert ("release", "hover") not in set(zip(names[:-1], names[1:])), (name, k)
    finally:
        mt.use_basic_set("single")


def test_the_chained_set_changes_between_different_primitives():
    """Four of its five basic tasks change between two different primitives (the clap task, the
    paper's one without the object, repeats one), none three times; the tutor performs them all
    and the judge reads them."""
    moves = {"UD", "LR", "FB", "CL", "TL"}
    kinds = {k: {s for s, _ in mt._counts(w) if s in moves} for k, (_, w) in mt.CHAINED_SET.items()}
    assert [k for k in mt.BASIC_TASKS if len(kinds[k]) == 2] == [1, 2, 3, 5] and kinds[4] == {"CL"}
    for k, (_, want) in mt.CHAINED_SET.items():
        assert max(n for s, n in mt._counts(want) if s in moves) <= 2 or k == 4
    try:
        mt.use_basic_set("chained")
        assert mt.EXPECTED[1] == ("G", "UD", "UD", "FB", "FB", "R")
        assert mt.EXPECTED[6] == ("G", "UD", "UD", "UD", "LR", "LR", "LR", "R")
        rng = np.random.default_rng(0)
        for k in mt.BASIC_TASKS:
            d = mt.demonstrations(k, rng, positions=["0"])
            assert _judge(k, d)["success"].all(), (k, _judge(k, d)["symbols"])
            others = [o for o in mt.BASIC_TASKS if o != k]
            assert not any(_judge(o, d)["success"].any() for o in others), k
    finally:
        mt.use_basic_set("single")
    assert mt.EXPECTED[1] == ("G", "UD", "UD", "UD", "R") and mt.EXPECTED[5] == ("TL", "TL")
    assert mt.TASKS[1] == mt.SINGLE_PRIMITIVE_SET[1][0]
    with pytest.raises(ValueError, match="name must be one of"):
        mt.use_basic_set("paper")


def test_symbols_map_the_tutor_labels():
    assert mt.primitive_symbols(("approach", "lift", "put_down", "clap", "home")) == (
        "reach", "UD", "UD", "CL", "home",
    )  # fmt: skip


def test_bad_input():
    with pytest.raises(ValueError, match="task must be one of"):
        mt.judge(8, **_synthetic([1]))
    rec = _synthetic([1])
    del rec["events"]["clap"]
    with pytest.raises(ValueError, match="clap"):
        mt.judge(1, **rec)
    with pytest.raises(ValueError, match="obj_pos"):
        mt.read_symbols(np.zeros((1, 5, 2)), {}, np.zeros((1, 5), bool))
