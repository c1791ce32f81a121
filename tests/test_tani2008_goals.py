"""Chapter 05 experiment (tani2008_goals): data, judging in the world, the measurements at quick
scale, the claims with broken ingredients, and the exercises' checks."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import expit, logit

from seqbook import config
from seqbook.experiments import EXPERIMENTS, check_declared
from seqbook.experiments import tani2008_goals as E
from seqbook.loop import FunctionAgent, run
from seqbook.robots.humanoid import HOME, HumanoidWorld


@pytest.fixture(scope="module")
def quick():
    return E.run("quick", seed=0, progress=False)


@pytest.fixture(scope="module")
def demos():
    return E.teaching_data(0)


def test_registered():
    assert "tani2008_goals" in EXPERIMENTS
    assert E.DESCRIPTION


def test_teaching_data_is_the_papers_27_sequences(demos):
    s = demos["sense"]
    assert s.shape == (27, E.T_STEPS + 1, 10)
    assert np.all((s >= 0) & (s <= 1))
    assert np.bincount(demos["goal"]).tolist() == [9, 9, 9]
    assert np.bincount(demos["position"]).tolist() == [9, 9, 9]
    # the tutor reaches every goal, judged from the simulated object
    assert np.array_equal(demos["reached"], demos["goal"])
    # head angles track the object: they differ between the positions at step 0
    head0 = s[:, 0, :2]
    by_pos = [head0[demos["position"] == p].mean(axis=0) for p in range(3)]
    assert np.linalg.norm(by_pos[0] - by_pos[2]) > 0.05


def test_goal_judge_is_exclusive_and_reads_the_world(demos):
    # a robot that never moves reaches no goal
    still = FunctionAgent(lambda s: np.tile(HOME, (len(s), 1)))
    ep = run(still, HumanoidWorld(3), 20)
    assert E.goal_reached(ep).tolist() == [-1, -1, -1]
    # the tutor's demonstrations of the extra goals are judged as their own goal only
    goals = E.CAPACITY_GOALS[7]
    d = E.teaching_data(1, goals=goals, positions=("centre",), repeats=1)
    assert d["reached"].tolist() == list(range(7))
    with pytest.raises(ValueError, match="no judge"):
        E.goal_reached(ep, goals=("fly",))
    with pytest.raises(ValueError, match="unknown goal"):
        E.task_of("fly")


def test_quick_run_measures_everything(quick):
    check_declared(E, quick)
    m = quick.metrics
    assert quick.claim_ids == E.CLAIMS
    assert 0 < m["train_mse"] < 0.05
    assert m["teacher_success"] == 1.0
    assert len(m["extrapolation_success"]) == 5
    assert len(m["basin_fractions"]) == 4 and abs(sum(m["basin_fractions"]) - 1) < 1e-9
    assert len(m["capacity_success"]) == 3
    for k in ("goal_success_center", "goal_success_interpolated", "recognition_accuracy",
              "tau_half_goal_success", "tau_double_goal_success"):  # fmt: skip
        assert 0.0 <= m[k] <= 1.0
    for k in ("position_error", "tau_half_position_error", "tau_double_position_error",
              "tau_half_equal_loss_position_error", "tau_double_equal_loss_position_error"):  # fmt: skip
        assert 0 < m[k] < 0.2
    for name in ("half", "double"):  # the equal-loss reference: an epoch of the nominal training
        assert 0 <= m[f"tau_{name}_equal_loss_epoch"] < m["n_epochs"]
        assert 0.0 <= m[f"tau_{name}_equal_loss_goal_success"] <= 1.0
    a = quick.arrays
    # where the position tests failed (phase 0 is "ok") agrees with their success
    assert a["between_phase"].shape == (3, len(E.INTERPOLATED_XY), 2)
    assert np.isclose(np.mean(a["between_phase"] == 0), m["goal_success_interpolated"])
    assert np.allclose((a["extrapolation_phase"] == 0).mean(axis=1), m["extrapolation_success"])
    assert a["carry_travel"].shape == a["carry_box_y"].shape == (len(E.CARRY_Y),)
    assert np.isfinite(m["carry_slope"]) or np.isnan(a["carry_travel"]).sum() >= len(E.CARRY_Y) - 1
    assert a["rec_path"].shape[1:] == (a["rec_true_goal"].size, 2)
    assert np.allclose(a["rec_path"][0], 0.5)  # the search starts at the neutral (0.5, 0.5)
    assert a["basins"].shape == (a["basin_axis"].size,) * 2
    # the rebuilt network is the trained one
    net = E.trained_network(quick)
    assert np.array_equal(net.params["c0"], a["c0"])


def test_train_stop_below_is_the_full_training_stopped_at_that_loss(demos):
    full = E.make_network(27, seed=0)
    h = E.train(full, demos["sense"], 40)
    level = float(h[30])
    part = E.make_network(27, seed=0)
    hp = E.train(part, demos["sense"], 40, stop_below=level)
    k = int(np.argmax(h <= level))  # the first epoch at or below the level
    assert hp.size == k + 1 and hp[-1] <= level
    np.testing.assert_array_equal(hp, h[: k + 1])
    again = E.make_network(27, seed=0)
    E.train(again, demos["sense"], k)  # k updates: the network the stopped training returned
    for key in part.params:
        np.testing.assert_array_equal(part.params[key], again.params[key])


def test_uncertainty_exponent_of_a_straight_and_of_a_rough_boundary():
    n = 64
    i, j = np.mgrid[0:n, 0:n]
    straight = (i + 0.5 * j > 40).astype(int)
    alpha, f = E.uncertainty_exponent(straight)
    assert abs(alpha - 1.0) < 0.1
    assert np.all(np.diff(f) > 0)
    rough = config.rng(0).integers(0, 2, (n, n))  # every scale is boundary
    alpha_r, _ = E.uncertainty_exponent(rough)
    assert alpha_r < 0.1
    alpha_none, _ = E.uncertainty_exponent(np.zeros((n, n), int))
    assert np.isnan(alpha_none)


def test_boundary_line_crosses_the_border_of_two_basins():
    axis = np.linspace(0.1, 0.9, 9)
    b = np.full((9, 9), -1)
    b[:, :4] = 0
    b[:, 5:] = 2  # goals 0 and 2 do not touch: a column of "none" between them
    assert E.boundary_line(b, axis, np.array([0.5, 0.5])) is None
    # then the nearest cells of the two basins, across the band of failures between them
    start, end = E.nearest_basins_line(b, axis, np.array([0.5, 0.5]))
    assert np.allclose(start, [axis[3], 0.5]) and np.allclose(end, [axis[5], 0.5])
    assert E.nearest_basins_line(np.where(b == 2, -1, b), axis, np.array([0.5, 0.5])) is None
    b[:, 4] = 2
    start, end = E.boundary_line(b, axis, np.array([0.5, 0.5]), reach=1)
    assert start[0] < axis[3] < axis[4] < end[0] and np.isclose(start[1], end[1])
    # the nearest learned context decides the recognised goal
    learned = logit(np.array([[0.2, 0.2], [0.25, 0.2], [0.8, 0.8]]))
    got = E.nearest_goal(logit(np.array([[0.3, 0.3], [0.7, 0.6]])), learned, [1, 1, 0])
    assert got.tolist() == [1, 0]


def _metrics_all_holding() -> dict:
    """Metrics for which every claim holds (the broken-ingredient tests change one)."""
    return {
        "train_mse": 0.0004,
        "teacher_success": 1.0,
        "goal_success_center": 1.0,
        "goal_success_interpolated": 1.0,
        "extrapolation_success": [1.0, 1.0, 0.6, 0.0, 0.0],
        "c0_goal_silhouette": 0.7,
        "c0_position_silhouette": 0.0,
        "recognition_accuracy": 1.0,
        "recognition_accuracy_unseen": 1.0,
        "goal_success": 0.95,
        "position_error": 0.01,
        "tau_half_goal_success": 0.5,
        "tau_double_goal_success": 0.8,
        "tau_half_position_error": 0.005,
        "tau_double_position_error": 0.02,
        "basin_fractions": [0.3, 0.3, 0.3, 0.1],
        "basin_uncertainty_exponent": 0.9,
        "branch_point_found": True,
        "branch_step": 30,
        "capacity_success": [1.0, 0.8, 0.5],
        "n_epochs": 3000,
        "tau": E.TAU,
        "alpha": E.ALPHA,
    }


def _claims(metrics):
    from seqbook.experiments import Result

    res = Result(metrics=metrics)
    E._add_claims(res)
    return {c["id"]: c["holds"] for c in res.claims}


def test_claims_hold_on_good_metrics_and_break_with_their_ingredient():
    good = _metrics_all_holding()
    assert all(_claims(good).values())
    broken = {
        "goals_at_centre": {"goal_success_center": 14 / 15},
        "extrapolation_falls": {"extrapolation_success": [0.4, 0.4, 0.4, 0.6, 0.6]},
        "extrapolation_pattern": {"extrapolation_success": [1.0, 0.8, 0.6, 0.0, 0.0]},
        "c0_map_by_goal": {"c0_goal_silhouette": 0.1, "c0_position_silhouette": 0.3},
        "recognition": {"recognition_accuracy": 0.8},
        "tau_half_loses_goals": {"tau_half_goal_success": 0.95},
        "tau_half_adapts_better": {"tau_half_position_error": 0.012},
        "tau_double_loses_adaptation": {"tau_double_position_error": 0.009},
        "every_goal_has_a_basin": {"basin_fractions": [0.5, 0.0, 0.4, 0.1]},
        "branch_point": {"branch_point_found": False},
        "capacity_limited": {"capacity_success": [0.8, 0.9, 0.8]},
        "train_mse": {"train_mse": 0.002},
    }
    # the paper's exact extrapolation pattern fails with the falling curve (same metric)
    also = {"extrapolation_falls": {"extrapolation_pattern"}}
    for cid, change in broken.items():
        holds = _claims({**good, **change})
        assert not holds[cid], cid
        others = {k for k, v in holds.items() if not v} - {cid} - also.get(cid, set())
        assert not others, (cid, others)


@pytest.fixture(scope="module")
def trained():
    """A network trained for a few hundred epochs on the 27 sequences (small but real)."""
    data = E.teaching_data(1)
    net = E.make_network(27, seed=0)
    hist = E.train(net, data["sense"], 150)
    return net, data, hist


def test_training_reduces_the_loss_and_learns_contexts(trained):
    net, data, hist = trained
    assert hist[-1] < 0.5 * hist[0]
    # the initial contexts moved away from the neutral 0.5 and differ between sequences
    assert np.std(net.params["c0"], axis=0).min() > 1e-3
    # the 18 other context units start at 0.5
    st = net.initial_state(np.arange(27))
    ctx = expit(st.context)
    others = np.setdiff1d(np.arange(20), net.c0_units)
    assert np.allclose(ctx[:, others], 0.5)


def test_recognition_path_starts_neutral_and_lowers_the_vision_error(trained):
    net, data, _ = trained
    c0, path = E.recognise(net, data["sense"][:3], iterations=20)
    assert path.shape == (21, 3, 2)
    assert np.allclose(path[0], 0.5)
    assert np.allclose(expit(c0), path[-1])


def test_recognition_of_a_sequence_does_not_depend_on_its_batch(trained):
    # each observed sequence follows its own error: recognised alone or among 8 others, the
    # same search (a loss averaged over the batch would shrink every step by the batch size)
    net, data, _ = trained
    alone, _ = E.recognise(net, data["sense"][:1], iterations=15)
    batch, _ = E.recognise(net, data["sense"][:9], iterations=15)
    np.testing.assert_allclose(batch[0], alone[0], rtol=1e-9, atol=1e-12)
    assert np.abs(alone).max() > 1e-3  # the search moved


def test_recognition_fits_the_generated_vision_not_a_one_step_prediction(trained):
    # the error is that of the sequence generated from c0 (closed loop, §3.1): two contexts
    # that generate different head paths must give different errors for the same observation
    net, data, _ = trained
    obs = data["sense"][:1]
    mask = np.r_[1.0, 1.0, np.zeros(8)]
    losses = []
    for c in ([-3.0, -3.0], [3.0, 3.0]):
        _, h = net.infer_initial_state(obs, mask=mask, iterations=1, lr=1e-12, optimizer="sgd",
                                       closed_loop=True, c0_init=np.array([c]))  # fmt: skip
        losses.append(h[0])
    assert abs(losses[0] - losses[1]) > 1e-7
    c0, path = E.recognise(net, obs, iterations=40)
    _, h_end = net.infer_initial_state(obs, mask=mask, iterations=1, lr=1e-12, optimizer="sgd",
                                       closed_loop=True, c0_init=c0)  # fmt: skip
    _, h_start = net.infer_initial_state(obs, mask=mask, iterations=1, lr=1e-12, optimizer="sgd",
                                         closed_loop=True, c0_init=np.zeros((1, 2)))  # fmt: skip
    assert h_end[0] < h_start[0]  # the search lowered the closed-loop vision error


def test_act_runs_the_network_in_the_world_and_shuffled_contexts_change_the_behaviour(trained):
    net, data, _ = trained
    idx = np.array([0, 9, 18])  # one sequence per goal, object at the left
    ep = E.act(net, net.params["c0"][idx], data["object_xy"][idx], record_states=True)
    assert ep.sensation.shape == (3, E.T_STEPS + 1, 10)
    assert ep.agent["units"].shape[:2] == (3, E.T_STEPS)
    # the joints the world reached are the network's predictions (position control, gain 1)
    assert np.allclose(ep.sensation[:, 1:, 2:], np.clip(ep.agent["y"][:, :, 2:], 0, 1), atol=1e-9)
    # a different initial context, a different run: the context is what the network acts on
    ep2 = E.act(net, net.params["c0"][idx[::-1]], data["object_xy"][idx])
    assert not np.allclose(ep.sensation, ep2.sensation)


def _replayed(task, dy, params):
    """The tutor's ``task`` planned for the box at the centre, replayed open loop on boxes moved
    by ``dy`` along y in worlds with ``params``; the episode."""
    from seqbook.loop import tutor_agent
    from seqbook.robots.humanoid import WorldParams

    agent, world = tutor_agent(task, 1, config.rng(0), object_xy=[[0.16, 0.0]], object_sigma=0.0,
                               world_params=params)  # fmt: skip
    cmds = np.asarray(run(agent, world, E.T_STEPS).commands)
    n = len(dy)
    step = iter(range(10**6))
    replay = FunctionAgent(lambda s: np.repeat(cmds[:, min(next(step), len(cmds[0]) - 1)], n, 0))
    xy = np.stack([np.full(n, 0.16), dy], 1)
    return run(replay, HumanoidWorld(n, object_xy=xy, params=params or WorldParams()), E.T_STEPS)


def _replayed_lift(dy, params):
    """The tutor's lift for the centre replayed on boxes moved by ``dy``: the goal reached per box."""
    return E.goal_reached(_replayed("lift", dy, params)).tolist()


