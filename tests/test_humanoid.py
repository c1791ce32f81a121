"""The humanoid world: kinematics, inverse kinematics, grasping, touches, head, ball, errors."""

from __future__ import annotations

import numpy as np
import pytest
from _humanoid_helpers import drive as _drive
from _humanoid_helpers import grasp_targets as _grasp_targets
from _humanoid_helpers import ik as _ik

from seqbook.robots import humanoid as H


# --------------------------------------------------------------------------------- kinematics
def test_fk_known_postures():
    q = np.zeros(8)
    hands = H.fk_hands(q)
    np.testing.assert_allclose(hands, [[0, 0.075, 0.10], [0, -0.075, 0.10]], atol=1e-12)
    q = np.array([np.pi / 2, 0, 0, 0] * 2)  # arms straight forward
    np.testing.assert_allclose(
        H.fk_hands(q), [[0.26, 0.075, 0.36], [0.26, -0.075, 0.36]], atol=1e-12
    )
    q = np.array([0, 0, 0, np.pi / 2] * 2)  # forearms forward, upper arms down
    np.testing.assert_allclose(H.fk_hands(q)[0], [0.14, 0.075, 0.24], atol=1e-12)
    q = np.array([0, np.pi / 2, 0, 0] * 2)  # arms out to the sides
    np.testing.assert_allclose(H.fk_hands(q), [[0, 0.335, 0.36], [0, -0.335, 0.36]], atol=1e-12)


def test_fk_mirror_and_batch():
    rng = np.random.default_rng(0)
    q = rng.uniform(H.ARM_LIMITS[:, 0], H.ARM_LIMITS[:, 1], (5, 3, 8))
    qm = q.copy()
    qm[..., 4:] = q[..., :4]
    hands = H.fk_hands(qm)
    assert hands.shape == (5, 3, 2, 3)
    np.testing.assert_allclose(hands[..., 1, :], hands[..., 0, :] * [1, -1, 1], atol=1e-12)
    one = np.stack([H.fk_hands(qi) for qi in q.reshape(-1, 8)]).reshape(5, 3, 2, 3)
    np.testing.assert_allclose(H.fk_hands(q), one, atol=1e-14)
    # link lengths are preserved
    pts = H.arm_points(q)
    np.testing.assert_allclose(np.linalg.norm(pts[..., 1, :] - pts[..., 0, :], axis=-1), 0.12)
    np.testing.assert_allclose(np.linalg.norm(pts[..., 2, :] - pts[..., 1, :], axis=-1), 0.14)


def test_jacobian_matches_finite_differences():
    rng = np.random.default_rng(1)
    q = rng.uniform(H.ARM_LIMITS[:, 0], H.ARM_LIMITS[:, 1], (6, 8))
    J = H.hand_jacobian(q)
    eps = 1e-6
    for arm in range(2):
        for j in range(4):
            dq = np.zeros(8)
            dq[4 * arm + j] = eps
            num = (H.fk_hands(q + dq)[:, arm] - H.fk_hands(q - dq)[:, arm]) / (2 * eps)
            np.testing.assert_allclose(J[:, arm, :, j], num, atol=1e-8)


def test_ik_round_trip_batched():
    rng = np.random.default_rng(2)
    # reachable targets: forward kinematics of postures in a working range
    lo = np.array([0.0, -0.3, -0.8, 0.6] * 2)
    hi = np.array([1.4, 0.8, 0.8, 2.0] * 2)
    q_true = rng.uniform(lo, hi, (200, 8))
    targets = H.fk_hands(q_true)
    res = H.ik_hands(targets, max_iter=200)
    assert res.q.shape == (200, 8) and res.error.shape == (200, 2)
    assert res.converged.mean() > 0.95
    ok = res.converged
    np.testing.assert_allclose(H.fk_hands(res.q[ok]), targets[ok], atol=1e-3)
    assert np.all(res.q >= H.ARM_LIMITS[:, 0]) and np.all(res.q <= H.ARM_LIMITS[:, 1])


