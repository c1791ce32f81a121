"""Chapter 08's experiment (Tani 2014 §III-A): the RNNPB ball play, its judges and its switch."""

from __future__ import annotations

import numpy as np
import pytest

import seqbook.loop as L
import seqbook.nn as nn
from seqbook.experiments import check_declared
from seqbook.experiments import tani2014_rnnpb as E
from seqbook.robots import humanoid as hum


@pytest.fixture(scope="module")
def quick():
    return E.run("quick", seed=0, progress=False)


def test_run_returns_the_declared_metrics_and_claims(quick):
    check_declared(E, quick)
    m = quick.metrics
    assert len(m["generation_play_match"]) == 2
    assert 0.0 <= m["recognition_accuracy"] <= 1.0
    assert len(m["window_sweep"]) == 3
    assert quick.model.n_in == 11 and quick.model.n_pb == 2
    assert quick.arrays["switch_pb"].shape[-1] == 2
    assert quick.arrays["rec_path"].shape[1:] == (2, 2)


def test_quick_learns_enough_to_show_in_the_figures(quick):
    """``quick`` is what CI runs and a reader sees first: its network must have learned
    something (the 70 epochs of before left both PBs at 0.5 and every generated play flat)."""
    m, a = quick.metrics, quick.arrays
    assert m["train_rmse"] < 0.02  # untrained-like 70 epochs: 0.066
    assert np.linalg.norm(a["pb_learned"][0] - a["pb_learned"][1]) > 0.1  # 70 epochs: 0.06
    # the generated hands move in the world (several cm), and from xi_2 the robot lifts the ball
    assert np.ptp(a["gen_hands"][:, :, :, 1:], axis=1).max() > 0.03
    assert np.ptp(a["gen_obj_pos"][1, :, 2]) > 0.01


def test_the_network_has_the_papers_sizes():
    net, _ = E.train(E.play_data(1, 0), [(1, 0.01)], seed=0)
    assert (net.n_x, net.n_h, net.n_c, net.n_pb) == (11, 50, 70, 2)


@pytest.fixture(scope="module")
def tutor_counts():
    """The tutor's own plays run by the runner in the world, counted from its events."""
    out = {}
    for k, task in enumerate(E.PLAYS.values()):
        agent, world = L.tutor_agent(task, 1, np.random.default_rng(k), obj="ball")
        ep = L.run(agent, L.HumanoidEnv(world, sense="ball"), agent.policy.plan.T)
        out[k] = E.play_events(ep)
    return out


def test_the_judge_recognises_each_tutor_play_and_not_the_other(tutor_counts):
    demo = E.play_data(1, 0)["events"]
    per = {k: {e: v[k : k + 1] for e, v in demo.items()} for k in (0, 1)}
    assert tutor_counts[0]["rolls"][0] >= 10 and tutor_counts[0]["grasps"][0] == 0
    assert tutor_counts[1]["grasps"][0] == 6 and tutor_counts[1]["lands"][0] == 6
    for k in (0, 1):
        assert E.matches(tutor_counts[k], k, per[k])[0]
        # shuffled PBs: the play generated is judged against the other play -> mismatch
        assert not E.matches(tutor_counts[k], 1 - k, per[1 - k])[0]


def test_a_robot_that_does_nothing_matches_no_play():
    net = nn.RNNPB(11, 4, 4, 2, n_seq=2, rng=np.random.default_rng(0))
    net.params["W_U"][:] = 0.0  # a network that predicts a constant does not play
    ep = E.generate(net, net.pb, 30)
    demo = E.play_data(1, 0)["events"]
    counts = E.play_events(ep)
    for k in (0, 1):
        one = {e: v[k : k + 1] for e, v in counts.items()}
        assert not E.matches(one, k, {e: v[k : k + 1] for e, v in demo.items()})[0]


def _perturbed(kind, velocity=(0.0, 0.2)):
    w = hum.HumanoidWorld(2, obj="ball", object_xy=[[0.2, 0.1], [0.2, -0.01]])
    w.obj_vel[:, :2] = velocity
    env = L.HumanoidEnv(w, sense="ball")
    hook = E.toward_centre(0, nudge=0.03, kind=kind)
    hook.start(env, None)
    y0 = w.obj_pos[:, 1].copy()
    hook.before_step(0, env, None)
    return w, y0


@pytest.mark.parametrize("kind", ["shift_stop", "shift"])
def test_the_nudge_moves_the_ball_toward_the_centre_and_never_past_it(kind):
    w, y0 = _perturbed(kind)
    np.testing.assert_allclose(w.obj_pos[:, 1], [y0[0] - 0.03, 0.0], atol=1e-12)
    np.testing.assert_allclose(w.obj_pos[:, 0], [0.2, 0.2], atol=1e-12)
    # "shift" keeps the ball's velocity, "shift_stop" stops it (displace_ball's default)
    want = [[0.0, 0.2], [0.0, 0.2]] if kind == "shift" else np.zeros((2, 2))
    np.testing.assert_allclose(w.obj_vel[:, :2], want, atol=1e-12)