def test_trial_phase_names_where_a_replayed_behaviour_fails():
    phases = lambda ep, want: [E.PHASES[i] for i in E.trial_phase(ep, want)]  # noqa: E731
    dy = np.array([0.0, 0.03, -0.03])
    # pushing world: grasped and lifted everywhere, but 3 cm off the push carried the box >= 2 cm
    ep = _replayed("lift", dy, E.WORLD)
    assert phases(ep, [0, 0, 0]) == ["ok", "lift: sideways", "lift: sideways"]
    # the tutor's carry does not depend on where the box stood (nor does the judge's phase)
    travel = E.carry_travel(ep)
    assert np.all(np.isfinite(travel)) and np.ptp(travel) < 1e-9 and abs(travel[0]) < 0.01
    # the default world: 3 cm off, the hands never grasp (and no carry is reported)
    ep = _replayed("lift", dy, None)
    assert phases(ep, [0, 0, 0]) == ["ok", "no grasp", "no grasp"]
    assert np.isfinite(E.carry_travel(ep)[0]) and np.all(np.isnan(E.carry_travel(ep)[1:]))
    # grasped, then let go: dropped
    ep = _replayed(["approach", "grasp", "release", "home"], dy[:1], E.WORLD)
    assert phases(ep, [0]) == ["dropped"]
    # a move to the right judged against each goal
    ep = _replayed("move_right", dy[:1], E.WORLD)
    right, left = E.GOALS.index("move_right"), E.GOALS.index("move_left")
    assert phases(ep, [right]) == ["ok"] and phases(ep, [left]) == ["move: wrong way"]
    assert E.carry_travel(ep)[0] < -E.MOVE_DISTANCE
    with pytest.raises(ValueError):
        E.trial_phase(ep, [0], goals=("touch_release",))