def test_ik_reports_unreachable_targets():
    targets = np.array(
        [[[0.6, 0.1, 0.3], [0.6, -0.1, 0.3]], [[0.16, 0.08, 0.25], [0.16, -0.08, 0.25]]]
    )
    res = H.ik_hands(targets, max_iter=100)
    assert res.converged.tolist() == [False, True]
    assert res.error[0].min() > 0.2  # 60 cm is beyond the 26 cm reach
    assert np.all(res.q >= H.ARM_LIMITS[:, 0] - 1e-12)
    assert np.all(res.q <= H.ARM_LIMITS[:, 1] + 1e-12)


def test_segments_shapes_and_arms():
    rng = np.random.default_rng(3)
    q = H.unscale_joints(rng.uniform(0, 1, (4, 10)))
    seg = H.segments(q)
    assert seg.shape == (4, len(H.SEGMENT_NAMES), 2, 3)
    assert H.SEGMENT_RADII.shape == (len(H.SEGMENT_NAMES),)
    pts = H.arm_points(q[:, 2:])
    i = H.SEGMENT_NAMES.index("l_forearm")
    np.testing.assert_allclose(seg[:, i], pts[:, 0, 1:3])
    i = H.SEGMENT_NAMES.index("r_upper_arm")
    np.testing.assert_allclose(seg[:, i], pts[:, 1, 0:2])
    # the gaze segment points along the head direction
    g = seg[:, H.SEGMENT_NAMES.index("gaze")]
    d = g[:, 1] - g[:, 0]
    np.testing.assert_allclose(d / np.linalg.norm(d, axis=-1, keepdims=True), H.gaze(q[:, :2]))


# ------------------------------------------------------------------------------------ sensing
def test_scaling_round_trip_and_range():
    rng = np.random.default_rng(4)
    q = rng.uniform(H.JOINT_LIMITS[:, 0], H.JOINT_LIMITS[:, 1], (50, 10))
    s = H.scale_joints(q)
    assert s.min() >= 0 and s.max() <= 1
    np.testing.assert_allclose(H.unscale_joints(s), q, atol=1e-12)
    np.testing.assert_allclose(H.scale_joints(H.JOINT_LIMITS[:, 0]), 0.0)
    np.testing.assert_allclose(H.scale_joints(H.JOINT_LIMITS[:, 1]), 1.0)
    w = H.HumanoidWorld(3)
    sense = w.sense()
    assert sense.shape == (3, 10)
    np.testing.assert_allclose(H.unscale_joints(sense), w.joints(), atol=1e-12)


def test_head_tracks_the_object():
    w = H.HumanoidWorld(3, object_xy=[[0.16, 0.0], [0.16, 0.10], [0.16, -0.10]])
    pan, tilt = w.head[:, 0], w.head[:, 1]
    assert abs(pan[0]) < 1e-12 and pan[1] > 0.4 and pan[2] < -0.4
    np.testing.assert_allclose(pan[1], -pan[2])
    # looking down at an object 18 cm below and 16 cm in front of the camera
    np.testing.assert_allclose(tilt[0], np.arctan2(0.43 - 0.25, 0.16))
    # the gaze ray passes through the object centre
    d = w.obj_pos - H.HEAD
    g = H.gaze(w.head)
    np.testing.assert_allclose(np.cross(g, d), 0.0, atol=1e-12)


def test_head_gain_follows_a_moving_object():
    w = H.HumanoidWorld(1, head_gain=0.5)
    c = w.obj_pos[0].copy()
    q_pre = _ik(_grasp_targets(c, 0.02), H.IK_REST)
    q_g = _ik(_grasp_targets(c), q_pre)
    q_up = _ik(_grasp_targets(c + [0, 0, 0.06]), q_g)
    _drive(w, H.HOME, q_pre, 20)
    _drive(w, q_pre, q_g, 5)
    tilt0 = w.head[0, 1]
    w.step(q_up)  # the object jumps up 6 cm in one step
    target = H.look_at(w.obj_pos)[0, 1]
    # one step of gain 0.5 halves the gap
    np.testing.assert_allclose(w.head[0, 1], tilt0 + 0.5 * (target - tilt0), atol=1e-12)
    for _ in range(30):
        w.step(q_up)
    np.testing.assert_allclose(w.head[0], H.look_at(w.obj_pos)[0], atol=1e-8)


