"""Chapter 09's experiment (Tani 2014 §III-B): bound linguistic and behavioural RNNPBs, the
sentences acted out in the pymunk scene, the PB grid and the claims."""

from __future__ import annotations

import numpy as np
import pytest

import seqbook.loop as L
import seqbook.nn as nn
from seqbook.experiments import check_declared
from seqbook.experiments import tani2014_language as E
from seqbook.robots.mobile_objects import ObjectsWorld
from seqbook.tasks import language as lang


@pytest.fixture(scope="module")
def quick():
    return E.run("quick", seed=0, progress=False)


def test_run_returns_the_declared_metrics_and_claims(quick):
    check_declared(E, quick)
    m = quick.metrics
    for k in ("success_bound", "success_unbound"):
        assert isinstance(m[k], int)
    assert 0 <= m["success_bound"] <= 14 and 0 <= m["success_unbound"] <= 4
    for k in ("pb_verb_probe_accuracy", "pb_noun_probe_accuracy"):
        assert 0.0 <= m[k] <= 1.0
    assert m["heldout_sets"] is None and m["success_unbound_when_8_removed"] is None
    a = quick.arrays
    assert a["pb_recognised"].shape == (18, 6) and a["pcs"].shape == (18, 2)
    assert a["unbound"].sum() == 4 and a["success"].shape == (18,)
    assert a["poses"].shape[:2] == (18, E._settings("quick")["n_steps"] + 1)
    assert quick.bound == lang.bound_sentences(lang.HELDOUT_SETS[0])
    assert np.isfinite(a["history"]).all() and a["history"].shape[1] == 2
    # quick: one round of corrected rollouts (one per sentence) after the first stage
    assert a["corrected_success"].shape == (1, 18) and a["corrected_takeover"].shape == (1, 18)


def test_the_modules_have_the_papers_sizes():
    ling, beh = E.modules(14)
    assert (ling.n_x, ling.n_h, ling.n_c, ling.n_pb, ling.n_seq) == (10, 50, 4, 6, 14)
    assert (beh.n_x, beh.n_h, beh.n_c, beh.n_pb, beh.n_seq) == (26, 70, 4, 6, 18)


def test_the_linguistic_module_recognises_the_sentences_it_learned():
    """PB regression finds, for each learned sentence, a PB that regenerates it."""
    bound = lang.bound_sentences(lang.HELDOUT_SETS[0])
    ling, _ = E.modules(len(bound))
    nn.fit(ling, E.language_batch(bound), nn.Adam(0.02), 1500)
    pb = E.recognise(ling, bound, iterations=500)
    x, _, _ = lang.next_word(bound)
    y = ling.forward(x, pb=pb)["y"]
    assert lang.decode(y) == bound
    # a network that never learned recognises nothing
    fresh, _ = E.modules(len(bound))
    y0 = fresh.forward(x, pb=E.recognise(fresh, bound, iterations=200))["y"]
    assert sum(a == b for a, b in zip(lang.decode(y0), bound, strict=True)) < len(bound) / 2


def test_training_runs_every_epoch_with_a_progress_bar():
    """A bar whose update() returns True (tqdm's does when it redraws) must not stop training."""

    class Bar:
        n = 0

        def update(self, k):
            self.n += k
            return True

    demos = E.demonstrations(1, 0, n_steps=12)
    bar = Bar()
    _, _, hist, _, rounds = E.train(
        demos, lang.HELDOUT_SETS[0], [(3, 0.01), (2, 0.003)], progress=bar
    )
    assert hist.shape == (5, 2) and bar.n == 5 and rounds == []


def test_corrected_rollouts_weight_only_the_tutors_steps():
    """The tutor takes over at its drawn step; the module's own steps weigh 0 in the loss, and
    from an untrained module the tutor still finishes most behaviours."""
    _, beh = E.modules(14)
    ro = E.corrected_rollouts(beh, 1, 180, np.random.default_rng(0), first=5, last=30)
    assert ro["perception"].shape == (18, 181, 26) and ro["task"].tolist() == list(range(18))
    assert ro["poses"].shape == (18, 181, 3) and ro["objects"].shape == (18, 3, 2)
    assert ((ro["takeover"] >= 5) & (ro["takeover"] <= 30)).all()
    assert set(ro["phase"]) <= {"turn", "aim", "go", "raise", "reraise", "done"}
    assert ro["success"].sum() >= 12, ro["success"]
    b = E.corrected_batch(ro)
    w = b.weights.sum(axis=-1)
    for r in range(18):
        k = ro["takeover"][r]
        assert (w[r, :k] == 0).all() and (w[r, k:] > 0).all()
    assert b.index.tolist() == ro["task"].tolist()
    with pytest.raises(ValueError, match="first <= last"):
        E.corrected_rollouts(beh, 1, 20, np.random.default_rng(0), first=10, last=30)


