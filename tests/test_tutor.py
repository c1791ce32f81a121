"""The scripted tutor: every primitive run in the simulated world and judged there."""

from __future__ import annotations

import numpy as np
import pytest

from seqbook.config import rng
from seqbook.robots import humanoid as H
from seqbook.tasks import tutor
from seqbook.tasks.minjerk import minjerk_profile

B = 6
REST_Z = 0.22 + 0.03  # the box and the ball rest with their centre 3 cm above the table


def _run(task, seed=11, **kw):
    return tutor.demonstrations(task, B, rng(seed), **kw)


def _onsets(flags):
    prev = np.concatenate([np.zeros_like(flags[:, :1]), flags[:, :-1]], axis=1)
    return flags & ~prev


# ------------------------------------------------------------------ primitives, judged
def test_lift():
    d = _run("lift")
    f = d.final
    assert f["held"].all()
    np.testing.assert_allclose(f["obj_pos"][:, 2] - REST_Z, 0.06, atol=0.006)
    np.testing.assert_allclose(f["obj_pos"][:, :2], d.object_xy, atol=0.015)


@pytest.mark.parametrize(
    "name, axis, dist",
    [
        ("move_left", 1, 0.10),
        ("move_right", 1, -0.10),
        ("move_forward", 0, 0.04),
        ("move_backward", 0, -0.04),
    ],
)
def test_move_while_held(name, axis, dist):
    d = _run(["approach", "grasp", ("lift", {"height": 0.02}), name])
    f = d.final
    assert f["held"].all() and (f["n_release"] == 0).all()
    moved = f["obj_pos"][:, axis] - d.object_xy[:, axis]
    np.testing.assert_allclose(moved, dist, atol=0.01)
    other = f["obj_pos"][:, 1 - axis] - d.object_xy[:, 1 - axis]
    assert np.abs(other).max() < 0.015


def test_put_down_ten_cm_to_the_left():
    d = _run("put_left")
    f = d.final
    assert not f["held"].any()
    assert (f["n_grasp"] == 1).all() and (f["n_release"] == 1).all()
    np.testing.assert_allclose(f["obj_pos"][:, 1] - d.object_xy[:, 1], 0.10, atol=0.008)
    np.testing.assert_allclose(f["obj_pos"][:, 0], d.object_xy[:, 0], atol=0.015)
    np.testing.assert_allclose(f["obj_pos"][:, 2], REST_Z, atol=1e-9)  # on the table
    # it stays where it was put: constant over the final home movement
    last = d.labels == d.label_names.index("home")
    z = np.where(last, d.obj_pos[..., 1], np.nan)
    np.testing.assert_allclose(np.nanmax(z, axis=1) - np.nanmin(z, axis=1), 0.0, atol=1e-12)


def test_touch_with_one_hand():
    d = _run(["hover", "touch_right", "home"])
    f = d.final
    assert (f["n_touch_right"] == 1).all() and (f["n_touch_left"] == 0).all()
    assert (f["n_grasp"] == 0).all()
    np.testing.assert_allclose(f["obj_pos"][:, :2], d.object_xy, atol=1e-12)  # not moved


def test_a_touch_can_rest_on_the_object():
    """``dwell`` (default 0: the segments of before) holds the touching hand on the box."""
    assert [g.duration for g in tutor.primitive("touch_left").segments] == [0.8, 0.7]
    rest = tutor.primitive("touch_left", dwell=0.2)
    assert [g.duration for g in rest.segments] == [0.8, 0.2, 0.7]
    d0 = _run(["hover", "touch_right", "home"], timing=0.0)
    d1 = _run(["hover", ("touch_right", {"dwell": 0.3}), "home"], timing=0.0)
    assert d1.sense.shape[1] == d0.sense.shape[1] + 3
    assert (d1.final["n_touch_right"] == 1).all() and (d1.final["n_touch_left"] == 0).all()
    steps0, steps1 = d0.events["touch_right"].sum(1), d1.events["touch_right"].sum(1)
    assert (steps1 > steps0).all() and steps1.mean() >= steps0.mean() + 2  # longer in contact
    with pytest.raises(ValueError, match="dwell"):
        tutor.primitive("touch_left", dwell=-0.1)


