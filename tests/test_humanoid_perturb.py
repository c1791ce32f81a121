"""Perturbations of the humanoid world: displacing the object or the ball between steps."""

from __future__ import annotations

import numpy as np
import pytest

from seqbook.config import rng
from seqbook.robots import humanoid as H
from seqbook.tasks import tutor

REST_Z = 0.22 + 0.03


def _lifted(n_extra=0):
    """A world whose box the tutor has just lifted, and the lift's targets."""
    d = tutor.demonstrations("lift", 1, rng(3))
    w = H.HumanoidWorld(1, object_xy=d.object_xy)
    for t in range(int(d.lengths[0]) - 1):
        w.step(d.targets[:, t])
    assert w.held[0]
    return w, d.targets[:, int(d.lengths[0]) - 2]


def test_displace_a_resting_box_in_one_world_only():
    w = H.HumanoidWorld(3, object_xy=[0.16, 0.0])
    before = w.obj_pos.copy()
    sense0 = w.sense()
    w.displace_object([0.01, 0.03], worlds=[1])
    np.testing.assert_array_equal(w.obj_pos[[0, 2]], before[[0, 2]])
    np.testing.assert_allclose(w.obj_pos[1], [0.17, 0.03, REST_Z])
    np.testing.assert_array_equal(w.obj_vel, 0.0)
    # the head (vision) follows at the next step, in world 1 only
    np.testing.assert_array_equal(w.sense(), sense0)
    w.step(H.HOME)
    s = w.sense()
    assert s[1, 0] > sense0[1, 0] + 0.01  # pan turned to the left
    np.testing.assert_allclose(s[[0, 2]], sense0[[0, 2]], atol=1e-12)
    np.testing.assert_allclose(w.obj_pos[1], [0.17, 0.03, REST_Z])  # stays where it was put


def test_displace_to_and_masks():
    w = H.HumanoidWorld(2)
    w.displace_object(to=[[0.2, -0.1]], worlds=np.array([False, True]))
    np.testing.assert_allclose(w.obj_pos[1, :2], [0.2, -0.1])
    np.testing.assert_allclose(w.obj_pos[0, :2], H.DEFAULT_OBJECT_XY)
    w.displace_object(to=[[0.18, 0.05], [0.19, -0.05]])
    np.testing.assert_allclose(w.obj_pos[:, :2], [[0.18, 0.05], [0.19, -0.05]])


def test_a_displacement_is_not_a_crossing():
    w = H.HumanoidWorld(1, object_xy=[0.16, 0.05])
    w.displace_object(to=[0.16, -0.05])
    for _ in range(3):
        ev = w.step(H.HOME)
        assert not ev["cross"][0]
    assert w.state()["n_cross"][0] == 0


def test_displacing_a_held_box_takes_it_out_of_the_hands():
    w, q = _lifted()
    z = w.obj_pos[0, 2]
    assert z > REST_Z + 0.04
    n_release = w.state()["n_release"][0]
    w.displace_object([0.0, 0.06])
    assert not w.held[0]
    lands = []
    for _ in range(10):
        ev = w.step(q)
        lands.append(ev["land"][0])
        assert not ev["held"][0]
    assert sum(lands) == 1  # it fell onto the table once
    np.testing.assert_allclose(w.obj_pos[0, 2], REST_Z)
    assert w.state()["n_release"][0] == n_release  # the robot did not let go


def test_nudging_the_ball_makes_it_roll_and_cross():
    w = H.HumanoidWorld(1, obj="ball", object_xy=[0.2, 0.05])
    w.displace_ball([0.0, 0.0], velocity=[0.0, -0.3])
    assert w.obj_vel[0, 1] == -0.3
    for _ in range(20):
        w.step(H.HOME)
    assert w.obj_pos[0, 1] < -0.05
    assert w.state()["n_cross"][0] == 1


def test_bad_perturbations():
    box = H.HumanoidWorld(2)
    with pytest.raises(ValueError, match="exactly one of offset= and to="):
        box.displace_object()
    with pytest.raises(ValueError, match="exactly one"):
        box.displace_object([0, 0], to=[0.2, 0])
    with pytest.raises(ValueError, match="off the table"):
        box.displace_object([0.5, 0.0])
    with pytest.raises(ValueError, match="off the table"):
        box.displace_object(to=[0.2, 0.3])
    with pytest.raises(ValueError, match="a box does not slide"):
        box.displace_object([0, 0], velocity=[0.1, 0])
    with pytest.raises(ValueError, match="obj='ball'"):
        box.displace_ball([0, 0])
    with pytest.raises(ValueError, match=r"offset must have shape \(2,\) or \(1, 2\)"):
        box.displace_object(np.zeros((2, 2)), worlds=0)
    with pytest.raises(ValueError, match="indices in"):
        box.displace_object([0, 0], worlds=[5])
    with pytest.raises(ValueError, match="mask must have shape"):
        box.displace_object([0, 0], worlds=[True])
    with pytest.raises(TypeError, match="worlds must be"):
        box.displace_object([0, 0], worlds=[0.5])
    with pytest.raises(ValueError, match="NaN"):
        box.displace_object([np.nan, 0])
    before = box.obj_pos.copy()
    with pytest.raises(ValueError):
        box.displace_object(to=[[0.2, 0.0], [0.9, 0.0]])
    np.testing.assert_array_equal(box.obj_pos, before)  # a refused perturbation changes nothing


def test_the_world_introduces_itself():
    w, _ = _lifted()
    assert repr(w) == f"HumanoidWorld(B=1, obj='box', gain=1, head_gain=1, t={w.t}, held=1/1)"