def test_a_correction_round_joins_the_behaviour_data():
    demos = E.demonstrations(1, 0, n_steps=40)
    _, beh, hist, _, rounds = E.train(
        demos, lang.HELDOUT_SETS[0], [(2, 0.01), (2, 0.003)], corrections_after=(0,),
        n_corrected=1,
    )  # fmt: skip
    assert hist.shape == (4, 2) and len(rounds) == 1 and rounds[0]["after"] == 0
    assert rounds[0]["success"].shape == (18,)
    with pytest.raises(ValueError, match="corrections_after"):
        E.train(demos, lang.HELDOUT_SETS[0], [(1, 0.01)], corrections_after=(1,))


def test_the_scene_batch_steps_each_scene_as_alone():
    cmds = np.array([[0.05, 0.08, -2.0], [0.1, 0.02, 1.0]])
    agent = L.FunctionAgent(lambda s: cmds[: len(s)], name="fixed")
    both = L.run(agent, E.SceneBatch([ObjectsWorld(), ObjectsWorld()]), 20)
    for b in range(2):
        one = L.run(L.FunctionAgent(lambda s, b=b: cmds[b : b + 1]), ObjectsWorld(), 20)
        np.testing.assert_array_equal(both.sensation[b], one.sensation[0])
        np.testing.assert_array_equal(both.world["pose"][b], one.world["pose"][0])
    assert len(both.final) == 2 and "pushed" in both.final[0]
    with pytest.raises(TypeError, match="ObjectsWorld"):
        E.SceneBatch([])


def test_a_behaviour_module_that_predicts_nothing_carries_out_no_sentence():
    _, beh = E.modules(14)
    beh.params["W_U"][:] = 0.0  # constant prediction: the robot idles
    ep, ok = E.act(beh, beh.pb, lang.SENTENCES, 60, np.random.default_rng(0))
    assert not ok.any() and ep.commands.shape == (18, 60, 3)
    with pytest.raises(ValueError, match="one row per sentence"):
        E.act(beh, beh.pb[:3], lang.SENTENCES, 5, np.random.default_rng(0))


def test_the_arm_dead_band_is_the_modules_own_arm_error():
    demos = E.demonstrations(1, 0, n_steps=12)
    _, beh = E.modules(14)
    rmse = E.arm_prediction_rmse(beh, demos)
    b = E.behaviour_batch(demos)
    y = beh.forward(b.inputs, index=b.index)["y"]
    span = 1.5 * np.pi  # the arm's range [-pi/2, pi]
    want = np.sqrt(np.mean(((y[..., 25] - b.targets[..., 25]) * span) ** 2))
    assert rmse == pytest.approx(want) and rmse > 0.05  # untrained: far off
    assert E.SCENE.camera_tuning == "triangle"


def _grid_pb(noise=0.0, seed=0):
    verb, obj = E.labels()
    g = np.random.default_rng(seed)
    pb = np.zeros((18, 6))
    pb[:, 0], pb[:, 1] = 0.2 + 0.3 * verb, 0.2 + 0.3 * obj
    return pb + noise * g.normal(size=pb.shape)


def test_a_verb_by_noun_grid_passes_the_probes_and_a_scrambled_one_does_not():
    good = E.pb_grid(_grid_pb(0.02), seed=0)
    assert good["verb"].test_accuracy == 1.0 and good["noun"].test_accuracy == 1.0
    assert good["synonym_ratio"] < E.SYNONYM_RATIO_MAX
    bad_pb = np.random.default_rng(1).uniform(0, 1, (18, 6))  # no structure
    bad = E.pb_grid(bad_pb, seed=0)
    assert min(bad["verb"].test_accuracy, bad["noun"].test_accuracy) < E.PROBE_MIN
    assert bad["synonym_ratio"] > E.SYNONYM_RATIO_MAX


def _metrics(**over):
    m = dict(lang_rmse=0.01, behav_rmse=0.03, success_bound=14, success_unbound=4,
             pb_verb_probe_accuracy=1.0, pb_noun_probe_accuracy=1.0, synonym_distance_ratio=0.1,
             heldout_sets=[4, 4, 4], success_unbound_when_8_removed=1)  # fmt: skip
    m.update(over)
    return m


def _claims(scale, **over):
    res = E.Result()
    res.metrics.update(_metrics(**over))
    E._add_claims(res, scale)
    return {c["id"]: c["holds"] for c in res.claims}