# ------------------------------------------------------------------------------ grasp, drop
def test_grasp_lift_move_put_down_release():
    w = H.HumanoidWorld(1)
    c = w.obj_pos[0].copy()
    assert c[2] == pytest.approx(0.22 + 0.03)
    q_pre = _ik(_grasp_targets(c, 0.03), H.IK_REST)
    q_g = _ik(_grasp_targets(c), q_pre)
    ev = _drive(w, H.HOME, q_pre, 20)
    assert not any(e["held"][0] for e in ev)
    ev = _drive(w, q_pre, q_g, 5)
    assert w.held[0] and sum(e["grasp"][0] for e in ev) == 1
    # lift 6 cm: the object follows the hands
    q_up = _ik(_grasp_targets(c + [0, 0, 0.06]), q_g)
    _drive(w, q_g, q_up, 8)
    assert w.held[0]
    np.testing.assert_allclose(w.obj_pos[0], c + [0, 0, 0.06], atol=2e-3)
    assert w.head[0, 1] < H.look_at(c)[1] - 0.1  # the head looks up with it
    # move 8 cm to the left, put it down and let go
    q_left = _ik(_grasp_targets(c + [0, 0.08, 0.06]), q_up)
    q_down = _ik(_grasp_targets(c + [0, 0.08, -0.002]), q_left)
    q_open = _ik(_grasp_targets(c + [0, 0.08, 0.0], 0.04), q_down)
    _drive(w, q_up, q_left, 10)
    _drive(w, q_left, q_down, 8)
    np.testing.assert_allclose(w.obj_pos[0, 2], c[2], atol=1e-12)  # resting, not in the table
    ev = _drive(w, q_down, q_open, 6)
    assert not w.held[0] and sum(e["release"][0] for e in ev) == 1
    put = w.obj_pos[0].copy()
    np.testing.assert_allclose(put, c + [0, 0.08, 0], atol=3e-3)
    # released on the table it stays where it was put
    _drive(w, q_open, H.HOME, 20)
    np.testing.assert_array_equal(w.obj_pos[0], put)
    assert w.state()["n_grasp"][0] == 1 and w.state()["n_release"][0] == 1


def test_parting_hands_in_the_air_drops_the_object():
    w = H.HumanoidWorld(1)
    c = w.obj_pos[0].copy()
    q_pre = _ik(_grasp_targets(c, 0.03), H.IK_REST)
    q_g = _ik(_grasp_targets(c), q_pre)
    q_up = _ik(_grasp_targets(c + [0, 0, 0.08]), q_g)
    q_part = _ik(_grasp_targets(c + [0, 0, 0.08], 0.05), q_up)
    _drive(w, H.HOME, q_pre, 20)
    _drive(w, q_pre, q_g, 5)
    _drive(w, q_g, q_up, 8)
    assert w.held[0] and w.obj_pos[0, 2] > c[2] + 0.07
    ev = _drive(w, q_up, q_part, 2)
    ev += _drive(w, q_part, q_part, 5)
    assert not w.held[0]
    assert sum(e["release"][0] for e in ev) == 1 and sum(e["land"][0] for e in ev) == 1
    # it fell straight down onto the table
    np.testing.assert_allclose(w.obj_pos[0, 2], c[2], atol=1e-12)
    np.testing.assert_allclose(w.obj_pos[0, :2], c[:2], atol=3e-3)
    np.testing.assert_allclose(w.obj_vel[0], 0.0)


def test_one_hand_does_not_grasp_or_lift():
    w = H.HumanoidWorld(1)
    c = w.obj_pos[0].copy()
    t = _grasp_targets(c)
    far = _grasp_targets(c, 0.05)
    q_one = _ik(np.stack([t[0], far[1]]), H.IK_REST)  # left hand at its side, right away
    q_lift = _ik(np.stack([t[0] + [0, 0, 0.06], far[1]]), q_one)
    ev = _drive(w, H.HOME, q_one, 20)
    assert ev[-1]["touch_left"][0] and not ev[-1]["touch_right"][0]
    _drive(w, q_one, q_lift, 8)
    assert not w.held[0] and w.state()["n_grasp"][0] == 0
    np.testing.assert_array_equal(w.obj_pos[0], c)