def test_the_adopted_perturbation_places_the_ball_at_rest_on_the_centre_line():
    assert E.PERTURBATION == "centre_rest"
    w, _ = _perturbed(E.PERTURBATION)
    np.testing.assert_allclose(w.obj_pos[:, :2], [[0.2, 0.0], [0.2, 0.0]], atol=1e-12)
    np.testing.assert_allclose(w.obj_vel, 0.0, atol=1e-12)
    with pytest.raises(ValueError, match="kind"):
        E.toward_centre(0, kind="push")


def _fake_episode(pb, grasp_at=None, rolls=0):
    T = pb.shape[0]
    g = np.zeros((1, T), bool)
    if grasp_at is not None:
        g[0, grasp_at] = True

    class Ep:
        agent = {"pb": pb[None]}
        events = {"grasp": g}

        def count(self, event):
            assert event == "cross"
            return np.array([rolls])

    return Ep()


def test_the_control_must_keep_rolling_not_merely_not_switch():
    learned = np.array([[0.2, 0.2], [0.8, 0.8]])
    still = np.full((21, 2), 0.2)
    ep = _fake_episode(still, rolls=8)
    assert E.kept_rolling(ep, E.switch_verdict(ep, learned, None))
    idle = _fake_episode(still, rolls=0)  # no switch, but no play either
    assert not E.kept_rolling(idle, E.switch_verdict(idle, learned, None))
    grasped = _fake_episode(still, grasp_at=3, rolls=8)
    assert not E.kept_rolling(grasped, E.switch_verdict(grasped, learned, None))


def test_the_switch_verdict_needs_the_pb_and_the_grasp():
    learned = np.array([[0.2, 0.2], [0.8, 0.8]])
    path = np.linspace(0.2, 0.8, 21)[:, None].repeat(2, 1)  # from play 1's PB to play 2's
    v = E.switch_verdict(_fake_episode(path, grasp_at=18), learned, perturb_at=5)
    assert v["switched"] and v["delay"] == 11 - 5  # index 11 is first nearer play 2
    # the PB moves but the world saw no grasp: no switch
    assert not E.switch_verdict(_fake_episode(path), learned, 5)["switched"]
    # a grasp but the PB frozen at play 1's value (or at neutral, equidistant): no switch
    frozen = np.full((21, 2), 0.2)
    assert not E.switch_verdict(_fake_episode(frozen, 18), learned, 5)["switched"]
    neutral = np.full((21, 2), 0.5)
    v = E.switch_verdict(_fake_episode(neutral, 18), learned, 5)
    assert not v["switched"] and v["delay"] is None
    # the PB already nearer play 2's at the nudge (it drifted there before): not switched by it
    v = E.switch_verdict(_fake_episode(path, grasp_at=18), learned, perturb_at=15)
    assert v["delay"] == 0 and not v["in_play_1"] and not v["switched"]


@pytest.fixture(scope="module")
def two_patterns():
    """A small RNNPB that learned two 11-D patterns (one PB each) in a few seconds."""
    t = np.arange(40)
    a = 0.5 + 0.3 * np.sin(2 * np.pi * t / 10)[:, None] * np.linspace(0.2, 1.0, 11)
    b = 0.5 + 0.3 * np.cos(2 * np.pi * t / 7)[:, None] * np.linspace(1.0, 0.2, 11)
    x = np.stack([a, b])
    net = nn.RNNPB(11, 16, 8, 2, n_seq=2, rng=np.random.default_rng(0))
    nn.fit(net, nn.Batch(x[:, :-1], x[:, 1:]), nn.Adam(0.01), 600)
    return net, x


def test_recognition_from_vision_finds_the_right_pattern(two_patterns):
    net, x = two_patterns
    assert np.linalg.norm(net.pb[0] - net.pb[1]) > 0.2
    _, path, guess = E.recognise(net, x, np.ones(x.shape[:2]), 150, lr=0.05)
    assert guess.tolist() == [0, 1] and path.shape == (151, 2, 2)
    # the learned PBs shuffled (rows swapped): every pattern is recognised as the other
    import copy

    swapped = copy.deepcopy(net)
    swapped.params["rho"] = net.params["rho"][::-1].copy()
    _, _, g_sw = E.recognise(swapped, x, np.ones(x.shape[:2]), 150, lr=0.05)
    assert g_sw.tolist() != [0, 1]


def test_recognition_keeps_the_start_of_lowest_vision_error(two_patterns):
    net, x = two_patterns
    m = np.ones(x.shape[:2])
    starts = E.recognition_starts(net)
    assert E.REC_STARTS == ("neutral", "learned")
    assert np.allclose(starts, np.r_[[[0.5, 0.5]], net.pb])
    with pytest.raises(ValueError, match="neutral"):
        E.recognition_starts(net, ("centre",))
    # a search that cannot move (one step of 1e-6: the flattest start there is): from the
    # neutral start alone both patterns stay at 0.5 and get the same guess; from several
    # starts the lowest vision error picks each pattern's own learned PB
    _, _, g1 = E.recognise(net, x, m, 1, lr=1e-6, starts=("neutral",))
    assert g1[0] == g1[1]
    pb, path, g, errs, kept = E.recognise(net, x, m, 1, lr=1e-6, return_errors=True)
    assert g.tolist() == [0, 1] and kept.tolist() == [1, 2]
    assert np.array_equal(kept, errs.argmin(axis=0)) and errs.shape == (3, 2)
    assert np.allclose(errs[kept, [0, 1]], E.vision_errors(net, x, m, pb))
    assert np.allclose(path[0], starts[kept], atol=1e-4) and np.allclose(path[-1], pb)
    # a real search: the kept result is no worse than the neutral start's alone
    pb0, _, _ = E.recognise(net, x, m, 150, lr=0.05, starts=("neutral",))
    pbm, _, _, errs, kept = E.recognise(net, x, m, 150, lr=0.05, return_errors=True)
    assert (E.vision_errors(net, x, m, pbm) <= E.vision_errors(net, x, m, pb0) + 1e-15).all()