def test_the_claims_follow_their_criteria():
    assert all(_claims("paper").values())
    below = _claims("book")
    assert not below["heldout_sets_generalise"] and not below["removing_8_loses_generalisation"]
    broken = {
        "lang_rmse_small": dict(lang_rmse=0.05),
        "behav_rmse_small": dict(behav_rmse=0.08),
        "bound_sentences_carried_out": dict(success_bound=13),
        "unbound_sentences_carried_out": dict(success_unbound=3),
        "pb_grid": dict(pb_noun_probe_accuracy=0.5),
        "synonyms_together": dict(synonym_distance_ratio=0.9),
        "heldout_sets_generalise": dict(heldout_sets=[4, 2, 4]),
        "removing_8_loses_generalisation": dict(success_unbound_when_8_removed=8),
    }
    for cid, over in broken.items():
        got = _claims("paper", **over)
        assert not got[cid], cid
        assert all(v for k, v in got.items() if k != cid), (cid, got)


def test_the_trainings_are_one_sweep_that_resumes_from_its_cache(quick, tmp_path):
    """The sweep path (a cache) gives the in-process run's result bit for bit, the paper scale
    sweeps all four conditions, and a second run loads the finished training."""
    assert [t["condition"] for t in E.condition_tasks("paper", 0)] == list(E.CONDITIONS)
    assert [t["condition"] for t in E.condition_tasks("book", 3)] == ["set 0"]
    with pytest.raises(ValueError, match="condition must be one of"):
        E.train_condition("set 9", "quick", 0)
    swept = E.run("quick", seed=0, progress=False, cache_dir=tmp_path)
    assert len(list(tmp_path.glob("*.npz"))) == 1
    for k in ("history", "pb_recognised", "pb_behaviour", "success", "poses"):
        np.testing.assert_array_equal(swept.arrays[k], quick.arrays[k])
    assert swept.metrics == quick.metrics
    again = E.run("quick", seed=0, progress=False, cache_dir=tmp_path)
    # loaded, not retrained: the training's own clock is the stored one
    assert again.arrays["train_cpu_seconds"][0] == swept.arrays["train_cpu_seconds"][0]
    assert again.metrics == quick.metrics


def test_word_targets_inside_0_1_let_recognition_return_to_the_learned_pb():
    """With the PBs held fixed at known values, the linguistic module's weights learn the bound
    sentences; PB regression from 0.5 then finds those PBs again with E.WORD_LEVELS (a finite
    minimum of the word error), and stops farther away with 0/1 targets (no finite minimum)."""
    bound = lang.bound_sentences(lang.HELDOUT_SETS[0])
    P = np.random.default_rng(4).uniform(0.1, 0.9, (len(bound), 6))
    gap = {}
    for levels in ((0.0, 1.0), E.WORD_LEVELS):
        x, t, w = lang.next_word(bound, levels)
        batch = nn.Batch(x, t, weights=w)
        ling, _ = E.modules(len(bound))
        ling.params["rho"][:] = np.log(P / (1 - P))
        nn.fit(ling, batch, nn.Adam(0.01), 4000, keys=[k for k in ling.params if k != "rho"])
        pb, _ = ling.regress_pb(batch, iterations=500, lr=0.1, optimizer="adam")
        gap[levels] = np.abs(pb - P).mean()
    assert gap[E.WORD_LEVELS] < 0.04 and gap[(0.0, 1.0)] > 0.08, gap  # measured 0.025, 0.127


def test_factor_shares_find_each_factor_on_its_own_component():
    verb, obj = E.labels()
    word = np.array([lang.parse(s)[1] in ("red", "blue", "green") for s in lang.SENTENCES])
    pb = np.full((18, 6), 0.5)
    pb[:, 0] = 0.2 + 0.3 * obj  # the object on a line, the largest spread
    pb[:, 1] = 0.3 + 0.2 * verb  # the verb on a line
    pb[:, 2] = 0.5 + 0.05 * word  # the synonym word, small
    f = E.factor_shares(pb)
    assert f["object"][0] == pytest.approx(1.0) and f["verb"][1] == pytest.approx(1.0)
    assert f["word"][2] == pytest.approx(1.0) and np.allclose(f["rest"], 0, atol=1e-9)
    assert f["level_shape"]["verb"] == pytest.approx(0, abs=1e-9)
    tot = f["total"]
    assert sum(tot.values()) == pytest.approx(1.0) and tot["object"] > tot["verb"] > tot["word"]
    # the verb's three levels at the corners of a triangle need a plane
    tri = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, np.sqrt(0.75)]])
    pb2 = np.full((18, 6), 0.5)
    pb2[:, :2] = 0.3 + 0.3 * tri[verb]
    f2 = E.factor_shares(pb2)
    assert f2["level_shape"]["verb"] == pytest.approx(1.0)
    assert f2["verb"][:2] == pytest.approx([1.0, 1.0])
    assert f2["variance"][:2].sum() == pytest.approx(1.0)
    # no structure: the factors explain about their degrees of freedom (2, 2, 3 of 17), no more
    t = E.factor_shares(np.random.default_rng(0).uniform(0, 1, (18, 6)))["total"]
    assert max(t["verb"], t["object"], t["word"]) < 0.3 < t["rest"]
    with pytest.raises(ValueError):
        E.factor_shares(pb[:5])