def test_eight_alternating_touches():
    d = _run("alternate_touch_8x")
    n = H.count_alternations(
        _onsets(d.events["touch_left"]), _onsets(d.events["touch_right"]), axis=1
    )
    assert n.tolist() == [8] * B
    assert (d.final["n_touch_left"] == 4).all() and (d.final["n_touch_right"] == 4).all()
    assert (d.final["n_grasp"] == 0).all()


def test_clap_three_times():
    d = _run("clap_3x")
    assert (d.final["n_clap"] == 3).all()
    assert (d.final["n_touch_left"] == 0).all() and (d.final["n_grasp"] == 0).all()


def test_lift_up_and_down_three_times():
    d = _run("lift_3x")
    z = d.obj_pos[..., 2]
    assert H.count_cycles(z, REST_Z + 0.02, REST_Z + 0.04, axis=1).tolist() == [3] * B
    assert (d.final["n_grasp"] == 1).all() and not d.final["held"].any()


def test_touch_with_both_hands_and_let_go():
    d = _run("touch_both")
    f = d.final
    assert (f["n_grasp"] == 1).all() and (f["n_release"] == 1).all()
    assert (d.obj_pos[..., 2].max(axis=1) - REST_Z).max() < 0.01  # never lifted
    np.testing.assert_allclose(f["q"], np.broadcast_to(H.HOME, (B, 8)), atol=1e-12)


def test_roll_ball_left_right_crosses_six_times():
    d = _run("ball_roll", obj="ball", object_xy=(0.16, -0.06))
    assert d.ball is not None and d.ball.shape == d.obj_pos.shape
    assert (d.final["n_cross"] == 6).all()
    assert (d.final["n_grasp"] == 0).all()
    # the ball stayed on the table top and in front of the robot
    assert np.allclose(d.obj_pos[..., 2], REST_Z)
    assert d.obj_pos[..., 0].min() > 0.12 and d.obj_pos[..., 0].max() < 0.2
    # crossings alternate direction: the ball goes left, then right, ...
    y = d.obj_pos[..., 1]
    for b in range(B):
        crossings = np.flatnonzero(d.events["cross"][b])
        signs = np.sign(y[b, crossings + 1])
        assert signs.tolist() == [1, -1, 1, -1, 1, -1]


def test_grasp_lift_drop_ball():
    d = _run("ball_lift_drop", obj="ball")
    f = d.final
    assert (f["n_grasp"] == 2).all() and (f["n_release"] == 2).all() and (f["n_land"] == 2).all()
    assert (
        H.count_cycles(d.obj_pos[..., 2], REST_Z + 0.01, REST_Z + 0.05, axis=1).tolist() == [2] * B
    )
    np.testing.assert_allclose(f["obj_pos"][:, :2], d.object_xy, atol=0.02)
    np.testing.assert_allclose(f["obj_pos"][:, 2], REST_Z, atol=1e-9)


# ------------------------------------------------------------------ outputs and variation
def test_shapes_mask_labels_and_ranges():
    d = _run("put_left", seed=3)
    T = d.sense.shape[1]
    assert d.sense.shape == (B, T, 10) and d.targets.shape == (B, T, 8)
    assert d.mask.shape == (B, T) and d.labels.shape == (B, T)
    assert d.lengths.max() == T and (d.mask.sum(axis=1) == d.lengths).all()
    assert len(set(d.lengths.tolist())) > 1  # timing varies
    assert d.sense.min() >= 0 and d.sense.max() <= 1
    assert d.ball is None
    assert np.all(d.targets >= H.ARM_LIMITS[:, 0]) and np.all(d.targets <= H.ARM_LIMITS[:, 1])
    # labels run through the primitives in order
    for b in range(B):
        lab = d.labels[b, : d.lengths[b]]
        assert np.all(np.diff(lab) >= 0) and lab[0] == 0 and lab[-1] == len(d.label_names) - 1
    # with gain 1, the next arm sensation is the joint target
    q_next = H.unscale_joints(d.sense[:, 1:])[..., 2:]
    m = d.mask[:, 1:]
    np.testing.assert_allclose(q_next[m], d.targets[:, :-1][m], atol=1e-12)
    # the inverse kinematics followed the Cartesian plan
    assert d.ik_error[d.mask].max() < 2e-3