def test_online_regressor_predicts_as_the_network_runs_once_the_window_is_full():
    # a PB that cannot move (one pass of 1e-12): the regressor's prediction must be the
    # network's own run with that PB, step for step, also after the window has filled and
    # starts to slide (until session 11 it restarted the window from the context of the
    # observation one step older, and drifted by up to 0.05 per unit)
    # (the discrete RNNPB of this chapter; a leaky one, integrate=True, also carries its io
    # units' potentials, which the regressor does not record)
    rng = np.random.default_rng(3)
    net = nn.RNNPB(4, 12, 6, 2, n_seq=1, rng=rng, weight_scale=3.0)  # a context that matters
    x = rng.uniform(0.2, 0.8, size=(2, 25, 4))
    for window in (3, 8):
        reg = nn.OnlinePBRegressor(net, window=window, passes=1, lr=1e-12, optimizer="sgd",
                                   pb_init=np.array([0.3, 0.7]))  # fmt: skip
        st = net.initial_state(0, 2, pb=np.tile([0.3, 0.7], (2, 1)))
        for t in range(x.shape[1]):
            _, y_reg = reg.step(x[:, t])
            y_run, st = net.step(x[:, t], st)
            assert np.allclose(y_reg, y_run, atol=1e-9), (window, t)


def test_online_regression_moves_the_pb_only_when_it_may(two_patterns):
    net, x = two_patterns

    # stream pattern 2 while starting from pattern 1's PB
    def final_pb(mask):
        reg = nn.OnlinePBRegressor(net, window=10, passes=10, lr=0.05, mask=mask,
                                   optimizer="adam", pb_init=net.pb[0])  # fmt: skip
        return reg.run(x[1:2])[0, -1]

    # frozen: nothing observed counts (mask 0), so no prediction error can move the PB
    moved, frozen = final_pb(E.VISION), final_pb(np.zeros(11))
    np.testing.assert_allclose(frozen, net.pb[0], atol=1e-9)
    d = lambda p, k: np.linalg.norm(p - net.pb[k])  # noqa: E731
    assert d(moved, 1) < d(moved, 0)  # moved toward the observed pattern's PB
    assert d(frozen, 1) > d(frozen, 0)


def test_pb_separation_is_zero_for_equal_pbs_and_large_for_far_ones():
    rec = np.array([[0.21, 0.2], [0.79, 0.8]])
    assert E.pb_separation(np.array([[0.5, 0.5], [0.5, 0.5]]), rec, np.array([0, 1])) < 1
    assert E.pb_separation(np.array([[0.2, 0.2], [0.8, 0.8]]), rec, np.array([0, 1])) > 10


def _metrics(**over):
    m = dict(train_rmse=0.0001, pb_separation=5.0, generation_play_match=[True, True],
             recognition_accuracy=1.0, switch_happened=True, switch_delay_steps=12,
             no_switch_without_perturbation=True, window_sweep=[20, 12, 8])  # fmt: skip
    m.update(over)
    return m


@pytest.mark.parametrize(
    "over, fails",
    [
        ({"train_rmse": 0.01}, "train_rmse_small"),
        ({"pb_separation": 1.0}, "pb_separated"),
        ({"generation_play_match": [True, False]}, "generation_reproduces_plays"),
        ({"recognition_accuracy": 0.5}, "recognition_from_vision"),
        ({"switch_happened": False, "switch_delay_steps": None}, "perturbation_switches"),
        ({"no_switch_without_perturbation": False}, "no_switch_unperturbed"),
    ],
)
def test_each_claim_fails_when_its_ingredient_fails(over, fails):
    from seqbook.experiments import Result

    good = Result(metrics=_metrics())
    E._add_claims(good)
    assert good.all_hold
    bad = Result(metrics=_metrics(**over))
    E._add_claims(bad)
    assert [c["id"] for c in bad.claims if not c["holds"]] == [fails]
    assert all(c["source"] and c["criterion"] for c in bad.claims)