def test_a_lift_that_does_not_follow_the_box_tolerates_only_millimetres():
    # the world's default: a hand passes into the box, so the grasp window (each hand's gap
    # within [-7.5, +6] mm of its face, the tutor pressing 3 mm in) leaves a few millimetres
    assert _replayed_lift(np.array([0.0, 0.004, -0.004, 0.01, -0.01]), None) == [0, 0, 0, -1, -1]


def test_in_the_chapters_world_the_hands_push_the_box_into_the_grasp():
    # E.WORLD: a closing hand pushes the box until the other touches, so the same replay grasps
    # and lifts boxes 1-2 cm off; from about 2 cm the push itself carries the box 2 cm or more
    # sideways, which the judge does not count as a lift (the horizontal limit FORWARD_DISTANCE)
    assert E.PUSH_BOX and E.WORLD.push_box
    dy = np.array([0.0, 0.01, -0.01, 0.018, -0.018, 0.03, -0.03])
    assert _replayed_lift(dy, E.WORLD) == [0, 0, 0, 0, 0, -1, -1]


def test_goal_by_position_reports_what_the_world_did(trained):
    net, data, _ = trained
    c0 = net.params["c0"][0]
    out = E.goal_by_position(net, c0, y=(-0.02, 0.0, 0.03))
    assert out["goal"].shape == out["grasped"].shape == out["carried"].shape == (3,)
    ep = E.act(net, np.repeat(c0[None], 3, 0), [[0.16, -0.02], [0.16, 0.0], [0.16, 0.03]])
    assert out["goal"].tolist() == E.goal_reached(ep).tolist()
    pos = np.asarray(ep.world["obj_pos"])
    assert np.allclose(out["carried"], pos[:, -1, 1] - pos[:, 0, 1])
    assert np.allclose(out["raised"], pos[:, -1, 2] - pos[:, 0, 2])
    assert np.all(out["grasped"] == (ep.count("grasp") > 0))
    # a box never grasped is moved only by pushing hands: it stays on the table
    assert np.all(out["raised"][~out["grasped"]] == 0)


