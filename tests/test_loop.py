"""seqbook.loop: the runner, the world adapters, function/controller agents, blend, switch and
the world hooks (the model agents and unit hooks are in test_loop_model.py)."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import seqbook.loop as L
from seqbook.loop import episode as loop_episode
from seqbook.loop import hooks as loop_hooks
from seqbook.loop import judge as loop_judge
from seqbook.loop import runner as loop_runner
from seqbook.loop import worlds as loop_worlds
from seqbook.robots import humanoid as hum
from seqbook.robots import mobile, mobile_objects
from seqbook.robots.controllers import random_navigators
from seqbook.robots.mobile_batch import BatchMaze
from seqbook.tasks import tutor


# ---------------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------------
def replay(targets):
    """An agent that sends the recorded targets[:, t] at step t."""
    targets = np.asarray(targets, dtype=float)
    return L.FunctionAgent(_Replay(targets), name="replay")


class _Replay:
    def __init__(self, targets):
        self.targets, self.t = targets, 0

    def __call__(self, s):
        c = self.targets[:, self.t]
        self.t += 1
        return c


def still(B=None):
    return L.FunctionAgent(lambda s: np.tile(hum.HOME, (len(s), 1)), name="still")


@pytest.fixture(scope="module")
def lift_demos():
    return tutor.demonstrations("lift", 3, np.random.default_rng(3))


# ---------------------------------------------------------------------------------------------
# the runner in the humanoid world
# ---------------------------------------------------------------------------------------------
def test_runner_records_what_the_world_does(lift_demos):
    d = lift_demos
    T = d.targets.shape[1]
    ref = tutor.run_joint_targets(d.targets, object_xy=d.object_xy)
    ep = L.run(replay(d.targets), hum.HumanoidWorld(3, object_xy=d.object_xy), T)
    assert ep.B == 3 and ep.n_steps == T
    assert np.array_equal(ep.sensation[:, :T], ref["sense"])
    assert np.array_equal(ep.commands, d.targets)
    assert np.array_equal(ep.world["obj_pos"][:, :T], ref["obj_pos"])
    assert np.array_equal(ep.events["held"], ref["held"])
    for e in hum.EVENTS:
        assert np.array_equal(ep.events[e], ref["events"][e]), e
    # the replay of the tutor's targets reproduces the demonstration (the world is
    # deterministic), and the final sensation is the world's after the last step
    assert np.array_equal(ep.sensation[:, :T], d.sense)
    w = hum.HumanoidWorld(3, object_xy=d.object_xy)
    for t in range(T):
        w.step(d.targets[:, t])
    assert np.array_equal(ep.sensation[:, T], w.sense())
    assert ep.final["n_grasp"].tolist() == ref["final"]["n_grasp"].tolist()
    assert ep.count("grasp").tolist() == [1, 1, 1]


def test_runner_sense_ball_and_custom():
    w = hum.HumanoidWorld(2, obj="ball", object_xy=[0.2, 0.05])
    ep = L.run(still(), w, 3, sense="ball")
    assert ep.sensation.shape == (2, 4, 11)
    assert ep.sense_names[:3] == ("ball_x", "ball_y", "ball_z")
    assert np.array_equal(ep.sensation[:, -1, :3], w.sense_ball())
    assert np.array_equal(ep.sensation[:, -1, 3:], w.sense()[:, 2:])
    env = L.HumanoidEnv(hum.HumanoidWorld(2), sense=lambda w: w.sense()[:, :2])
    ep = L.run(still(), env, 2)
    assert ep.sensation.shape == (2, 3, 2)
    with pytest.raises(ValueError, match="sense must be"):
        L.HumanoidEnv(hum.HumanoidWorld(1), sense="smell")
    with pytest.raises(ValueError, match=r"must return shape \(2, n_sense\)"):
        L.HumanoidEnv(hum.HumanoidWorld(2), sense=lambda w: np.zeros(3))


def test_record_parts_and_repr(lift_demos):
    d = lift_demos
    ep = L.run(replay(d.targets), hum.HumanoidWorld(3, object_xy=d.object_xy), 5, record=())
    assert ep.world == {} and ep.agent == {} and ep.hooks == {}
    text = repr(ep)
    assert text.startswith("Episode(B=3, steps=5,")
    assert "commands (3, 5, 8)" in text and "grasp 0" in text
    with pytest.raises(ValueError, match="record must name parts"):
        L.run(still(), hum.HumanoidWorld(1), 1, record=("brain",))
    with pytest.raises(KeyError, match="no event 'sneeze'"):
        ep.count("sneeze")


def test_bad_commands_are_refused_with_the_expected_shape():
    w = hum.HumanoidWorld(2)
    with pytest.raises(ValueError, match=r"shape \(2, 7\).*arm joint targets of shape \(B=2, 8\)"):
        L.run(L.FunctionAgent(lambda s: np.zeros((2, 7)), name="bad"), w, 1)
    with pytest.raises(ValueError, match=r"bad returned a command of shape \(8,\)"):
        L.run(L.FunctionAgent(lambda s: hum.HOME, name="bad"), hum.HumanoidWorld(2), 1)
    nan = np.tile(hum.HOME, (2, 1))
    nan[1, 3] = np.nan
    with pytest.raises(ValueError, match="non-finite command"):
        L.run(L.FunctionAgent(lambda s: nan), hum.HumanoidWorld(2), 1)
    with pytest.raises(TypeError, match="expects arm joint targets"):
        L.run(L.FunctionAgent(lambda s: "up"), hum.HumanoidWorld(2), 1)
    # outside a joint limit: the world names the joint
    far = np.tile(hum.HOME, (2, 1))
    far[:, 3] = 3.0
    with pytest.raises(ValueError, match="l_elbow"):
        L.run(L.FunctionAgent(lambda s: far), hum.HumanoidWorld(2), 1)


def test_bad_agents_worlds_and_arguments():
    with pytest.raises(TypeError, match="reset\\(world\\) and act"):
        L.run(object(), hum.HumanoidWorld(1), 1)
    with pytest.raises(TypeError, match="world must be an Env"):
        L.run(still(), "table", 1)
    with pytest.raises(ValueError, match="n_steps"):
        L.run(still(), hum.HumanoidWorld(1), -1)
    with pytest.raises(TypeError, match="hooks must be"):
        L.run(still(), hum.HumanoidWorld(1), 1, hooks=[object()])
    with pytest.raises(ValueError, match="options .* are for a bare world"):
        L.as_env(L.HumanoidEnv(hum.HumanoidWorld(1)), sense="ball")
    with pytest.raises(TypeError, match="fn must be callable"):
        L.FunctionAgent(3)
    with pytest.raises(ValueError, match="reads must be"):
        L.FunctionAgent(lambda s: s, reads="mind")


# ---------------------------------------------------------------------------------------------
# the scripted tutor through the runner
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "task,n,kw",
    [
        ("lift", 3, {}),
        ("move_left", 2, {"object_xy": [0.22, -0.05]}),
        ("alternate_touch_8x", 2, {}),
        ("ball_roll", 2, {"obj": "ball"}),
        ("lift_3x", 2, {"gain": 0.5}),
    ],
)
def test_tutor_through_the_runner_gives_exactly_the_demonstrations(task, n, kw):
    d = tutor.demonstrations(task, n, np.random.default_rng(11), **kw)
    agent, world = L.tutor_agent(task, n, np.random.default_rng(11), **kw)
    T = agent.policy.plan.T
    assert T == d.sense.shape[1]
    ep = L.run(agent, world, T)
    assert np.array_equal(ep.sensation[:, :T], d.sense)
    assert np.array_equal(ep.commands, d.targets)
    assert np.array_equal(ep.world["obj_pos"][:, :T], d.obj_pos)
    assert np.array_equal(ep.world["hands"][:, :T], d.hands)
    assert np.array_equal(ep.events["held"], d.held)
    for e in hum.EVENTS:
        assert np.array_equal(ep.events[e], d.events[e]), e
    assert np.array_equal(ep.agent["label"], d.labels)
    assert np.array_equal(ep.agent["cart"], d.cart)
    assert np.array_equal(ep.agent["ik_error"], d.ik_error)
    assert agent.label_names == d.label_names
    for k, v in d.final.items():
        assert np.array_equal(ep.final[k], v), k
    if task == "ball_roll":
        assert np.array_equal(ep.world["obj_pos"][:, :T], d.obj_pos)
        ep_b = L.run(*L.tutor_agent(task, n, np.random.default_rng(11), **kw), T, sense="ball")
        assert np.array_equal(ep_b.sensation[:, :T, :3], d.ball)


def test_episode_as_training_batch():
    d = tutor.demonstrations("lift", 3, np.random.default_rng(4))
    agent, world = L.tutor_agent("lift", 3, np.random.default_rng(4))
    T = agent.policy.plan.T
    ep = L.run(agent, world, T - 1)  # T samples: the last one is the sensation after step T-1
    b = ep.batch(lengths=d.lengths)
    assert np.array_equal(b.inputs, d.sense[:, :-1]) and np.array_equal(b.targets, d.sense[:, 1:])
    assert np.array_equal(b.mask, d.mask[:, 1:].astype(float))
    assert ep.batch().mask.all()
    with pytest.raises(ValueError, match="lengths must be 3 integers"):
        ep.batch(lengths=[1, 2, 3])


def test_a_tutor_taking_over_plans_from_the_scene_it_finds():
    d = tutor.demonstrations("lift", 2, np.random.default_rng(5))
    agent, world = L.tutor_agent("lift", 2, np.random.default_rng(5))
    T = d.sense.shape[1]
    # the robot waits at home for 4 steps (the world does not change), then the tutor starts
    ep = L.run(L.switch(still(), agent, 4, reset_b=True), world, 4 + T)
    assert np.array_equal(ep.commands[:, 4:], d.targets)
    assert np.array_equal(ep.sensation[:, 4 : 4 + T], d.sense)
    # moved object: the tutor, starting later, grasps it where it now is
    agent, world = L.tutor_agent("lift", 2, np.random.default_rng(5))
    hook = L.displace_object(2, [0.0, 0.03])
    ep = L.run(L.switch(still(), agent, 4, reset_b=True), world, 4 + T, hooks=[hook])
    assert ep.count("grasp").tolist() == [1, 1] and ep.final["held"].all()
    assert np.allclose(ep.world["obj_pos"][:, 4, 1] - d.obj_pos[:, 0, 1], 0.03)


def test_tutor_agent_refuses_a_world_of_another_size():
    agent, _ = L.tutor_agent("lift", 2, np.random.default_rng(0))
    with pytest.raises(ValueError, match="B=3 worlds; this tutor plans B=2"):
        L.run(agent, hum.HumanoidWorld(3), 2)
    with pytest.raises(TypeError, match="TutorPolicy"):
        L.TutorAgent(still())


# ---------------------------------------------------------------------------------------------
# judging from the world
# ---------------------------------------------------------------------------------------------
def test_judges_read_the_world():
    rng = np.random.default_rng
    for task, lift, left, hold in (("lift", True, False, True), ("move_left", False, True, True),
                                   ("touch_both", False, False, False)):  # fmt: skip
        agent, world = L.tutor_agent(task, 2, rng(1))
        ep = L.run(agent, world, agent.policy.plan.T)
        assert L.lifted(ep).tolist() == [lift] * 2, task
        assert L.moved(ep, [0.0, 1.0], 0.05).tolist() == [left] * 2, task
        assert L.kept_hold(ep).tolist() == [hold] * 2, task
    # the same joint targets with the box 4 cm further left: the hands close on air
    d = tutor.demonstrations("lift", 2, rng(1))
    moved_box = d.object_xy + [0.0, 0.04]
    ep = L.run(replay(d.targets), hum.HumanoidWorld(2, object_xy=moved_box), d.targets.shape[1])
    assert L.lifted(ep).tolist() == [False, False] and ep.count("grasp").tolist() == [0, 0]
    assert L.lifted(L.run(still(), hum.HumanoidWorld(1), 3)).tolist() == [False]
    with pytest.raises(ValueError, match="no world record 'obj_pos'"):
        L.lifted(L.run(still(), hum.HumanoidWorld(1), 3, record=()))
    with pytest.raises(ValueError, match="direction must not be"):
        L.moved(ep, [0.0, 0.0], 0.1)


# ---------------------------------------------------------------------------------------------
# blend and switch
# ---------------------------------------------------------------------------------------------
def _const(q, name):
    return L.FunctionAgent(lambda s: np.tile(q, (len(s), 1)), name=name)


UP = hum.HOME + np.array([0.4, 0.0, 0.0, 0.2] * 2)


def test_blend_mixes_commands_with_weights_and_schedules():
    a, b = _const(hum.HOME, "a"), _const(UP, "b")
    for w, expect in ((0.0, hum.HOME), (1.0, UP), (0.25, 0.75 * hum.HOME + 0.25 * UP)):
        ep = L.run(L.blend(a, b, w), hum.HumanoidWorld(2), 3)
        assert np.array_equal(ep.commands, np.broadcast_to(expect, (2, 3, 8))), w
        assert np.array_equal(ep.agent["weight"], np.full((2, 3), w))
    # a schedule over steps, a per-robot schedule, a function of the step
    sched = np.array([0.0, 0.5, 1.0])
    ep = L.run(L.blend(a, b, sched), hum.HumanoidWorld(2), 3)
    assert np.allclose(ep.commands[:, :, 0] - hum.HOME[0], sched * (UP[0] - hum.HOME[0]))
    per_robot = np.array([[0.0, 1.0]] * 3)
    ep = L.run(L.blend(a, b, per_robot), hum.HumanoidWorld(2), 3)
    assert np.array_equal(ep.commands[0], np.tile(hum.HOME, (3, 1)))
    assert np.array_equal(ep.commands[1], np.tile(UP, (3, 1)))
    ep = L.run(L.blend(a, b, lambda t: min(1.0, 0.5 * t)), hum.HumanoidWorld(1), 3)
    assert ep.agent["weight"][0].tolist() == [0.0, 0.5, 1.0]
    # the blended command acts in the world: the arms follow it
    assert np.allclose(ep.world["q"][0, -1], UP)


def test_blend_refuses_bad_weights_and_mismatched_commands():
    a, b = _const(hum.HOME, "a"), _const(UP, "b")
    with pytest.raises(ValueError, match=r"weight must lie in \[0, 1\]"):
        L.blend(a, b, 1.5)
    with pytest.raises(ValueError, match="schedule has 2 steps; step 2"):
        L.run(L.blend(a, b, [0.1, 0.2]), hum.HumanoidWorld(1), 3)
    with pytest.raises(ValueError, match=r"at step 0 must lie in \[0, 1\]"):
        L.run(L.blend(a, b, lambda t: -1.0), hum.HumanoidWorld(1), 1)
    short = L.FunctionAgent(lambda s: np.zeros((len(s), 7)))
    with pytest.raises(ValueError, match=r"agent a returned a command of shape \(1, 8\), agent b"):
        L.run(L.blend(a, short, 0.5), hum.HumanoidWorld(1), 1)
    with pytest.raises(TypeError, match="agent b must have"):
        L.blend(a, object(), 0.5)


class Counter:
    """An agent that records the step numbers it was asked for and its resets."""

    name = "counter"

    def __init__(self, q):
        self.q, self.seen, self.resets = q, [], 0

    def reset(self, world):
        self.resets += 1

    def act(self, t, s):
        self.seen.append(t)
        return np.tile(self.q, (len(s), 1))

    def record(self):
        return {"t": np.full(1, self.seen[-1])}


def test_switch_hands_over_at_the_step():
    a, b = Counter(hum.HOME), Counter(UP)
    ep = L.run(L.switch(a, b, 2), hum.HumanoidWorld(1), 5)
    assert np.array_equal(ep.commands[0, :2], np.tile(hum.HOME, (2, 1)))
    assert np.array_equal(ep.commands[0, 2:], np.tile(UP, (3, 1)))
    assert a.seen == [0, 1] and b.seen == [0, 1, 2, 3, 4] and b.resets == 1
    assert ep.agent["a.t"][0, :2].tolist() == [0, 1] and ep.agent["a.t"][0, 2:].tolist() == [-1] * 3
    # reset_b: b starts at the switch with its own step count
    a, b = Counter(hum.HOME), Counter(UP)
    ep = L.run(L.switch(a, b, 3, reset_b=True), hum.HumanoidWorld(1), 5)
    assert a.seen == [0, 1, 2] and b.seen == [0, 1] and b.resets == 1
    assert ep.agent["b.t"][0].tolist() == [-1, -1, -1, 0, 1]
    with pytest.raises(ValueError, match="at_step"):
        L.switch(a, b, -1)
    assert L.leaves(L.blend(L.switch(a, b, 1), still(), 0.5))[:2] == [a, b]


# ---------------------------------------------------------------------------------------------
# world hooks
# ---------------------------------------------------------------------------------------------
def test_displace_object_moves_it_at_the_step_only():
    w = hum.HumanoidWorld(2)
    ep = L.run(still(), w, 5, hooks=[L.displace_object(2, [0.0, 0.04], worlds=[1])])
    y = ep.world["obj_pos"][:, :, 1] - ep.world["obj_pos"][:, :1, 1]
    assert np.allclose(y[0], 0.0)
    assert np.allclose(y[1], [0, 0, 0.04, 0.04, 0.04, 0.04])
    # the head (vision) follows one step later, only in the perturbed world
    pan = ep.sensation[:, :, 0]
    assert np.array_equal(pan[0], np.full(6, pan[0, 0]))
    assert pan[1, 2] == pan[1, 0] and pan[1, 3] > pan[1, 0]
    # the arms did exactly the same in both worlds
    assert np.array_equal(ep.world["q"][0], ep.world["q"][1])


def test_displace_ball_and_perturb():
    w = hum.HumanoidWorld(1, obj="ball", object_xy=[0.2, 0.1])
    ep = L.run(still(), w, 12, hooks=[L.displace_ball(3, [0.0, 0.0], velocity=[0.0, -0.3])])
    y = ep.world["obj_pos"][0, :, 1]
    assert np.all(y[:4] == 0.1) and y[-1] < 0.1
    calls = []
    ep = L.run(still(), hum.HumanoidWorld(1), 4, hooks=[L.perturb([0, 2], calls.append)])
    assert len(calls) == 2
    with pytest.raises(ValueError, match="needs a world with obj='ball'"):
        L.run(still(), hum.HumanoidWorld(1), 2, hooks=[L.displace_ball(0, [0.0, 0.01])])
    with pytest.raises(ValueError, match="has no displace_object"):
        L.run(L.FunctionAgent(lambda s: np.zeros((1, 2))), L.MazeEnv(BatchMaze()), 1,
              hooks=[L.displace_object(0, [0.0, 0.01])])  # fmt: skip
    with pytest.raises(ValueError, match="at least one step"):
        L.perturb([], print)


def test_sensor_noise_changes_the_sensation_only():
    rng = np.random.default_rng(0)
    clean = L.run(still(), hum.HumanoidWorld(2), 4)
    noisy = L.run(still(), hum.HumanoidWorld(2), 4,
                  hooks=[L.sensor_noise(0.01, rng, dims=[0, 1], start=1)])  # fmt: skip
    d = noisy.sensation - clean.sensation
    assert np.all(d[:, 0] == 0) and np.all(d[:, 1:4, 2:] == 0) and np.all(d[:, 1:4, :2] != 0)
    assert np.array_equal(noisy.world["q"], clean.world["q"])
    again = L.run(
        still(),
        hum.HumanoidWorld(2),
        4,
        hooks=[L.sensor_noise(0.01, np.random.default_rng(0), dims=[0, 1], start=1)],
    )
    assert np.array_equal(again.sensation, noisy.sensation)
    with pytest.raises(TypeError, match="rng"):
        L.sensor_noise(0.1, 0)


def test_replace_sense_holds_or_replays_the_sensed_dims_only():
    clean = L.run(still(), hum.HumanoidWorld(2), 5)
    held = L.run(still(), hum.HumanoidWorld(2), 5,
                 hooks=[L.replace_sense([0.3, 0.4], dims=[0, 1], start=1, stop=4)])  # fmt: skip
    np.testing.assert_array_equal(
        held.sensation[:, 1:4, :2], np.broadcast_to([0.3, 0.4], (2, 3, 2))
    )
    np.testing.assert_array_equal(held.sensation[:, [0, 4]], clean.sensation[:, [0, 4]])
    np.testing.assert_array_equal(held.sensation[..., 2:], clean.sensation[..., 2:])
    assert np.array_equal(held.world["q"], clean.world["q"])  # the world runs on unchanged
    record = np.arange(2 * 3 * 2, dtype=float).reshape(2, 3, 2) / 100
    played = L.run(still(), hum.HumanoidWorld(2), 5, hooks=[L.replace_sense(record, dims=[0, 1])])
    np.testing.assert_array_equal(played.sensation[:, :3, :2], record)  # row t at step t
    np.testing.assert_array_equal(played.sensation[:, 3:5, :2], np.repeat(record[:, -1:], 2, 1))
    with pytest.raises(ValueError, match="rows of values for B=3"):
        L.run(still(), hum.HumanoidWorld(3), 2, hooks=[L.replace_sense(record, dims=[0, 1])])
    with pytest.raises(ValueError, match="values must have shape"):
        L.replace_sense([0.1, 0.2, 0.3], dims=[0, 1])
    with pytest.raises(ValueError, match="dims must lie"):
        L.run(still(), hum.HumanoidWorld(2), 2, hooks=[L.replace_sense([0.1], dims=[99])])


# ---------------------------------------------------------------------------------------------
# the maze: the numpy twin step by step, pymunk, controllers
# ---------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def maze():
    return mobile.make_maze()


def test_twin_stepwise_equals_batchmaze_run(maze):
    B, T = 12, 150
    poses = np.tile(maze.home, (B, 1))
    ref = BatchMaze(maze).run(random_navigators(B, np.random.default_rng(1)), T, poses)
    ctl = random_navigators(B, np.random.default_rng(1))
    ep = L.run(L.ControllerAgent(ctl), L.MazeEnv(BatchMaze(maze), poses=poses), T)
    assert np.array_equal(np.swapaxes(ep.world["pose"], 0, 1), ref["poses"])
    assert np.array_equal(np.swapaxes(ep.sensation[:, :T], 0, 1), ref["sensors"])
    assert np.array_equal(np.swapaxes(ep.commands, 0, 1), ref["wheels"])
    assert np.array_equal(np.swapaxes(ep.events["in_contact"], 0, 1), ref["in_contact"])
    assert np.array_equal(ep.final["collisions"], ref["collisions"])
    assert np.array_equal(ep.count("collision"), ref["collisions"])
    assert ep.final["goal"] == maze.goals_reached(ref["poses"])
    assert ep.agent["u"].shape == (B, T, ctl.u.shape[1])


def test_pymunk_maze_through_the_runner_equals_run_maze(maze):
    B, T = 3, 60
    poses = np.tile(maze.home, (B, 1))
    ref = mobile.run_maze(random_navigators(B, np.random.default_rng(2)), T, poses, maze)
    world = mobile.MazeWorld(maze, poses)
    ep = L.run(L.ControllerAgent(random_navigators(B, np.random.default_rng(2))), world, T)
    assert np.array_equal(np.swapaxes(ep.world["pose"], 0, 1), ref["poses"])
    assert np.array_equal(np.swapaxes(ep.commands, 0, 1), ref["wheels"])
    assert np.array_equal(ep.final["collisions"], ref["collisions"])


def test_set_pose_hook_in_twin_and_pymunk(maze):
    target = maze.home + np.array([0.0, 0.15, 0.0])
    stop = L.FunctionAgent(lambda s: np.zeros((len(s), 2)))
    for world in (L.MazeEnv(BatchMaze(maze), poses=np.tile(maze.home, (2, 1))),
                  mobile.MazeWorld(maze, np.tile(maze.home, (2, 1)))):  # fmt: skip
        ep = L.run(stop, world, 4, hooks=[L.set_pose(2, target, rows=[1])])
        p = ep.world["pose"]
        assert np.allclose(p[0], maze.home), type(world).__name__
        assert np.allclose(p[1, :2], maze.home) and np.allclose(p[1, 2:], target)
    with pytest.raises(ValueError, match="wall"):
        L.run(stop, L.MazeEnv(BatchMaze(maze)), 2, hooks=[L.set_pose(1, [0.0, -5.0, 0.0])])
    with pytest.raises(ValueError, match="set_pose is for the maze"):
        L.run(still(), hum.HumanoidWorld(1), 1, hooks=[L.set_pose(0, maze.home)])


def test_controller_agent_checks_batch_and_wheels(maze):
    env = L.MazeEnv(BatchMaze(maze), poses=np.tile(maze.home, (3, 1)))
    with pytest.raises(ValueError, match="holds 2 networks but the world has B=3"):
        L.run(L.ControllerAgent(random_navigators(2, np.random.default_rng(0))), env, 1)
    fast = L.FunctionAgent(lambda s: np.full((len(s), 2), 5.0))
    with pytest.raises(ValueError, match="max_speed|wheel"):
        L.run(fast, L.MazeEnv(BatchMaze(maze), poses=maze.home[None]), 1)
    with pytest.raises(ValueError, match="needs poses"):
        L.MazeEnv(BatchMaze(maze.walls))
    with pytest.raises(ValueError, match="poses are for a BatchMaze"):
        L.MazeEnv(BatchMaze(maze).robots(maze.home[None]), poses=maze.home[None])
    # the twin's step-wise robots can be passed as they are, and go on from where they are
    robots = BatchMaze(maze).robots(np.tile(maze.home, (2, 1)))
    go = L.FunctionAgent(lambda s: np.full((len(s), 2), 0.1))
    first = L.run(go, robots, 5)
    second = L.run(go, robots, 5)
    assert np.array_equal(second.world["pose"][:, 0], first.world["pose"][:, -1])


# ---------------------------------------------------------------------------------------------
# the objects scene
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("behaviour,target", [("point", "red"), ("push", "centre")])
def test_objects_scene_tutor_through_the_runner(behaviour, target):
    T = 120
    ref = mobile_objects.run_objects(mobile_objects.tutor(behaviour, target), T)
    agent = L.FunctionAgent(mobile_objects.tutor(behaviour, target), reads="world",
                            batched=False, name=f"{behaviour} {target}")  # fmt: skip
    ep = L.run(agent, mobile_objects.ObjectsWorld(), T)
    assert np.array_equal(ep.sensation[0], ref["observations"])
    assert np.array_equal(ep.commands[0], ref["commands"])
    assert np.array_equal(ep.world["pose"][0], ref["poses"])
    assert np.array_equal(ep.world["objects"][0], ref["objects"])
    assert ep.final["pointed"] == ref["events"]["pointed"]
    assert ep.final["pushed"] == ref["events"]["pushed"]
    done = {"point": "pointed", "push": "pushed"}[behaviour]
    colour = {"red": "red", "centre": "blue"}[target]
    assert colour in ep.final[done]


def test_objects_env_refuses_batches():
    with pytest.raises(ValueError, match="unbatched function needs a world with B = 1"):
        L.run(L.FunctionAgent(lambda s: np.zeros(8), batched=False), hum.HumanoidWorld(2), 1)
    with pytest.raises(ValueError, match=r"shape \(1, 2\).*\(B=1, 3\)"):
        L.run(L.FunctionAgent(lambda s: np.zeros((1, 2))), mobile_objects.ObjectsWorld(), 1)


# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "module", [L, loop_episode, loop_hooks, loop_runner, loop_worlds, loop_judge]
)
def test_docstring_examples_run(module):
    res = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS)
    assert res.failed == 0