# ---------------------------------------------------------------------------- touch and clap
def test_touch_events_and_counts():
    w = H.HumanoidWorld(1)
    c = w.obj_pos[0].copy()
    p = w.p
    top = c + [0, 0.015, 0.03 + p.hand_radius - 0.002]
    above = top + [0, 0, 0.03]
    right_away = c + [0.0, -0.12, 0.06]
    q_above = _ik(np.stack([above, right_away]), H.IK_REST)
    q_top = _ik(np.stack([top, right_away]), q_above)
    _drive(w, H.HOME, q_above, 20)
    n0 = w.state()["n_touch_left"][0]  # (the joint-space path from home may brush the box)
    for _ in range(3):
        ev = _drive(w, q_above, q_top, 4)
        assert ev[-1]["touch_left"][0] and not ev[-1]["touch_right"][0]
        ev = _drive(w, q_top, q_above, 4)
        assert not ev[-1]["touch_left"][0]
    s = w.state()
    assert s["n_touch_left"][0] - n0 == 3
    assert s["n_touch_right"][0] == 0 and s["n_grasp"][0] == 0
    np.testing.assert_array_equal(w.obj_pos[0], c)  # touching does not move the box


def test_clap_event():
    w = H.HumanoidWorld(1)
    r = w.p.hand_radius
    apart = np.array([[0.13, 0.05, 0.34], [0.13, -0.05, 0.34]])
    together = np.array([[0.13, r - 0.001, 0.34], [0.13, -(r - 0.001), 0.34]])
    q_a = _ik(apart, H.IK_REST)
    q_t = _ik(together, q_a)
    _drive(w, H.HOME, q_a, 20)
    n0 = w.state()["n_touch_left"][0]
    for _ in range(2):
        ev = _drive(w, q_a, q_t, 4)
        assert ev[-1]["clap"][0]
        ev = _drive(w, q_t, q_a, 4)
        assert not ev[-1]["clap"][0]
    assert w.state()["n_clap"][0] == 2 and w.state()["n_touch_left"][0] == n0


def test_counting_helpers():
    x = np.array([0, 1, 2, 1, 0, 2, 0.9, 2.1, 0.5, 1.5]).reshape(-1, 1)
    # up at 2, down at 0, up at 2, (0.9 is not below 0.8), down at 0.5, (1.5 is not above 1.8)
    assert H.count_cycles(x, 0.8, 1.8).tolist() == [2]
    f = np.array([0, 1, 1, 0, 1, 0, 0, 1], bool)
    assert H.count_onsets(f) == 3
    L = np.array([1, 0, 0, 1, 1, 0, 0], bool)
    R = np.array([0, 1, 0, 0, 0, 1, 1], bool)
    # L R L (L repeated adds nothing) R (R repeated adds nothing)
    assert H.count_alternations(L, R) == 4
    with pytest.raises(ValueError, match="low < high"):
        H.count_cycles(x, 2.0, 1.0)


# ---------------------------------------------------------------------------------------- ball
def test_ball_rolls_with_friction_and_stops():
    p = H.WorldParams()
    w = H.HumanoidWorld(1, obj="ball", object_xy=[0.2, 0.0])
    w.obj_vel[0, :2] = [0.0, 0.3]
    y0 = w.obj_pos[0, 1]
    for _ in range(30):
        w.step(H.HOME)
    # Coulomb rolling resistance: stopping distance v^2 / (2 mu g)
    d = w.obj_pos[0, 1] - y0
    np.testing.assert_allclose(d, 0.3**2 / (2 * p.mu_roll * p.gravity), rtol=0.02)
    np.testing.assert_allclose(w.obj_vel[0], 0.0)
    assert w.state()["n_cross"][0] == 0  # it started on the centre line and went left


def test_ball_is_pushed_by_a_hand_and_crosses_the_centre():
    w = H.HumanoidWorld(1, obj="ball", object_xy=[0.16, -0.04])
    c = w.obj_pos[0].copy()
    r_sum = w.p.ball_radius + w.p.hand_radius
    left_wait = c * [1, 0, 1] + [0, 0.09, 0]
    start = c - [0, r_sum + 0.002, 0]
    q0 = _ik(np.stack([left_wait, start]), H.IK_REST)
    q1 = _ik(np.stack([left_wait, start + [0, 0.04, 0]]), q0)
    _drive(w, H.HOME, q0, 20)
    assert w.obj_pos[0, 1] == pytest.approx(c[1])
    _drive(w, q0, q1, 2)  # a fast strike to the left
    assert w.obj_vel[0, 1] > 0.1
    for _ in range(20):
        w.step(q1)
    # the ball rolled over the centre line and was stopped by the waiting left hand
    assert w.state()["n_cross"][0] == 1
    assert w.obj_pos[0, 1] == pytest.approx(0.09 - r_sum, abs=2e-3)
    np.testing.assert_allclose(w.obj_vel[0], 0.0, atol=1e-12)
    assert not w.held[0]