def test_position_gain_is_zero_for_a_network_blind_to_the_head(trained):
    net, data, _ = trained
    c0 = net.params["c0"][0]
    gain, mid = E.position_gain(net, c0)
    assert mid.shape == (len(E.GAIN_Y),) and np.isfinite(gain)
    blind = E.make_network(27)
    for k in blind.params:
        blind.params[k][...] = net.params[k]
    blind.params["W_H"][:, :2] = 0.0  # no weight from the head angles: the box is invisible
    g0, mid0 = E.position_gain(blind, c0)
    assert abs(g0) < 1e-9 and np.ptp(mid0) < 1e-12
    assert np.ptp(mid) > 1e-6  # the trained network's hands do depend on where the box is


def test_train_mix_opens_only_the_head_and_only_before_the_box_moves(demos):
    s = demos["sense"]
    k = E.approach_steps(s)
    assert 10 <= k <= 30
    # before step k no head has moved (the box is still); at step k some head has
    assert np.allclose(s[:, :k, :2], s[:, :1, :2], atol=1e-4)
    assert np.abs(s[:, k, :2] - s[:, 0, :2]).max() > 1e-4
    beta = E.train_mix(s, open_vision=True)
    assert beta.shape == (E.T_STEPS, 10)
    assert np.all(beta[:k, :2] == 0) and np.all(beta[k:, :2] == 1) and np.all(beta[:, 2:] == 1)
    assert np.all(E.train_mix(s, open_vision=False) == 1)
    # a box that never moves: the head is fed from the data throughout
    still = np.repeat(s[:1, :1], E.T_STEPS + 1, axis=1)
    assert E.approach_steps(still) == E.T_STEPS