def _answers_08():
    from seqbook.exercises import ch08 as X

    s = 1.0 / (1.0 + np.exp(-X.RHO_08_2))
    pb = X.pb_path_08_4()
    d = np.linalg.norm(pb[:, None] - X.PB_LEARNED_08_4[None], axis=-1)
    k = int(np.flatnonzero(d[X.NUDGE_AT_08_4 :, 1] < d[X.NUDGE_AT_08_4 :, 0])[0])
    L_, R, p = X.PB_LEARNED_08_5, X.PB_RECOGNISED_08_5, X.PLAY_08_5
    sep = np.linalg.norm(L_[0] - L_[1]) / np.mean(np.linalg.norm(R - L_[p], axis=1))
    right = {
        "08.1": 8335,
        "08.2": -X.LR_08_2 * X.GRAD_PB_08_2 * s * (1 - s),
        "08.3": 50 * sum(min(t, 30) for t in range(160)),
        "08.4": k,
        "08.5": sep,
        "08.6": X.V_HAND_08_6
        * np.sqrt(X.R_SUM_08_6**2 - X.DX_08_6**2)
        * X.DX_08_6
        / X.R_SUM_08_6**2,
    }
    wrong = {
        "08.1": 8331,
        "08.2": -X.LR_08_2 * X.GRAD_PB_08_2,
        "08.3": 50 * 30 * 160,
        "08.4": k + X.NUDGE_AT_08_4,
        "08.5": np.linalg.norm(L_[0] - L_[1]),
        "08.6": X.V_HAND_08_6 * X.DX_08_6 / X.R_SUM_08_6,
    }
    return right, wrong


def test_exercises_08_right_answers_pass_and_slips_are_named():
    from seqbook.exercises import check

    right, wrong = _answers_08()
    for ex, ans in right.items():
        assert check(ex, ans).ok, ex
        res = check(ex, wrong[ex])
        assert not res.ok
        assert f"{right[ex]:g}" not in res.message and str(right[ex]) not in res.message


# ------------------------------------------------------------------ the world's ball contact
def _push_off_centre(palm, dx=0.006):
    """A right hand stroked along +y into a ball whose centre is ``dx`` m ahead of its own."""
    w = hum.HumanoidWorld(1, obj="ball", object_xy=[0.2, 0.0], params=hum.WorldParams(palm=palm))
    hand = w.obj_pos[0] - [dx, w.p.ball_radius + w.p.hand_radius + 0.001, 0.0]
    vel = np.zeros((1, 2, 3))
    vel[0, 1, 1] = 0.3  # the right hand moves at 0.3 m/s toward +y
    hands = np.stack([hand + [0.0, 0.3, 0.0], hand + [0.0, 0.004, 0.0]])[None]
    pos, v = w.obj_pos.copy(), w.obj_vel.copy()
    w._ball_contacts(pos, v, hands=hands, hand_vel=vel, rolling=np.array([True]))
    return v[0, :2]


def test_a_palm_pushes_the_ball_straight_a_sphere_hand_deflects_it():
    v_palm, v_sphere = _push_off_centre(E.PALM), _push_off_centre(0.0)
    assert v_palm[1] == pytest.approx(0.3) and abs(v_palm[0]) < 1e-12
    assert v_sphere[1] > 0.2 and abs(v_sphere[0]) > 0.02  # a sideways share of the push
    # exercise 08.6's formula is the world's: v_x = v n_y n_x along the line of the centres
    r = hum.WorldParams().ball_radius + hum.WorldParams().hand_radius
    dy = r - 0.003
    n = np.array([0.006, dy]) / np.hypot(0.006, dy)
    assert v_sphere[0] == pytest.approx(0.3 * n[1] * n[0], rel=1e-9)


def test_a_negative_palm_is_refused():
    with pytest.raises(ValueError, match="palm"):
        hum.HumanoidWorld(1, obj="ball", params=hum.WorldParams(palm=-0.01))


def test_the_tutors_own_commands_roll_only_with_palms_when_the_ball_is_moved():
    shifts = [[0.0, 0.0], [0.004, 0.0], [0.0, 0.004]]
    palm, tutor_palm = E.replay_rolls(shifts, palm=E.PALM)
    # on the rougher table (friction 0.03) the tutor rolls with sphere hands too, ...
    sphere, tutor_sphere = E.replay_rolls(shifts, palm=0.0, mu_roll=0.03)
    assert tutor_palm >= 10 and tutor_sphere >= 10  # the tutor itself rolls in both worlds
    assert palm.tolist() == [tutor_palm] * 3  # the same commands, the ball 4 mm off: all rolls
    assert sphere[0] == tutor_sphere and sphere[1:].max() <= tutor_sphere // 2
    # ... on the chapter's table (MU_ROLL) the longer rolls defeat the sphere-handed tutor itself
    _, tutor_sphere_low = E.replay_rolls(shifts[:1], palm=0.0)
    assert tutor_sphere_low <= tutor_palm // 2
    with pytest.raises(ValueError, match="shifts"):
        E.replay_rolls([[0.0, 0.0, 0.0]], palm=0.0)


# ------------------------------------------------------------------ the diagnosis of generation
@pytest.fixture(scope="module")
def demo_data():
    return E.play_data(1, 0)


def test_a_closed_loop_stage_trains_with_the_arms_fed_back_and_a_clipped_gradient(demo_data):
    data = demo_data
    net, hist = E.train(data, [(2, 0.01), (2, 1e-4, 1.0, 0.5)], seed=0)
    assert hist.shape == (4,)
    with pytest.raises(ValueError, match="stage"):
        E.train(data, [(2, 0.01, 0.5, 1.0, 0.0)], seed=0)