def _additive_pb(seed=0):
    """PBs that are exactly a verb vector plus a noun vector (a perfect verb × noun grid)."""
    g = np.random.default_rng(seed)
    V, N = g.uniform(0.1, 0.4, (3, 6)), g.uniform(0.1, 0.4, (6, 6))
    return np.array([V[lang.VERBS.index(v)] + N[lang.NOUNS.index(n)]
                     for v, n in map(lang.parse, lang.SENTENCES)])  # fmt: skip


def test_the_grid_point_of_an_additive_grid_is_the_pb_itself():
    pb = _additive_pb()
    bound = np.array([s not in lang.HELDOUT_SETS[0] for s in lang.SENTENCES])
    for i in range(18):
        assert np.allclose(E.grid_point(pb, i), pb[i])
    for i in np.flatnonzero(~bound):  # from the bound rows alone, too
        assert np.allclose(E.grid_point(pb, i, use=bound), pb[i])
    off = pb.copy()
    off[lang.SENTENCES.index("hit right")] += 0.1  # one row off the grid
    i = lang.SENTENCES.index("point right")
    assert not np.allclose(E.grid_point(off, i, use=bound), pb[i])
    with pytest.raises(ValueError, match="no complete"):
        E.grid_point(pb, i, use=np.zeros(18, bool))


def test_the_unbound_chain_walks_each_segment_and_counts_each_point(monkeypatch):
    _, beh = E.modules(14)
    beh.params["rho"][:] = np.random.default_rng(2).normal(0.0, 1.5, (18, 6))
    unb = lang.HELDOUT_SETS[0]
    rec = np.random.default_rng(3).uniform(0.2, 0.8, (18, 6))
    calls = []

    def fake_act(beh, pb, tasks, n_steps, rng, band):  # "success" where PB unit 0 exceeds 0.5
        calls.append((pb.copy(), list(tasks)))
        return None, pb[:, 0] > 0.5

    monkeypatch.setattr(E, "_act", fake_act)
    r = E.unbound_chain(beh, rec, unb, seeds=[0, 1], n_points=3)
    order = [s for s in lang.SENTENCES if s in unb]
    assert r["sentences"] == order and len(calls) == 2 and r["draws"] == 2
    rows = [lang.SENTENCES.index(s) for s in order]
    assert np.allclose(r["a"], beh.pb[rows]) and np.allclose(r["c"], rec[rows])
    assert np.all((r["b"] >= 0) & (r["b"] <= 1))
    pbs, tasks = calls[0]
    assert pbs.shape == (3 * 4 * 3, 6) and tasks[0] == lang.parse(order[0])
    for seg, (p0, p1) in {"a-c": ("a", "c"), "b-c": ("b", "c"), "a-b": ("a", "b")}.items():
        for j in range(4):
            for k, t in enumerate(r["t"]):
                p = r[p0][j] + t * (r[p1][j] - r[p0][j])
                assert r["success"][seg][j, k] == 2 * int(p[0] > 0.5)
    d = np.linalg.norm(r["a"] - r["c"], axis=1) / r["spacing"]
    assert np.allclose(r["d_ac"], d) and r["spacing"] > 0


def test_the_unbound_behaviours_join_at_their_stage():
    demos = E.demonstrations(1, 0, n_steps=12)
    unb = lang.HELDOUT_SETS[0]
    rows = [lang.SENTENCES.index(s) for s in unb]
    _, late, *_ = E.train(demos, unb, [(4, 0.01), (1, 0.01)], unbound_from=1)
    _, early, *_ = E.train(demos, unb, [(4, 0.01), (1, 0.01)], unbound_from=0)
    rho_late, rho_early = np.abs(late.params["rho"]), np.abs(early.params["rho"])
    # joined for the last epoch only: at most one Adam step (lr 0.01) away from the centre
    assert rho_late[rows].max() <= 0.0101 < np.delete(rho_late, rows, 0).max()
    assert rho_early[rows].max() > 0.02
    with pytest.raises(ValueError, match="unbound_from"):
        E.train(demos, unb, [(1, 0.01)], unbound_from=1)