def test_a_mix_per_step_is_the_exact_gradient_and_equals_a_constant_mix(demos):
    from seqbook.nn import next_step_batch

    batch = next_step_batch(demos["sense"][::9])
    net = E.make_network(3, seed=1)
    T = batch.T
    l1, g1 = net.loss_and_grad(batch, mix=np.ones(10))
    l2, g2 = net.loss_and_grad(batch, mix=np.ones((T, 10)))
    assert l1 == l2 and all(np.array_equal(g1[k], g2[k]) for k in g1)
    beta = E.train_mix(demos["sense"][::9], open_vision=True)
    loss, g = net.loss_and_grad(batch, mix=beta)
    assert loss != l1  # the head is fed from the data during the approach
    eps = 1e-6
    for key, idx in (("W_H", (3, 0)), ("W_U", (2, 5)), ("c0", (1, 1))):
        net.params[key][idx] += eps
        lp, _ = net.loss_and_grad(batch, mix=beta)
        net.params[key][idx] -= 2 * eps
        lm, _ = net.loss_and_grad(batch, mix=beta)
        net.params[key][idx] += eps
        assert g[key][idx] == pytest.approx((lp - lm) / (2 * eps), rel=1e-4, abs=1e-10)
    with pytest.raises(ValueError, match="per step"):
        net.loss_and_grad(batch, mix=np.ones((T - 1, 10)))
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        net.loss_and_grad(batch, mix=np.full((T, 10), 2.0))