def test_the_closed_loop_arm_error_is_the_open_loop_one_when_the_arms_do_not_feed_back(demo_data):
    data = demo_data
    net = nn.RNNPB(11, 6, 4, 2, n_seq=2, rng=np.random.default_rng(0))
    loop_ = E.closed_loop_arm_rmse(net, data)
    assert len(loop_) == 2 and all(v > 0 for v in loop_)
    # cut the arm inputs: the own arm prediction fed back then changes nothing
    net.params["W_H"][:, 3:11] = 0.0
    per_play = []
    for k in (0, 1):
        sub = {e: data[e][k : k + 1] for e in ("x", "mask", "play")}
        per_play.append(E.open_loop_rmse(net, sub))
    np.testing.assert_allclose(E.closed_loop_arm_rmse(net, data), per_play, rtol=1e-12)


def test_stroke_weights_grow_with_the_demonstrations_joint_change_on_the_arm_dims_only(demo_data):
    data = demo_data
    w = E.stroke_weights(data, 4.0)
    assert w.shape == data["x"][:, 1:].shape
    np.testing.assert_array_equal(w[..., :3], 1.0)  # the ball dims are never weighted
    dq = np.linalg.norm(np.diff(data["x"][..., 3:], axis=1), axis=-1) * data["mask"][:, 1:]
    b, t = np.unravel_index(np.argmax(dq), dq.shape)
    np.testing.assert_allclose(w[b, t, 3:], 5.0)  # the largest joint change: 1 + gain
    still = dq == 0  # a still arm (and the padding) counts 1
    assert still.any() and np.all(w[still][:, 3:] == 1.0)
    np.testing.assert_array_equal(E.stroke_weights(data, 0.0), 1.0)
    with pytest.raises(ValueError, match="gain"):
        E.stroke_weights(data, -1.0)


def test_the_finishing_stage_trains_in_place_and_nothing_without_epochs(demo_data):
    data = demo_data
    net = nn.RNNPB(11, 6, 4, 2, n_seq=2, rng=np.random.default_rng(0))
    before = {k: v.copy() for k, v in net.params.items()}
    assert E.finish(net, data, None).shape == (0,)
    assert E.finish(net, data, dict(epochs=0)).shape == (0,)
    assert all(np.array_equal(before[k], net.params[k]) for k in before)
    for st in (dict(epochs=3, weights="stroke", gain=4.0), dict(epochs=3, beta=0.0, weights="arms",
                                                                gain=4.0), dict(epochs=3)):  # fmt: skip
        hist = E.finish(net, data, st)
        assert hist.shape == (3,) and np.all(np.isfinite(hist))
    assert any(not np.array_equal(before[k], net.params[k]) for k in before)
    # the weighted loss of the stroke stage is the batch's weighted MSE: a uniform gain 0 is the plain one
    b = E.batch_of(data)
    bw = nn.Batch(b.inputs, b.targets, b.mask, index=b.index, weights=E.stroke_weights(data, 0.0))
    np.testing.assert_allclose(net.loss_and_grad(bw)[0], net.loss_and_grad(b)[0], rtol=1e-12)
    # only play 1's PB: the weights and play 2's PB stay bit for bit
    before = {k: v.copy() for k, v in net.params.items()}
    E.finish(net, data, dict(epochs=3, lr=1e-2, pb_rows=[0], play_weight=[1.0, 2.0]))
    assert not np.array_equal(before["rho"][0], net.params["rho"][0])
    np.testing.assert_array_equal(before["rho"][1], net.params["rho"][1])
    assert all(np.array_equal(before[k], net.params[k]) for k in before if k != "rho")
    with pytest.raises(ValueError, match="play_weight"):
        E.finish(net, data, dict(epochs=1, play_weight=[1.0]))
    with pytest.raises(ValueError, match="weights"):
        E.finish(net, data, dict(epochs=1, weights="ball"))
    with pytest.raises(ValueError, match="unknown"):
        E.finish(net, data, dict(epochs=1, rate=1e-3))


def test_jittered_generation_starts_with_runs_generation_and_jitters_the_others(demo_data):
    data = demo_data
    net = nn.RNNPB(11, 4, 4, 2, n_seq=2, rng=np.random.default_rng(0))
    r = E.jittered_generation(net, data, 3)
    assert r["xy"].shape == (4, 2) and r["matched"].shape == (2, 4)
    np.testing.assert_array_equal(r["xy"][0], hum.DEFAULT_OBJECT_XY)
    off = np.abs(r["xy"][1:] - r["xy"][0])
    assert np.all(off <= 0.0125 + 1e-12) and np.all(off.max(axis=1) > 0)
    # the default start is run()'s generation, event for event
    gen_len = [int(np.rint(data["lengths"][data["play"] == k].mean())) for k in (0, 1)]
    c = E.play_events(E.generate(net, net.pb, data["x"].shape[1]), gen_len)
    for k in (0, 1):
        for e in ("rolls", "grasps", "lands"):
            assert r["counts"][k][e][0] == c[e][k]
    # a random network plays neither play
    assert not r["matched"].any()


