"""seqbook.loop with networks: model agents stepped by the runner equal forward/generate, the unit
hooks (clamp, noise, lesion, cut_sense) change what they should and nothing else, bad input."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import seqbook.loop as L
import seqbook.nn as nn
from seqbook.loop import agents as loop_agents
from seqbook.robots import humanoid as hum
from seqbook.robots import mobile
from seqbook.robots.controllers import random_navigators
from seqbook.robots.mobile_batch import BatchMaze
from seqbook.tasks import tutor

ATOL = 1e-12
T = 12


def make_models():
    rng = np.random.default_rng
    return {
        "CTRNN": nn.CTRNN(
            10, 12, 10, tau=3.0, readout="sigmoid", n_seq=2, c0_units=[0, 1], rng=rng(1)
        ),  # fmt: skip
        "JordanCTRNN": nn.JordanCTRNN(10, 9, 6, tau=2.0, n_seq=2, rng=rng(2)),
        "RNNPB": nn.RNNPB(10, 9, 6, 2, n_seq=2, rng=rng(3)),
        "MTRNN": nn.MTRNN(
            [("vision", 2, "sigmoid"), ("arm", 8, "sigmoid")], 6, 4, n_seq=2, rng=rng(4)
        ),  # fmt: skip
    }


MODELS = make_models()


def world(B=2):
    return hum.HumanoidWorld(B, object_xy=[[0.22, 0.0], [0.24, 0.03]][:B])


# ---------------------------------------------------------------------------------------------
# stepping through the world equals the model's own forward / generate
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(MODELS))
def test_open_loop_through_the_world_equals_forward(name):
    net = MODELS[name]
    ep = L.run(L.humanoid_agent(net, index=[1, 0]), world(), T)
    x, y = ep.agent["x"], ep.agent["y"]
    assert np.array_equal(x, ep.sensation[:, :T])  # the model read the world's sensation
    ref = net.forward(x, index=[1, 0])["y"]
    np.testing.assert_allclose(y, ref, rtol=0, atol=ATOL)
    # the command is the predicted arm joints, and the arms went there (gain 1)
    assert np.array_equal(ep.commands, L.arm_targets(y[:, :, 2:]))
    np.testing.assert_allclose(ep.world["q"][:, 1:], ep.commands, rtol=0, atol=1e-15)


@pytest.mark.parametrize("name", list(MODELS))
def test_closed_loop_equals_generate(name):
    net = MODELS[name]
    ep = L.run(L.humanoid_agent(net, index=[0, 1], mix=1.0), world(), T)
    ref = net.generate(ep.sensation[:, 0], T, index=[0, 1])["y"]
    np.testing.assert_allclose(ep.agent["y"], ref, rtol=0, atol=ATOL)


@pytest.mark.parametrize("name", ["CTRNN", "JordanCTRNN"])
def test_per_dim_mix_equals_forward_with_that_mix(name):
    net = MODELS[name]
    mix = np.r_[1.0, 1.0, np.full(8, 0.3)]
    ep = L.run(L.humanoid_agent(net, index=[0, 1], mix=mix), world(), T)
    ref = net.forward(ep.agent["x"], index=[0, 1], mix=mix)["y"]
    np.testing.assert_allclose(ep.agent["y"], ref, rtol=0, atol=ATOL)


def test_resume_from_a_state_continues_the_run():
    net = MODELS["JordanCTRNN"]
    full = L.run(L.humanoid_agent(net, index=0), world(2), 10)
    w = world(2)
    agent = L.humanoid_agent(net, index=0)
    first = L.run(agent, w, 6)
    rest = L.run(L.humanoid_agent(net, initial=agent.state), w, 4)  # the world goes on too
    assert np.array_equal(np.concatenate([first.commands, rest.commands], 1), full.commands)
    assert np.array_equal(rest.sensation, full.sensation[:, 6:])


def test_record_states_and_units_access():
    net = MODELS["MTRNN"]
    agent = L.humanoid_agent(net, index=0, record_states=True)
    ep = L.run(agent, world(2), 5)
    groups = net.unit_groups()
    assert ep.agent["units"].shape == (2, 5, net.N)
    # the recorded io units are the prediction (MTRNN reads out its io units)
    assert np.array_equal(ep.agent["units"][:, :, groups["io"]], ep.agent["y"])
    assert np.array_equal(agent.get_units("slow"), ep.agent["units"][:, -1, groups["slow"]])
    # the whole state: the potentials equal forward's (the same run, stepped)
    u = net.forward(ep.agent["x"], index=[0, 0])["u"]
    np.testing.assert_allclose(ep.agent["state.u"], u, rtol=0, atol=ATOL)
    jordan = L.run(L.humanoid_agent(MODELS["JordanCTRNN"], index=0, record_states=True),
                   world(2), 4)  # fmt: skip
    assert {"state.context", "state.x_state", "state.h"} <= set(jordan.agent)


def test_model_agent_bad_input():
    j, c = MODELS["JordanCTRNN"], MODELS["CTRNN"]
    with pytest.raises(TypeError, match="step API"):
        L.ModelAgent(object())
    with pytest.raises(ValueError, match=r"to_input returned shape \(2, 9\).*\(B=2, n_in=10\)"):
        L.run(L.ModelAgent(j, lambda s: s[:, :9], index=0), world(), 1)
    with pytest.raises(ValueError, match=r"mix must lie in \[0, 1\]"):
        L.ModelAgent(j, mix=1.5)
    with pytest.raises(ValueError, match=r"mix must have shape \(10,\)"):
        L.ModelAgent(j, mix=[0.5, 0.5])
    with pytest.raises(ValueError, match="n_seq=2.*pass index="):
        L.run(L.humanoid_agent(j), hum.HumanoidWorld(3), 1)
    with pytest.raises(ValueError, match="sense='ball' needs a model with 11 inputs"):
        L.humanoid_agent(j, sense="ball")
    # a state of another model, or of another batch size
    with pytest.raises(ValueError, match="state of another model \\(CTRNN\\)"):
        L.run(L.humanoid_agent(j, initial=c.initial_state(0, 2)), world(), 1)
    with pytest.raises(ValueError, match="batch of 3, the world has B=2"):
        L.run(L.humanoid_agent(j, initial=j.initial_state(0, 3)), world(), 1)
    with pytest.raises(TypeError, match="initial must be a seqbook.nn.State"):
        L.humanoid_agent(j, initial=np.zeros((2, 6)))
    with pytest.raises(ValueError, match="not both"):
        L.humanoid_agent(j, initial=j.initial_state(0, 2), index=0)
    # a command of the wrong shape from a model adapter
    with pytest.raises(ValueError, match=r"model returned a command of shape \(2, 10\)"):
        L.run(L.ModelAgent(j, index=0), world(), 1)


# ---------------------------------------------------------------------------------------------
# unit hooks on models
# ---------------------------------------------------------------------------------------------
def _run(net, hooks=(), B=2, steps=T, **kw):
    return L.run(L.humanoid_agent(net, index=0, record_states=True, **kw), world(B), steps,
                 hooks=hooks)  # fmt: skip


@pytest.mark.parametrize("name,group", [("JordanCTRNN", "context"), ("MTRNN", "slow"),
                                        ("CTRNN", [3, 4]), ("RNNPB", "pb")])  # fmt: skip
def test_clamp_holds_the_group_and_changes_nothing_before(name, group):
    net = MODELS[name]
    idx = net.unit_groups()[group] if isinstance(group, str) else np.asarray(group)
    values = np.linspace(0.2, 0.8, idx.size)
    free = _run(net)
    held = _run(net, [L.clamp(group, values, start=4)])
    u = held.agent["units"]
    # from the step before the clamp starts, the recorded (carried-over) state is clamped
    assert np.allclose(u[:, 3:, idx], values, rtol=0, atol=1e-12)
    assert np.array_equal(held.commands[:, :4], free.commands[:, :4])
    assert np.array_equal(held.agent["units"][:, :3], free.agent["units"][:, :3])
    assert not np.allclose(held.agent["y"][:, 5:], free.agent["y"][:, 5:])
    # a window: released at stop, the group moves again
    win = _run(net, [L.clamp(group, values, start=2, stop=6)])
    assert np.allclose(win.agent["units"][:, 1:5, idx], values, atol=1e-12)
    if name != "RNNPB":  # (the PB is a constant unless it is regressed)
        assert not np.allclose(win.agent["units"][:, 7:, idx], values)


def test_clamp_without_values_fixes_the_group_where_it_is():
    net = MODELS["MTRNN"]
    slow = net.unit_groups()["slow"]
    free = _run(net)
    fixed = _run(net, [L.clamp("slow", start=5)])
    at5 = free.agent["units"][:, 4, slow]  # the state carried into step 5
    assert np.allclose(fixed.agent["units"][:, 4:, slow], at5[:, None], atol=1e-12)
    assert np.array_equal(fixed.commands[:, :5], free.commands[:, :5])
    # lesion(fix=...) is the same
    les = _run(net, [L.lesion(fix="slow", at_step=5)])
    assert np.array_equal(les.agent["units"], fixed.agent["units"])


def test_clamp_and_noise_refuse_unknown_groups_and_bad_values():
    net = MODELS["JordanCTRNN"]
    with pytest.raises(ValueError, match=r"no unit group 'slow'; its groups are \['all', 'bottom'"):
        _run(net, [L.clamp("slow", 0.5)])
    with pytest.raises(ValueError, match="do not broadcast to the group's"):
        _run(net, [L.clamp("context", np.zeros(4))])
    with pytest.raises(ValueError, match="what must be"):
        L.clamp("context", 0.5, what="v")
    with pytest.raises(ValueError, match="no unit group 'fast'"):
        _run(net, [L.noise("fast", 0.1, np.random.default_rng(0))])
    with pytest.raises(TypeError, match="rng"):
        L.noise("context", 0.1, rng=1)
    with pytest.raises(ValueError, match="needs an agent with units"):
        L.run(L.FunctionAgent(lambda s: np.tile(hum.HOME, (len(s), 1))), world(), 1,
              hooks=[L.clamp("context", 0.5)])  # fmt: skip
    with pytest.raises(ValueError, match="stop"):
        L.clamp("context", 0.5, start=3, stop=2)


def test_noise_is_seeded_and_starts_where_asked():
    net = MODELS["MTRNN"]
    slow = net.unit_groups()["slow"]
    free = _run(net)
    zero = _run(net, [L.noise("slow", 0.0, np.random.default_rng(0))])
    assert np.array_equal(zero.agent["y"], free.agent["y"])
    a = _run(net, [L.noise("slow", 0.5, np.random.default_rng(7), start=3)])
    b = _run(net, [L.noise("slow", 0.5, np.random.default_rng(7), start=3)])
    assert np.array_equal(a.agent["y"], b.agent["y"])
    assert np.array_equal(a.commands[:, :3], free.commands[:, :3])
    assert not np.allclose(a.agent["units"][:, 3:, slow], free.agent["units"][:, 3:, slow])
    drawn = a.hooks["noise.noise"]
    assert (
        drawn.shape == (2, T, slow.size) and np.all(drawn[:, :3] == 0) and np.all(drawn[:, 3:] != 0)
    )
    # a window; two noise hooks are recorded apart
    c = _run(net, [L.noise("slow", 0.5, np.random.default_rng(7), start=3, stop=4),
                   L.noise("fast", 0.1, np.random.default_rng(8))])  # fmt: skip
    assert np.all(c.hooks["noise[0].noise"][:, 4:] == 0)
    assert c.hooks["noise[1].noise"].shape == (2, T, net.unit_groups()["fast"].size)


def test_lesion_equals_running_the_lesioned_model():
    net = MODELS["JordanCTRNN"]
    cut = [("context", "hidden")]
    cut_net = net.lesioned(cut=cut)
    direct = L.run(L.humanoid_agent(cut_net, index=0), world(), T)
    agent = L.humanoid_agent(net, index=0)
    hooked = L.run(agent, world(), T, hooks=[L.lesion(cut)])
    assert np.array_equal(hooked.agent["y"], direct.agent["y"])
    assert agent.model is net and agent.state.model is net  # intact again after the run
    free = L.run(L.humanoid_agent(net, index=0), world(), T)
    later = L.run(L.humanoid_agent(net, index=0), world(), T, hooks=[L.lesion(cut, at_step=5)])
    assert np.array_equal(later.agent["y"][:, :5], free.agent["y"][:, :5])
    assert not np.allclose(later.agent["y"][:, 6:], free.agent["y"][:, 6:])
    with pytest.raises(ValueError, match="no unit group 'upper'"):
        L.run(L.humanoid_agent(net, index=0), world(), 1, hooks=[L.lesion([("upper", "io")])])
    with pytest.raises(ValueError, match="pairs"):
        L.lesion([("context",)])


def test_cut_sense_feeds_the_own_prediction():
    net = MODELS["JordanCTRNN"]
    vision_cut = L.run(L.humanoid_agent(net, index=0), world(), T, hooks=[L.cut_sense("vision")])
    by_mix = L.run(L.humanoid_agent(net, index=0, mix=np.r_[1.0, 1.0, np.zeros(8)]), world(), T)
    assert np.array_equal(vision_cut.agent["y"], by_mix.agent["y"])
    # every sense cut: motor imagery, the model's own closed loop
    blind = L.run(L.humanoid_agent(net, index=0), world(), T, hooks=[L.cut_sense(np.arange(10))])
    ref = net.generate(blind.sensation[:, 0], T, index=[0, 0])["y"]
    np.testing.assert_allclose(blind.agent["y"], ref, rtol=0, atol=ATOL)
    # from a step on (pantomime): the same run until then; the world still turns the head
    free = L.run(L.humanoid_agent(net, index=0), world(), T)
    late = L.run(L.humanoid_agent(net, index=0), world(), T, hooks=[L.cut_sense("vision", start=5)])
    assert np.array_equal(late.agent["y"][:, :5], free.agent["y"][:, :5])
    assert not np.allclose(late.agent["y"][:, 6:], free.agent["y"][:, 6:])
    # a window ends: the mix goes back to the agent's own
    win = L.run(L.humanoid_agent(net, index=0), world(), T,
                hooks=[L.cut_sense("vision", start=2, stop=4)])  # fmt: skip
    assert win.agent["x"].shape == (2, T, 10)
    with pytest.raises(ValueError, match=r"no input group 'smell'; known: \['arm', 'vision'\]"):
        L.run(L.humanoid_agent(net, index=0), world(), 1, hooks=[L.cut_sense("smell")])
    with pytest.raises(ValueError, match=r"input dims must lie in \[0, 10\)"):
        L.run(L.humanoid_agent(net, index=0), world(), 1, hooks=[L.cut_sense([12])])


def test_hooks_pick_their_agent_in_a_blend():
    net = MODELS["JordanCTRNN"]
    a = L.humanoid_agent(net, index=0, name="first")
    b = L.humanoid_agent(MODELS["RNNPB"], index=0, name="second")
    with pytest.raises(ValueError, match="several agents have units"):
        L.run(L.blend(a, b, 0.5), world(), 1, hooks=[L.clamp("context", 0.5)])
    ep = L.run(L.blend(a, b, 0.5), world(), 3, hooks=[L.clamp("pb", 0.9, agent="second")])
    assert ep.agent["a.y"].shape == (2, 3, 10) and "b.y" in ep.agent
    with pytest.raises(ValueError, match="agent 'third' is not among"):
        L.run(L.blend(a, b, 0.5), world(), 1, hooks=[L.clamp("pb", 0.9, agent="third")])


def test_pb_regressor_acts_on_its_prediction_while_the_pb_adapts():
    net = nn.RNNPB(11, 9, 6, 2, n_seq=2, rng=np.random.default_rng(3))
    make = lambda: nn.OnlinePBRegressor(net, window=5, passes=3, lr=0.5)  # noqa: E731
    agent = L.humanoid_agent(make(), sense="ball")
    assert isinstance(agent, L.PBRegressorAgent)
    w = hum.HumanoidWorld(2, obj="ball", object_xy=[0.2, 0.05])
    hook = L.displace_ball(4, [0.0, 0.0], velocity=[0.0, -0.3], worlds=[1])
    ep = L.run(agent, w, 10, sense="ball", hooks=[hook])
    # the same regressor fed the recorded sensations gives the same PB and predictions
    reg = make()
    out = [reg.step(ep.agent["x"][:, t]) for t in range(10)]
    assert np.array_equal(np.stack([o[0] for o in out], 1), ep.agent["pb"])
    assert np.array_equal(np.stack([o[1] for o in out], 1), ep.agent["y"])
    assert np.array_equal(ep.commands, L.arm_targets(ep.agent["y"][:, :, 3:]))
    assert ep.agent["pb"].shape == (2, 10, 2) and np.all(ep.agent["pb"][:, 0] == 0.5)
    assert not np.array_equal(ep.agent["pb"][0, 6:], ep.agent["pb"][1, 6:])  # the nudge shows
    with pytest.raises(TypeError, match="OnlinePBRegressor"):
        L.PBRegressorAgent(net)


# ---------------------------------------------------------------------------------------------
# developmental tutoring: a network and the tutor blended
# ---------------------------------------------------------------------------------------------
def test_network_and_tutor_blended():
    net = MODELS["JordanCTRNN"]
    tut, w = L.tutor_agent("lift", 2, np.random.default_rng(0))
    Tt = tut.policy.plan.T
    ep = L.run(L.blend(L.humanoid_agent(net, index=0), tut, 0.5), w, Tt)
    net_cmd = L.arm_targets(ep.agent["a.y"][:, :, 2:])
    assert np.array_equal(ep.commands, 0.5 * net_cmd + 0.5 * ep.agent["b.targets"])
    # the tutor saw the same scene at step 0 as in its demonstration, and then corrected a
    # robot that went half its own way
    d = tutor.demonstrations("lift", 2, np.random.default_rng(0))
    assert np.array_equal(ep.agent["b.targets"][:, 0], d.targets[:, 0])
    assert not np.allclose(ep.world["q"][:, -1], d.final["q"])
    assert ep.agent["b.label"].shape == (2, Tt)


# ---------------------------------------------------------------------------------------------
# networks in the objects scene and the maze
# ---------------------------------------------------------------------------------------------
def test_a_network_in_the_objects_scene():
    from seqbook.robots.mobile_objects import ObjectsScene, ObjectsWorld, observation_bounds

    sc = ObjectsScene()
    lo, hi = observation_bounds(sc)
    net = nn.CTRNN(26, 10, 3, tau=2.0, readout="sigmoid", rng=np.random.default_rng(0))
    limits = np.array([sc.robot.max_speed, sc.robot.max_speed, sc.arm_max_rate])
    agent = L.ModelAgent(
        net,
        to_input=lambda s: (s - lo) / (hi - lo),  # observations scaled to [0, 1]
        to_command=lambda y: (2.0 * y - 1.0) * limits,  # (v_left, v_right, arm rate)
        index=0,
    )
    ep = L.run(agent, ObjectsWorld(sc), 25)
    ref = net.forward(ep.agent["x"], index=[0])["y"]
    np.testing.assert_allclose(ep.agent["y"], ref, rtol=0, atol=ATOL)
    assert np.array_equal(ep.commands, (2.0 * ep.agent["y"] - 1.0) * limits)
    assert ep.world["pose"].shape == (1, 26, 3) and not np.allclose(ep.world["pose"][0, -1],
                                                                    ep.world["pose"][0, 0])  # fmt: skip
    assert set(ep.final) >= {"pointed", "pushed", "struck"}
    # an adapter that also reads the sensation: the predicted arm angle becomes a rate command
    # towards it from the sensed angle (the adapter of chapter 09)
    span = hi[25] - lo[25]

    def rate(y, s):
        angle = lo[25] + y[:, 2] * span
        r = np.clip(2.0 * (angle - s[:, 25]), -sc.arm_max_rate, sc.arm_max_rate)
        return np.column_stack([(2.0 * y[:, :2] - 1.0) * sc.robot.max_speed, r])

    ep = L.run(L.ModelAgent(net, lambda s: (s - lo) / (hi - lo), rate, index=0),
               ObjectsWorld(sc), 10)  # fmt: skip
    assert np.array_equal(ep.commands[0, :, 2], rate(ep.agent["y"][0], ep.sensation[0, :10])[:, 2])


def test_a_network_in_the_maze_twin():
    maze = mobile.make_maze()
    B = 5
    net = nn.CTRNN(8, 6, 2, tau=2.0, readout="sigmoid", rng=np.random.default_rng(1))
    agent = L.ModelAgent(net, to_command=lambda y: 0.2 * (2.0 * y - 1.0), index=0)
    ep = L.run(agent, BatchMaze(maze), 50, poses=np.tile(maze.home, (B, 1)))
    ref = net.forward(ep.agent["x"], index=np.zeros(B, int))["y"]
    np.testing.assert_allclose(ep.agent["y"], ref, rtol=0, atol=ATOL)
    assert ep.world["pose"].shape == (B, 51, 3) and len(ep.final["goal"]) == B


# ---------------------------------------------------------------------------------------------
# controllers in the maze
# ---------------------------------------------------------------------------------------------
def test_controller_units_hooks():
    maze = mobile.make_maze()
    B = 4
    poses = np.tile(maze.home, (B, 1))
    env = lambda: L.MazeEnv(BatchMaze(maze), poses=poses)  # noqa: E731
    ctl = lambda: random_navigators(B, np.random.default_rng(3))  # noqa: E731
    free = L.run(L.ControllerAgent(ctl()), env(), 40)
    held = L.run(L.ControllerAgent(ctl()), env(), 40, hooks=[L.clamp([3, 4], 0.7, start=10)])
    a = 0.5 * (1 + np.tanh(0.5 * held.agent["u"][:, 9:, 3:5]))
    assert np.allclose(a, 0.7, atol=1e-12)
    assert np.array_equal(held.commands[:, :10], free.commands[:, :10])
    assert not np.array_equal(held.commands[:, 12:], free.commands[:, 12:])
    noisy = L.run(L.ControllerAgent(ctl()), env(), 40,
                  hooks=[L.noise("all", 0.3, np.random.default_rng(0), start=20)])  # fmt: skip
    assert np.array_equal(noisy.commands[:, :20], free.commands[:, :20])
    assert not np.array_equal(noisy.commands[:, 21:], free.commands[:, 21:])
    with pytest.raises(ValueError, match=r"units must be indices in \[0, 5\)"):
        L.run(L.ControllerAgent(ctl()), env(), 1, hooks=[L.clamp([7], 0.5)])
    with pytest.raises(ValueError, match="no unit group 'bottleneck'"):
        L.run(L.ControllerAgent(ctl()), env(), 1, hooks=[L.clamp("bottleneck", 0.5)])


def _bottleneck(B, seed):
    from seqbook.robots.controllers import CTRNNController, bottleneck_layout

    lay = bottleneck_layout()
    rng = np.random.default_rng(seed)
    N = lay.n_neurons
    W_out = np.zeros((B, 2, N))
    W_out[:, 0, 0] = W_out[:, 1, 1] = 4.0
    return CTRNNController(
        rng.normal(0, 1.0, (B, N, N)), rng.normal(0, 1.0, (B, N, 8)), rng.normal(0, 0.5, (B, N)),
        np.full((B, N), 3.0), W_out, np.full((B, 2), -1.0), 0.2, layout=lay,
    )  # fmt: skip


def test_bottleneck_controller_clamp_and_lesion_through_the_runner():
    maze = mobile.make_maze()
    B = 3
    poses = np.tile(maze.home, (B, 1))
    env = lambda: L.MazeEnv(BatchMaze(maze), poses=poses)  # noqa: E731
    agent = L.ControllerAgent(_bottleneck(B, 0))
    free = L.run(agent, env(), 30)
    bn = agent.unit_groups()["bottleneck"]
    held = L.run(agent, env(), 30, hooks=[L.clamp("bottleneck", [0.2, 0.8], start=5, stop=20)])
    a = 0.5 * (1 + np.tanh(0.5 * held.agent["u"][:, :, bn]))
    assert np.allclose(a[:, 4:19], [0.2, 0.8], atol=1e-12)
    assert not np.allclose(a[:, 21:], [0.2, 0.8])
    assert np.array_equal(held.commands[:, :5], free.commands[:, :5])
    # the controller is released after the run: the same agent runs as before
    again = L.run(agent, env(), 30)
    assert np.array_equal(again.commands, free.commands)
    # a clamp to the end is released too
    L.run(agent, env(), 10, hooks=[L.clamp("bottleneck", [0.2, 0.8])])
    assert np.array_equal(L.run(agent, env(), 30).commands, free.commands)
    # lesion from the start equals the lesioned controller; the agent gets its network back
    cut = [("lower", "bottleneck")]
    les = L.run(agent, env(), 30, hooks=[L.lesion(cut)])
    direct = L.run(L.ControllerAgent(_bottleneck(B, 0).lesioned(cut=cut)), env(), 30)
    assert np.array_equal(les.commands, direct.commands)
    assert np.array_equal(les.agent["u"], direct.agent["u"])
    assert np.array_equal(L.run(agent, env(), 30).commands, free.commands)
    late = L.run(agent, env(), 30, hooks=[L.lesion([("sensors", "lower")], at_step=10)])
    assert np.array_equal(late.commands[:, :10], free.commands[:, :10])
    assert not np.array_equal(late.commands[:, 11:], free.commands[:, 11:])
    with pytest.raises(ValueError, match="no unit group 'middle'"):
        L.run(agent, env(), 1, hooks=[L.lesion([("middle", "upper")])])


# ---------------------------------------------------------------------------------------------
def test_agents_docstring_examples_run():
    res = doctest.testmod(loop_agents, optionflags=doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS)
    assert res.failed == 0