def test_ball_reflects_at_the_rim():
    w = H.HumanoidWorld(1, obj="ball", object_xy=[0.2, 0.2])
    w.obj_vel[0, :2] = [0.0, 1.0]
    ymax = 0.25 - w.p.ball_radius
    for _ in range(5):
        w.step(H.HOME)
        assert w.obj_pos[0, 1] <= ymax + 1e-12
    assert w.obj_vel[0, 1] < 0  # bounced back


def test_sense_ball_scaling():
    w = H.HumanoidWorld(2, obj="ball", object_xy=[[0.08 + 0.03, -0.22], [0.37, 0.22]])
    s = w.sense_ball()
    lo, hi = w.ball_scale()
    np.testing.assert_allclose(lo + s * (hi - lo), w.obj_pos)
    assert s.min() >= 0 and s.max() <= 1


# ---------------------------------------------------------------------------- determinism
def test_deterministic_and_batch_independent():
    rng = np.random.default_rng(5)
    c = H.HumanoidWorld(1).obj_pos[0]
    q_g = _ik(_grasp_targets(c), H.IK_REST)
    path = [H.HOME + s * (q_g - H.HOME) for s in np.linspace(0, 1, 15)]
    path += [q_g + rng.normal(0, 0.02, 8) for _ in range(10)]
    path = [np.clip(q, H.ARM_LIMITS[:, 0], H.ARM_LIMITS[:, 1]) for q in path]
    runs = []
    for _ in range(2):
        w = H.HumanoidWorld(3, object_xy=[[0.16, 0.0], [0.16, 0.05], [0.16, 0.0]])
        for q in path:
            w.step(q)
        runs.append(w.state())
    for k in runs[0]:
        np.testing.assert_array_equal(runs[0][k], runs[1][k])
    # world 0 and world 2 saw the same thing
    for v in runs[0].values():
        if np.ndim(v) >= 1:
            np.testing.assert_array_equal(v[0], v[2])


# ---------------------------------------------------------------------------------- bad input
def test_bad_joint_vectors():
    w = H.HumanoidWorld(2)
    with pytest.raises(ValueError, match=r"\(\.\.\., 8\)"):
        w.step(np.zeros(7))
    q = H.HOME.copy()
    q[3] = 3.0
    with pytest.raises(ValueError, match=r"'l_elbow'.*limit \[0\.0, 2\.4\]"):
        w.step(q)
    q = H.HOME.copy()
    q[5] = np.nan
    with pytest.raises(ValueError, match=r"'r_sh_roll'.*NaN"):
        w.step(q)
    with pytest.raises(ValueError, match="target_joints"):
        w.step(np.zeros((3, 8)))
    with pytest.raises(ValueError, match=r"\(\.\.\., 8\)"):
        H.fk_hands(np.zeros(10))
    with pytest.raises(ValueError, match=r"\(\.\.\., 10\)"):
        H.segments(np.zeros(8))
    with pytest.raises(ValueError, match="'head_tilt'"):
        H.check_joints(np.r_[0.0, 2.0, H.HOME])
    with pytest.raises(ValueError, match="q0"):
        H.ik_hands(np.zeros((2, 3)), q0=np.full(8, 5.0))


def test_bad_world_arguments():
    with pytest.raises(ValueError, match="off the table"):
        H.HumanoidWorld(1, object_xy=[0.5, 0.0])
    with pytest.raises(ValueError, match="gain"):
        H.HumanoidWorld(1, gain=1.5)
    with pytest.raises(ValueError, match="obj"):
        H.HumanoidWorld(1, obj="cup")
    with pytest.raises(ValueError, match="batch"):
        H.HumanoidWorld(0)
    with pytest.raises(ValueError, match="object_xy"):
        H.HumanoidWorld(2, object_xy=np.zeros((3, 2)) + 0.16)
