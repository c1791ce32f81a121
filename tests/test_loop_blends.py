"""Blended and switched agents in the objects scene and the maze (the humanoid's are in
test_loop.py / test_loop_model.py): a network and a scripted policy share one loop, the world
receives ``(1 - w) a + w b``, and a switch hands the robot over at the step asked for."""

from __future__ import annotations

import numpy as np
import pytest

import seqbook.loop as L
import seqbook.nn as nn
from seqbook.robots import mobile
from seqbook.robots.controllers import random_navigators
from seqbook.robots.mobile_batch import BatchMaze
from seqbook.robots.mobile_objects import ObjectsScene, ObjectsWorld, observation_bounds
from seqbook.tasks import objects as T

STEPS = 40


def objects_network(scene):
    lo, hi = observation_bounds(scene)
    net = nn.CTRNN(26, 8, 3, tau=2.0, readout="sigmoid", rng=np.random.default_rng(4))
    limits = np.array([scene.robot.max_speed, scene.robot.max_speed, scene.arm_max_rate])
    agent = L.ModelAgent(
        net,
        to_input=lambda s: (s - lo) / (hi - lo),
        to_command=lambda y: (2.0 * y - 1.0) * limits,
        index=0,
    )
    return net, agent


class Recording:
    """An agent that passes another's commands through and keeps them."""

    def __init__(self, agent):
        self.agent, self.commands = agent, []

    def reset(self, world):
        self.agent.reset(world)
        self.commands = []

    def act(self, t, sensation):
        c = np.asarray(self.agent.act(t, sensation), dtype=float)
        self.commands.append(c.copy())
        return c


@pytest.mark.parametrize("weight", [0.0, 0.3, 1.0])
def test_network_and_tutor_blended_in_the_objects_scene(weight):
    scene = ObjectsScene()
    net, agent = objects_network(scene)
    ep = L.run(L.blend(agent, T.tutor("push", "right", scene), weight), ObjectsWorld(scene), STEPS)
    # the network kept predicting from what the robot sensed
    ref = net.forward(ep.agent["a.x"], index=[0])["y"]
    np.testing.assert_allclose(ep.agent["a.y"], ref, rtol=0, atol=1e-12)
    # weights 0 and 1 are the agents alone, bit for bit
    if weight == 1.0:
        alone = L.run(T.tutor("push", "right", scene), ObjectsWorld(scene), STEPS)
        np.testing.assert_array_equal(ep.commands, alone.commands)
        np.testing.assert_array_equal(ep.world["pose"], alone.world["pose"])
    if weight == 0.0:
        alone = L.run(objects_network(scene)[1], ObjectsWorld(scene), STEPS)
        np.testing.assert_array_equal(ep.commands, alone.commands)
    if 0.0 < weight < 1.0:
        # the world received (1 - w) network + w tutor, the tutor acting on the blended world
        rec = Recording(T.tutor("push", "right", scene))
        _, agent = objects_network(scene)
        ep = L.run(L.blend(agent, rec, weight), ObjectsWorld(scene), STEPS)
        net_cmd = (2.0 * ep.agent["a.y"] - 1.0) * np.array(
            [scene.robot.max_speed, scene.robot.max_speed, scene.arm_max_rate]
        )
        tutor_cmd = np.stack(rec.commands, axis=1)
        expect = (1.0 - weight) * net_cmd + weight * tutor_cmd
        np.testing.assert_allclose(ep.commands, expect, rtol=0, atol=1e-12)
        assert not np.allclose(ep.commands, net_cmd) and not np.allclose(ep.commands, tutor_cmd)
    assert np.all(ep.agent["weight"] == weight)


def test_a_switch_in_the_objects_scene_hands_over_at_the_step():
    scene = ObjectsScene()
    _, agent = objects_network(scene)
    at = 15
    ep = L.run(L.switch(T.tutor("point", "red", scene), agent, at), ObjectsWorld(scene), STEPS)
    tutor_only = L.run(T.tutor("point", "red", scene), ObjectsWorld(scene), STEPS)
    np.testing.assert_array_equal(ep.commands[:, :at], tutor_only.commands[:, :at])
    assert not np.allclose(ep.commands[:, at:], tutor_only.commands[:, at:])


def test_network_and_controller_blended_and_switched_in_the_maze():
    maze = mobile.make_maze()
    B, T_ = 4, 60
    poses = np.tile(maze.home, (B, 1))
    net = nn.CTRNN(8, 6, 2, tau=2.0, readout="sigmoid", rng=np.random.default_rng(1))

    def network():
        return L.ModelAgent(net, to_command=lambda y: 0.2 * (2.0 * y - 1.0), index=0)

    def controller():
        return L.ControllerAgent(random_navigators(B, np.random.default_rng(2)))

    def env():
        return L.MazeEnv(BatchMaze(maze), poses=poses)

    a, b = L.run(network(), env(), T_), L.run(controller(), env(), T_)
    # weights 0 and 1 are the agents alone, bit for bit
    for w, alone in ((0.0, a), (1.0, b)):
        ep = L.run(L.blend(network(), controller(), w), env(), T_)
        np.testing.assert_array_equal(ep.commands, alone.commands)
        np.testing.assert_array_equal(ep.world["pose"], alone.world["pose"])
    # a per-robot weight: robot k gets (1 - w_k) network + w_k controller of what it senses
    w = np.array([0.0, 0.25, 0.5, 1.0])
    ep = L.run(L.blend(network(), controller(), lambda t: w), env(), T_)
    np.testing.assert_array_equal(ep.commands[0], a.commands[0])
    np.testing.assert_array_equal(ep.commands[3], b.commands[3])
    net_cmd = 0.2 * (2.0 * ep.agent["a.y"] - 1.0)
    ctl = random_navigators(B, np.random.default_rng(2))
    ctl_cmd = np.stack([ctl(ep.sensation[:, t]) for t in range(T_)], 1)
    expect = (1.0 - w)[:, None, None] * net_cmd + w[:, None, None] * ctl_cmd
    np.testing.assert_allclose(ep.commands, expect, rtol=0, atol=1e-12)
    # a switch: the network drives the first 20 steps, then the controller
    sw = L.run(L.switch(network(), controller(), 20), env(), T_)
    np.testing.assert_array_equal(sw.commands[:, :20], a.commands[:, :20])
    assert not np.allclose(sw.commands[:, 20:], a.commands[:, 20:])