def test_primed_rolls_hands_over_from_the_tutor_and_its_control_holds_still(demo_data):
    net = nn.RNNPB(11, 4, 4, 2, n_seq=2, rng=np.random.default_rng(0))
    T = int(demo_data["lengths"][0])
    r = E.primed_rolls(net, [0, T], T)
    # primed for the whole demonstration: network and control both replay the tutor's rolls
    assert r["net"][1] == r["hold"][1] == r["tutor"] >= 10
    # never primed: the holding control stands still and rolls nothing
    assert r["hold"][0] == 0
    assert r["hands"].shape == (2, T, 2) and r["ball"].shape == (2, T)
    with pytest.raises(ValueError, match="n_primed"):
        E.primed_rolls(net, [-1], 10)


def test_play_data_takes_the_chains_of_two_plays():
    with pytest.raises(ValueError, match="plays"):
        E.play_data(1, 0, plays={"roll": E.ROLL})
    # the carrying stroke of the docstring is the primitives' roll with its parameters
    assert E.ROLL_CARRY[1] == ("roll_left", E.CARRY_STROKE)
    assert E.ROLL_CARRY[2] == ("roll_right", E.CARRY_STROKE)
    assert len(E.ROLL_CARRY) == len(E.ROLL)


def test_seen_ball_generation_feeds_robot_1_the_demonstrations_ball_and_robot_0_the_worlds():
    from seqbook import config
    from seqbook.tasks import tutor

    net = nn.RNNPB(11, 4, 4, 2, n_seq=2, rng=np.random.default_rng(0))
    seen = []

    class Recording:
        pb = net.pb

        def initial_state(self, *a, **k):
            return net.initial_state(*a, **k)

        def step(self, x, st):
            seen.append(x.copy())
            return net.step(x, st)

    r = E.seen_ball_generation(Recording(), seed=0, n_steps=60)
    T1, T2 = r["lengths"]
    assert (T1, T2) == (60, 60)
    assert len(seen) == T1 + T2 and set(r) == {"rolls", "grasps", "lands", "lengths"}
    x = np.array(seen[:T1])  # play 1's steps, (T, 2 robots, 11)
    d = tutor.demonstrations(E.ROLL, 1, config.rng(0), obj="ball", world_params=E.WORLD)
    np.testing.assert_array_equal(x[:, 1, :3], E.perception(d)[0, :T1, :3])
    # both robots sense their own arms; robot 0 the world's ball, which starts where the tutor's
    # did and then, with a network that cannot play, stays put while the demonstration's rolls
    np.testing.assert_allclose(x[0, 0], x[0, 1], atol=1e-12)
    assert np.ptp(x[:, 0, 1]) < 0.01 < np.ptp(x[:, 1, 1])
    # a network blind to the ball's inputs plays the same in both conditions
    net.params["W_H"][:, :3] = 0.0
    r = E.seen_ball_generation(net, seed=0, n_steps=60)
    assert r["rolls"][0] == r["rolls"][1] and r["grasps"][0] == r["grasps"][1]
    with pytest.raises(ValueError, match="plays"):
        E.seen_ball_generation(net, plays={"roll": E.ROLL})


def test_recovery_chain_pushes_from_the_centres_side_and_drops_a_held_ball_first():
    right = E.recovery_chain(0, -0.01, False)
    left = E.recovery_chain(0, 0.03, False)
    assert right[0] == ("ball_ready", {"pusher": "right"}) and right[1] == "roll_left"
    assert left[0] == ("ball_ready", {"pusher": "left"}) and left[1] == "roll_right"
    assert len(right) == len(left) == 13
    assert E.recovery_chain(1, 0.0, False) == E.LIFT
    assert E.recovery_chain(1, 0.0, True) == ["drop_ball"] + E.LIFT


def test_corrections_are_the_robots_steps_then_the_tutors_from_where_it_left_the_world():
    net = nn.RNNPB(11, 4, 4, 2, n_seq=2, rng=np.random.default_rng(0))
    net.params["W_U"][:] = 0.0  # a network that predicts a constant: it never plays
    c = E.corrections(net, 90, [0, 25], seed=3)
    assert c["x"].shape == (4, 90, 11) and c["play"].tolist() == [0, 0, 1, 1]
    assert c["handover"].tolist() == [0, 25, 0, 25]
    # the loss counts only the tutor's steps: targets from the step after the hand-over
    for b, h in enumerate(c["handover"]):
        np.testing.assert_array_equal(c["mask"][b], np.arange(90) > h)
    # the robot's own steps: its arms sit still at its constant prediction; then the tutor acts
    y_const = net.step(c["x"][1, :1], net.initial_state(0, 1, pb=net.pb[:1]))[0][0, 3:]
    arms = c["x"][1, 2:25, 3:]
    assert np.ptp(arms, axis=0).max() < 1e-9
    np.testing.assert_allclose(arms[0], np.clip(y_const, 0, 1), atol=1e-9)
    assert np.ptp(c["x"][1, 26:, 3:], axis=0).max() > 0.05
    # from wherever the robot left the world, the tutor plays the play: it rolls and grasps
    assert (c["events"]["cross"][:2] >= 3).all() and (c["events"]["grasp"][:2] == 0).all()
    assert (c["events"]["grasp"][2:] >= 1).all() and (c["events"]["cross"][2:] == 0).all()
    assert E.corrections(net, 30, [5], plays=(1,))["play"].tolist() == [1]
    with pytest.raises(ValueError, match="handovers"):
        E.corrections(net, 50, [60])