def test_hands_never_enter_the_table():
    for task, obj in (("put_left", "box"), ("alternate_touch_8x", "box"), ("ball_roll", "ball")):
        d = _run(task, obj=obj)
        h = d.hands
        p = H.WorldParams()
        over = (h[..., 0] > p.table_x[0]) & (np.abs(h[..., 1]) < p.table_y[1])
        depth = np.where(over, p.table_z + p.hand_radius - h[..., 2], -1.0)
        assert depth.max() < 0.0, task


def test_same_seed_same_demos_other_seed_differs():
    a = _run("lift", seed=5)
    b = _run("lift", seed=5)
    c = _run("lift", seed=6)
    np.testing.assert_array_equal(a.sense, b.sense)
    np.testing.assert_array_equal(a.targets, b.targets)
    assert a.sense.shape != c.sense.shape or not np.array_equal(a.sense, c.sense)
    assert not np.array_equal(a.object_xy, c.object_xy)


def test_no_variation_gives_identical_demos():
    d = tutor.demonstrations("lift", 3, rng(0), object_sigma=0.0, timing=0.0, noise=0.0)
    np.testing.assert_array_equal(d.sense[0], d.sense[1])
    np.testing.assert_array_equal(d.sense[0], d.sense[2])
    assert np.all(d.mask)


def test_object_positions_change_the_vision_input():
    xy = [[0.16, 0.04], [0.16, 0.0], [0.16, -0.04]]
    d = tutor.demonstrations("lift", 3, rng(0), object_xy=xy, object_sigma=0.0)
    pan = H.unscale_joints(d.sense[:, 0])[:, 0]
    assert pan[0] > pan[1] > pan[2]  # the head looks left, centre, right
    assert d.final["held"].all()


def test_single_demonstration_and_replay():
    d = tutor.demonstrate("lift", rng(4))
    T = d.lengths[0]
    assert d.sense.shape == (T, 10) and d.targets.shape == (T, 8) and d.labels.shape == (T,)
    # replaying the joint targets in a fresh world reproduces the sensations
    r = tutor.run_joint_targets(d.targets[None], object_xy=d.object_xy)
    np.testing.assert_allclose(r["sense"][0], d.sense, atol=1e-12)
    assert r["final"]["held"][0]


def test_developmental_gain_lags_behind():
    d1 = tutor.demonstrations("lift", 1, rng(0), gain=1.0)
    d5 = tutor.demonstrations("lift", 1, rng(0), gain=0.5)
    q1 = H.unscale_joints(d1.sense[0])[:, 2:]
    q5 = H.unscale_joints(d5.sense[0])[:, 2:]
    # same plan, but at half gain the arm trails the targets
    lag1 = np.abs(q1[1:] - d1.targets[0, :-1]).max()
    lag5 = np.abs(q5[1:] - d5.targets[0, :-1]).max()
    assert lag1 < 1e-12 and lag5 > 0.02


def test_straight_segments_are_the_minimum_jerk_profile():
    tau = np.linspace(0, 1, 21)
    W = tutor._weights(tau)
    s, _, _ = minjerk_profile(tau)
    # start x0, via at the mid-point, end x1: x = x0 + (x1 - x0) s(tau)
    np.testing.assert_allclose(0.5 * W[:, 1] + W[:, 2], s, atol=1e-12)
    np.testing.assert_allclose(W.sum(axis=1), 1.0, atol=1e-12)


def test_bad_input():
    with pytest.raises(ValueError, match="unknown task"):
        tutor.demonstrations("juggle", 2, rng(0))
    with pytest.raises(ValueError, match="unknown primitive"):
        tutor.demonstrations(["approach", "fly"], 2, rng(0))
    with pytest.raises(ValueError, match="unexpected parameters"):
        tutor.primitive("lift", hieght=0.05)
    with pytest.raises(TypeError, match="rng"):
        tutor.demonstrations("lift", 2, 0)
    with pytest.raises(ValueError, match="n must"):
        tutor.demonstrations("lift", 0, rng(0))
    with pytest.raises(ValueError, match="noise"):
        tutor.demonstrations("lift", 2, rng(0), noise=-1.0)
    with pytest.raises(ValueError, match="targets"):
        tutor.run_joint_targets(np.zeros((2, 5, 8)) + 5.0)
