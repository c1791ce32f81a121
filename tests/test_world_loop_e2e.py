"""The worked end-to-end example of issue #10.7, the pattern every later chapter follows.

A JordanCTRNN (Tani, Nishimoto & Paine 2008, §3.1) learns three demonstrations of the humanoid
tutor's ``lift``; the runner then lets it act in the humanoid world in closed loop (its predicted
joints are the arm targets, it senses the world's head and arm angles) and the *world* — grasp
events, whether the box is held, how high it is — says whether the box was lifted.

Training budget: Adam 1500 epochs at lr 0.01, 750 at 0.003, 750 at 0.001 (3000 in all; about
7 s of CPU). Measured over seeds (data and weights): acting on the world's sensation the network
lifted the box in 30 of 30 robots over seeds 0-9 (also after the first 2250 epochs), and kept hold
in 24/24 over seeds 0-7; a constant lr of 0.01 for 3000 or 4000 epochs lifted only 27/30 and
29/30 (Adam's loss spikes). In motor imagery (all senses cut) with the box in place it lifted
23/24 (seeds 0-7), with the box moved 4 cm 0/24; blended half-half with the tutor 24/24.
"""

from __future__ import annotations

import numpy as np
import pytest

import seqbook.loop as L
import seqbook.nn as nn
from seqbook.robots import humanoid as hum
from seqbook.tasks import tutor

SEED = 0
N_DEMOS = 3
SCHEDULE = ((1500, 0.01), (750, 0.003), (750, 0.001))  # (epochs, Adam lr)


@pytest.fixture(scope="module")
def trained():
    demos = tutor.demonstrations("lift", N_DEMOS, np.random.default_rng(SEED))
    s = demos.sense  # (3, T, 10): head pan/tilt and 8 arm joints, scaled to [0, 1]
    # next-step prediction; a shorter demonstration holds its last posture (masked out)
    batch = nn.Batch(s[:, :-1], s[:, 1:], demos.mask[:, 1:].astype(float))
    net = nn.JordanCTRNN(10, 20, 20, tau=2.0, alpha=0.1, n_seq=N_DEMOS,
                         rng=np.random.default_rng(SEED))  # fmt: skip
    opt = nn.Adam(SCHEDULE[0][1])
    for epochs, lr in SCHEDULE:
        opt.lr = lr
        history = nn.fit(net, batch, opt, epochs)
    return demos, net, history


def world(demos, **kw):
    return hum.HumanoidWorld(N_DEMOS, object_xy=demos.object_xy, **kw)


def test_the_network_lifts_the_box_in_the_world(trained):
    demos, net, history = trained
    assert history[-1] < 1e-4  # MSE per dim of the scaled sensation
    T = demos.sense.shape[1]
    # robot b starts from the initial context learned for demonstration b
    ep = L.run(L.humanoid_agent(net), world(demos), T)
    # the world's verdict: grasped once, never let go, the box 3 cm or more above the table
    assert ep.count("grasp").tolist() == [1, 1, 1]
    assert L.kept_hold(ep).all()
    assert L.lifted(ep, height=0.03).all()
    rise = ep.world["obj_pos"][:, -1, 2] - ep.world["obj_pos"][:, 0, 2]
    assert np.all(rise > 0.03)
    # the network read the world (open loop through the world) and the arms followed it
    assert np.array_equal(ep.agent["x"], ep.sensation[:, :T])
    np.testing.assert_allclose(ep.world["q"][:, 1:], ep.commands, atol=1e-15)


def test_the_world_not_the_prediction_decides(trained):
    demos, net, _ = trained
    T = demos.sense.shape[1]
    # motor imagery (every sense cut: the network reads only its own prediction): in place,
    # the box is lifted (all 3 robots for this seed; 23 of 24 over seeds 0-7)
    dream = L.run(L.humanoid_agent(net, mix=1.0), world(demos), T)
    assert L.lifted(dream).sum() >= 2
    # the same imagery with the box put 4 cm to the left first: the network predicts exactly
    # the same lift, but the hands close on air and the world says no
    moved = L.run(L.humanoid_agent(net, mix=1.0), world(demos), T,
                  hooks=[L.displace_object(0, [0.0, 0.04])])  # fmt: skip
    assert np.array_equal(moved.agent["y"], dream.agent["y"])
    assert not L.lifted(moved).any() and moved.count("grasp").sum() == 0


def test_a_robot_tutor_and_network_share_one_loop(trained):
    demos, net, _ = trained
    T = demos.sense.shape[1]
    # the tutor replayed through the same runner gives the demonstrations back exactly
    tut, w = L.tutor_agent("lift", N_DEMOS, np.random.default_rng(SEED))
    ep = L.run(tut, w, T)
    assert np.array_equal(ep.sensation[:, :T], demos.sense)
    # and blending them half-half (developmental tutoring at weight 0.5) still lifts the box
    tut, w = L.tutor_agent("lift", N_DEMOS, np.random.default_rng(SEED))
    both = L.run(L.blend(L.humanoid_agent(net), tut, 0.5), w, T)
    assert L.lifted(both).all()