def test_dagger_aggregates_the_rounds_and_trains_on_them(demo_data):
    short = {k: demo_data[k][:, :50] for k in ("x", "mask")} | {"play": demo_data["play"]}
    net, _ = E.train(short, [(2, 0.01)], seed=0)
    before = {k: v.copy() for k, v in net.params.items()}
    hist, agg = E.dagger(net, short, 2, 3, 1e-3, handovers=(10,), seed=0)
    assert hist.shape == (6,)
    # the demonstrations, then two corrections (one per play) from each round
    assert agg["x"].shape[0] == 2 + 2 * 2 and agg["play"].tolist() == [0, 1, 0, 1, 0, 1]
    assert agg["round"].tolist() == [0, 0, 1, 1] and agg["tutor_events"].shape == (4, 3)
    assert any(not np.array_equal(before[k], net.params[k]) for k in before)
    assert agg["x"].shape[1] == 50 and agg["mask"][2:, :11].sum() == 0
    with pytest.raises(ValueError, match="rounds"):
        E.dagger(net, short, -1, 3, 1e-3)


def test_watched_regression_stays_with_the_play_it_watches_and_leaves_it_for_the_other(
    two_patterns,
):
    net, x = two_patterns
    same = E.watched_regression(net, x[:1], window=10, passes=10, lr=0.05)
    other = E.watched_regression(net, x[1:], window=10, passes=10, lr=0.05)
    assert same.shape == other.shape == (1, x.shape[1], 2)
    d = lambda p, k: np.linalg.norm(p - net.pb[k], axis=-1)  # noqa: E731
    near_1 = lambda p: np.mean(d(p[0], 0) < d(p[0], 1))  # noqa: E731
    # watching pattern 1 from its PB the PB stays (mostly) nearer it; watching pattern 2 it
    # leaves it and ends nearer pattern 2's PB (from vision only, 3 of 11 dims, it wobbles)
    assert near_1(same) > 0.75 and near_1(other) < 0.35
    assert d(other[0, -1], 1) < d(other[0, -1], 0)
    with pytest.raises(ValueError, match="shape"):
        E.watched_regression(net, x[0])


def test_the_controller_reaches_each_target_within_the_step():
    """The joints sensed at t + 1 are the tutor's targets at t (gain 1): the network's targets
    are its predicted joints, with no lag of the controller to learn or to undo."""
    from seqbook import config
    from seqbook.tasks import tutor

    d = tutor.demonstrations(E.ROLL, 1, config.rng(0), obj="ball", world_params=E.WORLD)
    T = int(d.mask[0].sum())
    q = L.arm_targets(d.sense[0, :T, 2:], clip=False)
    assert np.abs(q[1:] - d.targets[0, : T - 1]).max() < 1e-9
    assert np.abs(q[:-1] - d.targets[0, : T - 1]).max() > 0.1  # not trivially equal


def test_stretch_keeps_the_path_and_slows_the_hand():
    tg = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0]])
    s = E.stretch(tg, 2.0)
    assert s.shape == (6, 2)
    assert np.allclose(s[0], tg[0]) and np.allclose(s[-1], tg[-1])
    assert np.abs(np.diff(s, axis=0)).max() < np.abs(np.diff(tg, axis=0)).max()
    assert np.allclose(E.stretch(tg, 1.0), tg)
    with pytest.raises(ValueError, match="slower"):
        E.stretch(tg, 0.5)


def test_a_slowed_stroke_rolls_the_ball_only_on_a_low_friction_table():
    """The measured physics behind play 1: the tutor's own flick, played 3 times slower (about
    the network's hand speed), rolls the ball with ``MU_ROLL`` but not with friction 0.03."""
    low, tut_low = E.slowed_rolls([1.0, 3.0], mu_roll=E.MU_ROLL)
    high, tut_high = E.slowed_rolls([1.0, 3.0], mu_roll=0.03)
    assert tut_low >= 10 and tut_high >= 10
    assert low[0] == tut_low and high[0] == tut_high
    assert low[1] >= tut_low - 1
    assert high[1] <= 2


def test_window_loss_is_the_loss_the_next_regression_step_descends(monkeypatch):
    # OnlinePBRegressor.window_loss (used by the perturbation diagnosis): at the current PB it
    # equals the loss of the first pass of the next step(), while the window fills and once it
    # is full (the window slides: the context of its new first observation)
    net = nn.RNNPB(3, 6, 4, 2, n_seq=1, rng=np.random.default_rng(0))
    x = np.random.default_rng(1).uniform(0.2, 0.8, size=(2, 9, 3))
    mask = np.r_[1.0, 1.0, 0.0]
    reg = nn.OnlinePBRegressor(net, window=4, passes=2, lr=0.1, mask=mask, optimizer="adam")
    assert np.isnan(reg.window_loss(x[:, 0]))
    seen = []
    core = net._loss_core

    def spy(*a, **k):
        out = core(*a, **k)
        seen.append(float(out[0]))
        return out

    for t in range(x.shape[1]):
        predicted = reg.window_loss(x[:, t]) if t else None
        other = reg.window_loss(x[:, t], pb=[0.9, 0.1]) if t else None
        seen.clear()
        monkeypatch.setattr(net, "_loss_core", spy)
        reg.step(x[:, t])
        monkeypatch.setattr(net, "_loss_core", core)
        if t:
            assert predicted == pytest.approx(seen[0], rel=1e-12, abs=0)
            assert other != pytest.approx(predicted, rel=1e-6)
    assert len(reg.obs) == reg.obs.maxlen  # the last steps had a full window
    with pytest.raises(ValueError, match="pb"):
        reg.window_loss(x[:, 0], pb=[1.0, 0.5])


