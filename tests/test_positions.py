"""Named object positions: coordinates as documented, and every task succeeds at each of them."""

from __future__ import annotations

import numpy as np
import pytest

from seqbook.config import rng
from seqbook.tasks import tutor
from seqbook.tasks.positions import LAYOUTS, OBJECT_POSITIONS, object_position, object_positions

REST_Z = 0.22 + 0.03


def test_coordinates_as_the_papers_space_them():
    e1 = OBJECT_POSITIONS["tani2008_exp1"]
    assert e1["left"][1] > e1["centre"][1] > e1["right"][1]  # left is +y
    for k in range(1, 6):  # Fig. 5: 1 cm steps beyond the trained left position
        np.testing.assert_allclose(e1[f"left+{k}"] - e1["left"], [0.0, 0.01 * k], atol=1e-12)
    _, m = object_positions("tani2014_mtrnn")
    np.testing.assert_allclose(np.diff(m[:, 1]), -0.02, atol=1e-12)  # 5 positions, 2 cm apart
    assert len(m) == 5 and np.ptp(m[:, 0]) == 0
    names, e2 = object_positions("tani2008_exp2")
    assert names == tuple(str(i) for i in range(9))
    inside = (e2[6:8, 0] > e2[:6, 0].min()) & (e2[6:8, 0] < e2[:6, 0].max())
    assert inside.all() and e2[8, 0] > e2[:6, 0].max()  # 6, 7 between; 8 beyond
    assert object_position(3, layout="tani2008_exp2").tolist() == [0.19, 0.03]


def test_positions_are_read_only_copies():
    p = object_position("left")
    p[0] = 9.0
    assert object_position("left")[0] == 0.16
    with pytest.raises(ValueError):
        OBJECT_POSITIONS["tani2008_exp1"]["left"][0] = 1.0


def test_bad_names():
    with pytest.raises(ValueError, match="unknown layout 'tani2009'"):
        object_position("left", layout="tani2009")
    with pytest.raises(ValueError, match=r"unknown position 'middle' in layout 'tani2008_exp1'"):
        object_position("middle")
    with pytest.raises(ValueError, match="unknown position 9"):
        object_position(9, layout="tani2008_exp2")
    assert set(LAYOUTS) == set(OBJECT_POSITIONS)


@pytest.mark.parametrize("task", ["lift", "move_left", "move_right"])
def test_experiment_1_tasks_at_left_centre_right(task):
    names, xy = object_positions("tani2008_exp1", ["left", "centre", "right"])
    d = tutor.demonstrations(task, 3, rng(0), object_xy=xy)
    assert d.final["held"].all()
    dy = {"lift": 0.0, "move_left": 0.10, "move_right": -0.10}[task]
    np.testing.assert_allclose(d.final["obj_pos"][:, 1] - d.object_xy[:, 1], dy, atol=0.015)


def test_the_tutor_lifts_beyond_the_trained_left_position():
    _, xy = object_positions("tani2008_exp1", [f"left+{k}" for k in range(1, 6)])
    d = tutor.demonstrations("lift", 5, rng(1), object_xy=xy)
    assert d.final["held"].all() and (d.final["obj_pos"][:, 2] > REST_Z + 0.05).all()


@pytest.mark.parametrize("task", ["touch_both", "lift_3x", "alternate_touch_8x"])
def test_experiment_2_tasks_at_all_nine_positions(task):
    _, xy = object_positions("tani2008_exp2")
    d = tutor.demonstrations(task, 9, rng(2), object_xy=xy)
    f = d.final
    if task == "alternate_touch_8x":
        assert (f["n_touch_left"] == 4).all() and (f["n_touch_right"] == 4).all()
        assert (f["n_grasp"] == 0).all()
    else:
        assert (f["n_grasp"] == 1).all() and (f["n_release"] == 1).all()
        np.testing.assert_allclose(f["obj_pos"][:, 2], REST_Z, atol=1e-9)


def test_mtrnn_positions_lift():
    _, xy = object_positions("tani2014_mtrnn")
    d = tutor.demonstrations("lift", 5, rng(3), object_xy=xy)
    assert d.final["held"].all()


def test_carrying_between_the_chaos_task_places():
    # from each place to each other place: approach, grasp, carry, put down, release, home
    pairs = [
        (a, b) for a in ("left", "centre", "right") for b in ("left", "centre", "right") if a != b
    ]
    for a, b in pairs:
        start, goal = (
            object_position(a, layout="tani2014_chaos"),
            object_position(b, layout="tani2014_chaos"),
        )
        dy = goal[1] - start[1]
        move = ("move_left" if dy > 0 else "move_right", {"distance": abs(dy)})
        task = [
            "approach",
            "grasp",
            ("lift", {"height": 0.02}),
            move,
            "put_down",
            "release",
            "home",
        ]
        d = tutor.demonstrations(task, 1, rng(4), object_xy=start, object_sigma=0.0)
        np.testing.assert_allclose(d.final["obj_pos"][0, :2], goal, atol=0.01)
        assert d.final["obj_pos"][0, 2] == pytest.approx(REST_Z)
