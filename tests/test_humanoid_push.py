"""The humanoid world's box pushing (``WorldParams.push_box``): a hand slides a free box."""

from __future__ import annotations

import numpy as np
import pytest
from _humanoid_helpers import drive as _drive
from _humanoid_helpers import grasp_targets as _side_targets
from _humanoid_helpers import ik as _ik

from seqbook.robots import humanoid as H

PUSH = H.WorldParams(push_box=True)


def _hand_surface_gaps(w):
    """Each hand's signed surface gap to its own side face (left +y, right -y), (B, 2)."""
    rel = w.hands - w.obj_pos[:, None, :]
    return np.array([1.0, -1.0]) * rel[..., 1] - (w.half_extent[1] + w.p.hand_radius)


def test_pushing_is_off_by_default_and_a_hand_then_passes_into_the_box():
    assert H.WorldParams().push_box is False
    w = H.HumanoidWorld(1)
    c = w.obj_pos[0].copy()
    t = _side_targets(c, 0.03)
    q_pre = _ik(t, H.IK_REST)
    t_in = t.copy()
    t_in[0, 1] -= 0.04  # the left hand 1 cm into the box's +y face, the right hand away
    q_in = _ik(t_in, q_pre)
    _drive(w, H.HOME, q_pre, 20)
    _drive(w, q_pre, q_in, 8)
    np.testing.assert_array_equal(w.obj_pos[0], c)


def test_one_hand_pushes_the_box_sideways_until_the_surfaces_touch():
    w = H.HumanoidWorld(1, params=PUSH)
    c = w.obj_pos[0].copy()
    t = _side_targets(c, 0.03)
    q_pre = _ik(t, H.IK_REST)
    t_in = t.copy()
    t_in[0, 1] -= 0.045  # 1.5 cm past the face: the box must move 1.5 cm to the right (-y)
    q_in = _ik(t_in, q_pre)
    _drive(w, H.HOME, q_pre, 20)
    assert w.obj_pos[0, 1] == c[1]  # not touched on the way in
    _drive(w, q_pre, q_in, 8)
    assert not w.held[0] and w.state()["n_grasp"][0] == 0
    assert w.obj_pos[0, 1] == pytest.approx(c[1] - 0.015, abs=1e-3)
    assert w.obj_pos[0, 2] == c[2]  # it slid on the table
    assert _hand_surface_gaps(w)[0, 0] == pytest.approx(0.0, abs=1e-9)
    # the hand goes back: the box stays where it was pushed
    pushed = w.obj_pos[0].copy()
    _drive(w, q_in, q_pre, 8)
    np.testing.assert_array_equal(w.obj_pos[0], pushed)


def test_a_hand_on_the_top_does_not_move_the_box():
    w = H.HumanoidWorld(1, params=PUSH)
    c = w.obj_pos[0].copy()
    top = c + [0, 0.015, 0.03 + w.p.hand_radius - 0.004]  # 4 mm into the top
    far = _side_targets(c, 0.05)[1]
    above = top + [0, 0, 0.04]
    q_above = _ik(np.stack([above, far]), H.IK_REST)
    q_top = _ik(np.stack([top, far]), q_above)
    w.reset(q0=q_above)  # start above the box (a joint path from HOME would sweep its side)
    _drive(w, q_above, q_top, 6)
    assert w.state()["n_touch_left"][0] == 1
    np.testing.assert_allclose(w.obj_pos[0], c, atol=1e-12)


@pytest.mark.parametrize("dy", [0.012, -0.012])
def test_hands_closing_off_centre_push_the_box_between_them_and_lift_it(dy):
    # the hands close on the nominal centre, the box lies 12 mm to one side: without pushing
    # one hand passes 12 mm into the box and nothing is grasped; with pushing the near hand
    # slides the box until the far one touches, the grasp holds, and the lift raises it
    c_plan = H.HumanoidWorld(1).obj_pos[0].copy()
    q_pre = _ik(_side_targets(c_plan, 0.03), H.IK_REST)
    q_g = _ik(_side_targets(c_plan, -0.003), q_pre)
    q_up = _ik(_side_targets(c_plan + [0, 0, 0.06], -0.003), q_g)
    lifted = []
    for params in (H.WorldParams(), PUSH):
        w = H.HumanoidWorld(1, object_xy=c_plan[:2] + [0, dy], params=params)
        _drive(w, H.HOME, q_pre, 20)
        _drive(w, q_pre, q_g, 5)
        _drive(w, q_g, q_up, 8)
        lifted.append(bool(w.held[0]) and w.obj_pos[0, 2] > c_plan[2] + 0.05)
        if params.push_box:
            # it sits (within the grasp tolerance) between the hands, pushed most of the way back
            mid = w.hands[0].mean(axis=0)
            assert abs(w.obj_pos[0, 1] - mid[1]) <= w.p.grasp_tol
            assert abs(w.obj_pos[0, 1] - c_plan[1]) < abs(dy)
    assert lifted == [False, True]


def test_squeezed_from_both_sides_the_box_sits_midway():
    w = H.HumanoidWorld(2, params=PUSH)
    p = w.p
    # hand centres inside the face band, the box between them: the box is moved by the mean of
    # the two hands' pushes, which leaves equal penetrations
    r, hy = p.hand_radius, w.half_extent[1]
    c = w.obj_pos[0].copy()
    hands = np.stack([c + [0, hy + r - 0.004, 0], c - [0, hy + r - 0.001, 0]])
    hands = np.stack([hands, hands + [0, 0.3, 0]])  # world 1: both hands far away
    w._push_box(hands)
    gaps = np.array([1, -1]) * (hands[0, :, 1] - w.obj_pos[0, 1]) - (hy + r)
    assert gaps[0] == pytest.approx(gaps[1], abs=1e-12) and gaps[0] == pytest.approx(-0.0025)
    np.testing.assert_array_equal(w.obj_pos[1], c)


def test_a_held_or_falling_box_is_not_pushed():
    w = H.HumanoidWorld(1, params=PUSH)
    c = w.obj_pos[0].copy()
    inside = np.stack([c + [0, 0.05, 0], c + [0, 0.3, 0]])  # the left hand 5 mm in
    w.held[0] = True
    w._push_box(inside)
    np.testing.assert_array_equal(w.obj_pos[0], c)
    w.held[0] = False
    w.obj_pos[0, 2] += 0.01  # in the air
    w._push_box(inside)
    np.testing.assert_array_equal(w.obj_pos[0, :2], c[:2])
    w.obj_pos[0, 2] = c[2]
    w._push_box(inside)
    assert w.obj_pos[0, 1] == pytest.approx(c[1] - 0.005)