def test_perturbation_errors_hold_the_pb_and_perturb_the_world_at_the_stated_step(monkeypatch):
    # the ball 4 cm off the centre line (an untrained network does not move it)
    def off_centre(B, world=E.WORLD):
        w = hum.HumanoidWorld(B, obj="ball", object_xy=[[0.16, 0.04]] * B, params=world)
        return L.HumanoidEnv(w, sense="ball")

    monkeypatch.setattr(E, "ball_world", off_centre)
    net = nn.RNNPB(E.N_X, 8, 6, E.N_PB, n_seq=2, rng=np.random.default_rng(0))
    net.params["rho"][:] = [[-1.0, 1.0], [1.0, -1.0]]
    r = E.perturbation_errors(net, "centre_rest", 6, 12, window=4)
    r0 = E.perturbation_errors(net, "centre_rest", None, 12, window=4)
    assert r["errors"].shape == (12, 2) and np.isnan(r["errors"][0]).all()
    assert np.isfinite(r["errors"][1:]).all() and (r["errors"][1:] > 0).all()
    # the same run up to the perturbation; then the ball was placed on the centre line
    np.testing.assert_array_equal(r["ball"][:6], r0["ball"][:6])
    np.testing.assert_array_equal(r["errors"][:6], r0["errors"][:6])
    assert abs(r["ball"][6, 1]) < 1e-9 and r0["ball"][6, 1] > 0.03
    # the observation of step 6 is sensed after the perturbation: its window already differs
    assert (r["errors"][6:] != r0["errors"][6:]).all()
    with pytest.raises(ValueError, match="kind"):
        E.perturbation_errors(net, "kick", 6, 12)


def test_play2_explains_counts_the_steps_where_play_2_has_the_lower_error():
    e = np.ones((20, 2))
    e[:, 1] = 2.0
    e[[12, 13, 17], 1] = 0.5  # play 2 lower at three steps
    assert E.play2_explains(e, 2, lo=10, hi=20) == pytest.approx(3 / 8)  # steps 12..19
    assert E.play2_explains(e, 0, lo=10, hi=20) == pytest.approx(3 / 10)
    with pytest.raises(ValueError, match="no steps"):
        E.play2_explains(e, 30)


def test_dead_band_level_is_a_percentile_of_the_runs_in_which_the_robot_rolled():
    err = np.full((3, 5), np.nan)
    err[:, 1:] = [[1.0, 2.0, 3.0, 4.0], [5.0, 6.0, 7.0, 8.0], [100.0, 100.0, 100.0, 100.0]]
    own = {"errors": err, "kept": np.array([True, True, False])}  # run 2 did not roll
    assert E.dead_band_level(own, 100) == 8.0
    assert E.dead_band_level(own, 50) == pytest.approx(4.5)
    assert E.dead_band_level({"errors": err, "kept": np.zeros(3, bool)}) is None


def test_own_play_errors_hold_the_pb_and_record_the_window_error_under_xi1():
    net = nn.RNNPB(E.N_X, 8, 6, E.N_PB, n_seq=2, rng=np.random.default_rng(0))
    own = E.own_play_errors(net, 2, 6, window=3)
    assert own["errors"].shape == (2, 6) and np.isnan(own["errors"][:, 0]).all()
    assert (own["errors"][:, 1:] > 0).all()
    # different ball starts: different worlds, so different errors
    assert not np.array_equal(own["errors"][0, 1:], own["errors"][1, 1:])
    # an untrained network does not roll: no run is kept
    assert not own["kept"].any() and own["rolls"].shape == (2,)


def test_a_dead_band_above_every_error_keeps_the_pb_at_xi1_and_none_moves_it(quick):
    net = quick.model
    ep, v = E.switching_run(net, 12, passes=3, lr=0.05, perturb_at=None, dead_band=1e9)
    np.testing.assert_allclose(ep.agent["pb"][0], np.broadcast_to(net.pb[0], (12, 2)), atol=1e-12)
    ep0, _ = E.switching_run(net, 12, passes=3, lr=0.05, perturb_at=None)
    assert np.abs(ep0.agent["pb"][0] - net.pb[0]).max() > 1e-3
    db = quick.metrics["dead_band_switch"]
    assert set(db) == {"level", "switched", "delay", "kept_rolling"}
    assert quick.arrays["own_play_errors"].shape == (E.N_OWN_PLAY, 120)