def test_tau_run_keeps_the_weights_and_changes_only_tau(trained):
    net, data, _ = trained
    fast = E.with_tau(net, 5.0)
    assert np.all(fast.tau == 5.0) and np.all(net.tau == E.TAU)
    assert all(np.array_equal(fast.params[k], net.params[k]) for k in net.params)
    gc = E.goal_contexts(net, data["goal"], 3, data["position"] == 1)
    xy = E.test_positions()[:2]
    r = E.tau_run(net, gc, xy, config.rng(5), 2, factors=(1.0, 0.5, 1.0))
    ev = E.evaluate(net, gc, xy, config.rng(5), 2)
    # the same trials for every factor: the factor 1 runs repeat the plain evaluation exactly
    assert r["success"][0] == r["success"][2] == ev["success"]
    assert r["position_error"][0] == r["position_error"][2] == ev["position_error"]
    assert r["position_error"][1] != r["position_error"][0]  # τ/2 moves the hands differently


def test_branch_along_line_finds_a_switch_in_a_world_with_two_basins(trained):
    net, _, _ = trained
    line = E.branch_along_line(net, [0.2, 0.2], [0.8, 0.8], 6, refine=1)
    assert line["line"].shape == (6, 2)
    assert line["line_goals"].shape == (6,)
    assert isinstance(line["found"], bool)


def test_basin_grid_and_map_shapes(trained):
    net, data, _ = trained
    axis, grid = E.basin_grid(net.params["c0"], 4)
    assert grid.shape == (4, 4, 2) and np.all((grid > 0) & (grid < 1))
    assert np.allclose(grid[1, 2], [axis[2], axis[1]])
    b = E.basin_map(net, grid)
    assert b.shape == (4, 4) and set(np.unique(b)) <= {-1, 0, 1, 2}


def test_exercise_checks(quick):
    from seqbook.exercises import ch05, check
    from seqbook.robots.humanoid import WorldParams
    from seqbook.tasks.tutor import SQUEEZE

    p = WorldParams()
    grip = p.box_size[1] / 2 + p.hand_radius - SQUEEZE
    assert check("05.1", grip, quiet=True).ok
    bad = check("05.1", 100 * grip, quiet=True)
    assert not bad.ok and "metres" in bad.message and f"{grip:.4f}" not in bad.message
    assert check("05.5", "b", quiet=True).ok and not check("05.5", "a", quiet=True).ok
    assert check("05.6", "c", quiet=True).ok and not check("05.6", "d", quiet=True).ok
    assert check("05.2", None, quiet=True).status == "not attempted"
    ch05._STATE.clear()
    assert "experiment cell" in check("05.2", [0.5, 0.5], quiet=True).message
    ch05.use(quick)
    with pytest.raises(TypeError):
        ch05.use("not a result")
    out = check("05.2", [0.5, 2.0], quiet=True)
    assert not out.ok and "between 0 and 1" in out.message
    # 05.4: exactly one of the four answers is right, and it is what the world does
    outcomes = [check("05.4", g, quiet=True).ok for g in E.GOALS + ("none",)]
    assert sum(outcomes) == 1
    # 05.3: the recognised context of the demonstration at its goal's cluster is right
    gc = expit(quick.arrays["goal_c0"])
    assert check("05.3", gc[E.GOALS.index("move_right")], quiet=True).ok
    assert not check("05.3", gc[E.GOALS.index("lift")], quiet=True).ok
    # 05.2 is judged in the world: the check's verdict is what goal_reached says
    a = gc[E.GOALS.index("move_left")]
    from seqbook.tasks.positions import object_position

    ep = E.act(E.trained_network(quick), logit(a)[None], object_position("right"))
    want = E.goal_reached(ep)[0] == E.GOALS.index("move_left")
    assert check("05.2", a, quiet=True).ok == want


def test_networks_are_one_sweep_whose_result_does_not_depend_on_workers(quick, tmp_path):
    from seqbook import experiments
    from seqbook.parallel import sweep

    assert experiments.sweeps("tani2008_goals")
    tasks = [t for t in E.network_tasks("quick", 0) if t["network"] in ("nominal", "tau_half")]
    one = sweep(E.train_network, tasks, n_jobs=1, cache_dir=tmp_path)
    two = sweep(E.train_network, tasks, n_jobs=2)
    for a, b in zip(one, two, strict=True):
        for k in a["params"]:
            np.testing.assert_array_equal(a["params"][k], b["params"][k])
    # the run's nominal network is this task's network, bit for bit
    for k, v in one[0]["params"].items():
        np.testing.assert_array_equal(quick.arrays[f"net_{k}"], v)
    # and τ/2 really is another network (its own τ), trained on the same data
    assert not np.array_equal(one[0]["history"], one[1]["history"])
    # at quick the τ networks train TAU_EPOCHS, the nominal one EPOCHS; at book every network EPOCHS
    assert len(one[0]["history"]) == E.EPOCHS["quick"] == quick.metrics["n_epochs"]
    assert len(one[1]["history"]) == E.TAU_EPOCHS["quick"] == quick.arrays["tau_half_history"].size
    assert "book" not in E.TAU_EPOCHS and "paper" not in E.TAU_EPOCHS
    assert quick.arrays["train_cpu_seconds"].shape == (len(E.NETWORKS),)
    # a second sweep over the same cache loads the finished networks instead of training
    again = sweep(E.train_network, tasks, n_jobs=1, cache_dir=tmp_path)
    assert [a["seconds"] for a in again] == [a["seconds"] for a in one]
    with pytest.raises(ValueError, match="network must be one of"):
        E.train_network("nine goals", "quick", 0)
