"""Chapter 10's experiment (Tani 2014 §III-C): the MTRNN with Kohonen-coded I/O in the world."""

from __future__ import annotations

import numpy as np
import pytest

from seqbook.experiments import Result, check_declared
from seqbook.experiments import tani2014_mtrnn as E
from seqbook.tasks import mtrnn_tasks as mt


@pytest.fixture(scope="module")
def quick():
    return E.run("quick", seed=0, progress=False)


def test_run_returns_the_declared_metrics_and_claims(quick):
    check_declared(E, quick)
    m = quick.metrics
    assert 0.0 <= m["task_success"] <= 1.0 and np.isfinite(m["train_rmse"])
    assert len(m["novel_task_success"]) == 2
    assert [r["ratio"] for r in m["ratio_sweep"]] == [1.0, 14.0]
    assert quick.arrays["gen_slow"].shape[-1] == E.N_SLOW
    assert quick.arrays["gen_fast"].shape[-1] == E.N_FAST
    # the novel runs' symbols, read from the world, agree with their judged success
    A = quick.arrays
    assert len(A["novel_gen_symbols"]) == len(A["novel_task"])
    for sym, k, ok in zip(A["novel_gen_symbols"], A["novel_task"], A["novel_gen_success"]):
        assert not ok or sym == " ".join(mt.EXPECTED[int(k)])


def test_sweep_tasks_are_the_protocols_and_clock_themselves():
    paper = E.sweep_tasks("paper", 0)
    assert [t["ratio"] for t in paper] == [r for r in E.RATIOS for _ in range(5)]  # 5 × 5
    assert len({t["seed"] for t in paper}) == 25
    # below paper the main network's ratio (14) is measured by run() itself, not swept
    assert [t["ratio"] for t in E.sweep_tasks("book", 0)] == [2.0]
    assert [t["ratio"] for t in E.sweep_tasks("quick", 0)] == [1.0]
    out = E.sweep_task(**E.sweep_tasks("quick", 0)[0])
    assert out["ratio"] == 1.0 and 0 < out["cpu_seconds"] <= out["seconds"] * 1.5 + 1


def test_training_keeps_the_parameters_of_its_lowest_loss():
    """KEEP_BEST: the trained network's loss is the lowest of the run's history, also when the
    run ends far above it (provoked here by a rate fifty times the module's)."""
    data = E.task_data(mt.BASIC_TASKS, seed=0, positions=["0", "4"])
    coding = E.make_coding(data["sense"], seed=1)
    B = len(data["task"])
    runs = {}
    for keep in (True, False):
        net = E.make_network(coding, B, seed=2)
        hist = E.train(net, coding, data["sense"], 25, keep_best=keep, lr=1.0)
        batch = E._batch(coding, data["sense"], np.arange(B))
        runs[keep] = (hist, float(net.loss(batch, mix=E.TRAIN_MIX)))
    (hist, kept), (plain, last) = runs[True], runs[False]
    assert len(hist) == 26 and len(plain) == 25
    assert np.array_equal(hist[:25], plain)  # the same run; only the parameters returned differ
    assert last == hist[-1]  # without keep_best: the final parameters
    assert hist.argmin() < 25 and hist.min() < hist[-1]  # the run did end above its best
    assert kept == pytest.approx(hist.min(), rel=1e-6)


def test_novel_intentions_start_at_the_basic_row_that_predicts_them_best():
    """recognised_intentions (NOVEL_C0): for each demonstration, the candidate row of least
    training loss; a trained row recognises its own demonstration among rows that differ."""
    data = E.task_data(mt.BASIC_TASKS, seed=0, positions=["0", "4"])
    coding = E.make_coding(data["sense"], seed=1)
    B = len(data["task"])
    net = E.make_network(coding, B, seed=2)
    S = data["sense"]
    got = E.recognised_intentions(net, coding, S[:3], np.arange(B))
    for i, r in enumerate(got):
        losses = [E.training_loss(net, coding, S[i : i + 1], [c]) for c in range(B)]
        assert r == int(np.argmin(losses))
    assert len(set(E.recognised_intentions(net, coding, S, [4]).tolist())) == 1  # one candidate
    E.train(net, coding, S, 150)
    own = E.recognised_intentions(net, coding, S, np.arange(B))
    assert (own == np.arange(B)).mean() >= 0.5, own


def test_the_maps_can_be_fitted_to_the_demonstrated_steps_only():
    """make_coding(lengths=): the rows' first lengths[b] steps, nothing of the padding."""
    data = E.task_data([4, 5], seed=0, positions=["0"])
    S, L = data["sense"], data["lengths"]
    assert (L < data["T"]).all()  # the rows are padded
    full = E.make_coding(S, seed=1, lengths=np.full(len(S), data["T"]))
    assert np.array_equal(full.proprio.prototypes, E.make_coding(S, seed=1).proprio.prototypes)
    demo = E.make_coding(S, seed=1, lengths=L)
    flat = np.concatenate([S[b, :n] for b, n in enumerate(L)])
    assert np.array_equal(demo.proprio.prototypes, E.make_coding(flat, seed=1).proprio.prototypes)
    assert not np.array_equal(demo.proprio.prototypes, full.proprio.prototypes)


def test_the_network_has_the_papers_levels(quick):
    net = quick.model
    g = net.groups()
    assert len(g["vision"]) == 36 and len(g["proprio"]) == 64 and len(g["slow"]) == 20
    assert net.tau_io == 2 and net.tau_fast == 5 and net.tau_slow == 70
    assert net.c0_units.tolist() == g["slow"][:2].tolist()
    W = net.params["W"]
    assert np.all(W[np.ix_(g["io"], g["slow"])] == 0) and np.all(W[np.ix_(g["slow"], g["io"])] == 0)
    assert np.all(W[np.ix_(g["vision"], g["proprio"])] == 0)


def test_novel_training_changes_only_the_slow_network(quick):
    """The frozen entries are bit for bit what they were; the slow rows did change."""
    assert quick.metrics["frozen_max_change"] == 0.0
    net = quick.model
    g = net.groups()
    mask = E.slow_trainable(net, [net.n_seq - 1])
    fast, slow, io = g["fast"], g["slow"], g["io"]
    assert mask["W"][slow].any() and not mask["W"][np.ix_(fast, fast)].any()
    assert not mask["W"][io].any() and mask["c0"].sum() == net.params["c0"].shape[1]
    assert mask["W"][np.ix_(fast, slow)].all() == E.HIGHER_TOP_DOWN  # the top-down weights
    assert not mask["b"][fast].any() and mask["b"][slow].all() and "W_in" not in mask
    assert not E.slow_trainable(net, [0], top_down=False)["W"][fast].any()


def test_novel_training_ramps_the_mix_and_keeps_its_best_closed_loop_parameters():
    """train_novel: the first phase is teacher-forced (the same updates as fit at mix 0); the
    parameters kept are those of the lowest loss of the final phase (at TRAIN_MIX); frozen
    entries are untouched."""
    from seqbook import config
    from seqbook.nn import Adam, fit

    data = E.task_data(mt.BASIC_TASKS, seed=0, positions=["0", "4"])
    coding = E.make_coding(data["sense"], seed=1)
    B = len(data["task"])
    net = E.make_network(coding, B, seed=2)
    E.randomize_slow(net, seed=3)
    mask = E.slow_trainable(net, np.arange(B))
    twin = net.copy()
    before = net.copy_params()
    hist = E.train_novel(net, coding, data["sense"], 24, index=np.arange(B), trainable=mask,
                         ramp=0.5, ramp_steps=3, lr=0.5)  # fmt: skip
    assert len(hist) == 25
    with config.one_blas_thread():
        first = fit(twin, E._batch(coding, data["sense"], np.arange(B)), Adam(0.5, clip=E.CLIP),
                    4, loss_kwargs={"mix": 0.0}, trainable=mask)  # fmt: skip
    assert np.array_equal(hist[:4], first)
    final_phase = hist[12:]  # 3 ramp steps of 4 epochs, then 12 at TRAIN_MIX and the final loss
    kept = E.training_loss(net, coding, data["sense"], np.arange(B))
    assert kept == pytest.approx(final_phase.min(), rel=1e-5)
    for k, v in before.items():
        frozen = ~mask[k] if k in mask else np.ones(v.shape, bool)
        assert np.array_equal(net.params[k][frozen], v[frozen]), k
    with pytest.raises(ValueError, match="ramp"):
        E.train_novel(net, coding, data["sense"], 4, index=np.arange(B), trainable=mask, ramp=1.0)


def test_the_novel_step_size_falls_geometrically_over_the_final_phase_only():
    """``lr_final`` (``NOVEL_LR_FINAL``): the ramp's phases at ``lr``; over the final phase the
    step size falls from ``lr`` to ``lr_final``; ``lr_final == lr`` is the constant schedule."""
    from seqbook.nn import Adam

    opt = Adam(0.02)
    decay = E._Decay(opt, 0.02, 0.002, 5)
    rates = [opt.lr]
    for e in range(5):
        decay(e, 1.0)
        rates.append(opt.lr)
    np.testing.assert_allclose(rates[:5], 0.02 * 0.1 ** (np.arange(5) / 4), rtol=1e-12)
    data = E.task_data((4,), seed=0, positions=["0"])
    coding = E.make_coding(data["sense"], seed=1, lengths=data["lengths"])
    net = E.make_network(coding, 1, seed=2)
    kw = dict(index=[0], trainable={"W": True}, keep_best=False, ramp=0.5, ramp_steps=1)
    a, b, c = net.copy(), net.copy(), net.copy()
    ha = E.train_novel(a, coding, data["sense"], 8, **kw)
    hb = E.train_novel(b, coding, data["sense"], 8, lr_final=E.LR, **kw)
    hc = E.train_novel(c, coding, data["sense"], 8, lr_final=E.LR / 100, **kw)
    if E.NOVEL_LR_FINAL == E.LR:
        assert np.array_equal(ha, hb) and np.array_equal(a.params["W"], b.params["W"])
    assert np.array_equal(hb[:5], hc[:5])  # the ramp and the final phase's first update agree
    assert not np.array_equal(hb[5:], hc[5:])
    with pytest.raises(ValueError, match="lr_final"):
        E.train_novel(net, coding, data["sense"], 4, lr_final=0.0, **kw)


def test_noise_on_the_slow_units_reaches_the_network():
    """The noise hook perturbs the slow potentials (and nothing else) of the running agent."""
    import seqbook.loop as L
    from seqbook.robots.humanoid import HumanoidWorld

    data = E.task_data([4], seed=0, positions=["2"])
    coding = E.make_coding(data["sense"], seed=1)
    net = E.make_network(coding, 1, seed=2)
    quiet = E.act(net, coding, data, [0], T=15)
    loud = E.act(net, coding, data, [0], T=15,
                 hooks=[L.noise("slow", 1.0, np.random.default_rng(0), what="u")])  # fmt: skip
    g = net.groups()
    diff = np.abs(quiet.agent["units"] - loud.agent["units"])
    # before the first step only the slow potentials are perturbed; the fast units feel it
    # through their weights, far less
    assert diff[:, 0][:, g["slow"]].max() > 0.05
    assert diff[:, 0][:, g["fast"]].max() < 0.1 * diff[:, 0][:, g["slow"]].max()
    assert isinstance(HumanoidWorld(1), HumanoidWorld)


def _two_blas_threads_or_skip(threadpoolctl):
    blas = [p["num_threads"] for p in threadpoolctl.threadpool_info() if p["user_api"] == "blas"]
    if not blas or max(blas) < 2:
        pytest.skip(f"this BLAS does not run two threads here (threads: {blas})")


def test_training_and_acting_are_bitwise_the_same_with_one_or_two_blas_threads():
    """Float32 training amplifies the last bit of a product, and a threaded BLAS sums in an order
    set by its thread count: the experiment trains and acts under one thread, so a seed gives
    one network whatever the caller's thread limit."""
    threadpoolctl = pytest.importorskip("threadpoolctl")
    data = E.task_data(mt.BASIC_TASKS, seed=0, positions=["0", "4"])
    coding = E.make_coding(data["sense"], seed=1)
    B = len(data["task"])
    runs = []
    for n in (1, 2):
        with threadpoolctl.threadpool_limits(limits=n):
            if n == 2:
                _two_blas_threads_or_skip(threadpoolctl)
            net = E.make_network(coding, B, seed=2)
            hist = E.train(net, coding, data["sense"], 30)
            ep = E.act(net, coding, data, np.arange(B), T=25, record_states=False)
            runs.append((hist, {k: v.copy() for k, v in net.params.items()}, ep.sensation))
    (h1, p1, s1), (h2, p2, s2) = runs
    assert np.array_equal(h1, h2)
    assert all(np.array_equal(p1[k], p2[k]) for k in p1), [
        k for k in p1 if not np.array_equal(p1[k], p2[k])
    ]
    assert np.array_equal(s1, s2)


def test_chapter_11_networks_train_bitwise_the_same_with_one_or_two_blas_threads():
    """The same guard for chapter 11's MTRNN (tani2014_chaos.network_run, a sweep task that runs
    in worker processes too)."""
    threadpoolctl = pytest.importorskip("threadpoolctl")
    from seqbook.experiments import tani2014_chaos as C

    cfg = C.settings("quick")
    keys = ("n_sequences", "n_transitions", "speed", "epochs", "lr", "mix", "som_epochs",
            "imagery_transitions", "mle_samples", "mle_steps", "mle_transient", "fig_steps")  # fmt: skip
    runs = []
    for n in (1, 2):
        with threadpoolctl.threadpool_limits(limits=n):
            if n == 2:
                _two_blas_threads_or_skip(threadpoolctl)
            out = C.network_run(condition="50", tau_slow=C.TAU_SLOW, seed=3, data_seed=4,
                                analyse="transitions", **{k: cfg[k] for k in keys})  # fmt: skip
            runs.append(out)
    a, b = runs
    assert a["loss"] == b["loss"] and np.array_equal(a["counts"], b["counts"])
    assert len(a["visits"]) == len(b["visits"])
    assert all(np.array_equal(x, y) for x, y in zip(a["visits"], b["visits"]))


def test_timescales_are_measured_from_activity():
    """A slow and a fast leaky unit driven by noise: the measured ratio is about the τ ratio."""

    class _Ep:  # the parts of an episode measured_timescales reads
        pass

    class _Net:
        def groups(self):
            return {"slow": np.array([0]), "fast": np.array([1])}

    rng = np.random.default_rng(0)
    T, B = 400, 8
    u = np.zeros((B, T, 2))
    for t in range(1, T):
        u[:, t] = u[:, t - 1] * (1 - 1 / np.array([40.0, 4.0])) + rng.normal(size=(B, 2)) * 0.1
    ep = _Ep()
    ep.agent = {"units": u}
    ts = E.measured_timescales(ep, _Net())
    assert 5 < ts["ratio"] < 15 and ts["slow"] > ts["fast"]


def _metrics(**over):
    m = {k: 0.0 for k in E.METRICS}
    m.update(
        train_rmse=0.01,
        task_success=0.92,
        slow_fast_timescale_ratio=6.0,
        novel_task_success=[1.0, 0.8],
        frozen_max_change=0.0,
        ratio_sweep=[
            {"ratio": 1.0, "basic_rmse": 0.01, "additional_rmse": 0.05, "novel_success": [0, 0.2]},
            {"ratio": 2.0, "basic_rmse": 0.011, "additional_rmse": 0.04, "novel_success": [0.4, 0]},
            {"ratio": 5.0, "basic_rmse": 0.01, "additional_rmse": 0.02, "novel_success": [1, 1]},
            {"ratio": 14.0, "basic_rmse": 0.01, "additional_rmse": 0.018, "novel_success": [1, 1]},
        ],
        perturbed_slow_count_error=0.8,
        perturbed_slow_aborted=0.05,
    )
    m.update(over)
    return m


def _sweep(**change):
    rows = [dict(r) for r in _metrics()["ratio_sweep"]]
    for r in rows:
        for k, f in change.items():
            r[k] = f(r)
    return rows


@pytest.mark.parametrize(
    ("over", "fails"),
    [
        ({"train_rmse": 0.08}, "train_rmse"),
        ({"task_success": 0.6}, "task_success"),
        ({"slow_fast_timescale_ratio": 1.1}, "slow_is_slower"),
        ({"novel_task_success": [1.0, 0.2]}, "novel_tasks"),
        ({"frozen_max_change": 1e-9}, "frozen_unchanged"),
        ({"ratio_sweep": _sweep(basic_rmse=lambda r: 0.01 * r["ratio"])}, "sweep_basic_flat"),
        ({"ratio_sweep": _sweep(additional_rmse=lambda r: 0.02)}, "sweep_additional_rises"),
        ({"ratio_sweep": _sweep(novel_success=lambda r: [1, 1])}, "sweep_novel_fail_small_ratio"),
        ({"perturbed_slow_count_error": 0.0}, "slow_noise_counts"),
        ({"perturbed_slow_aborted": 0.6}, "slow_noise_counts"),
    ],
)
def test_each_claim_fails_when_its_ingredient_fails(over, fails):
    good = Result(metrics=_metrics())
    E._add_claims(good)
    assert good.all_hold, [c["id"] for c in good.claims if not c["holds"]]
    bad = Result(metrics=_metrics(**over))
    E._add_claims(bad)
    assert [c["id"] for c in bad.claims if not c["holds"]] == [fails]


def test_the_tasks_at_a_position_begin_with_the_sight_the_world_gives_there():
    """No object jitter (``E.OBJECT_SIGMA``): the five tasks at a position begin with the same
    sensation, the one the world gives at the named position, so the first sight cannot tell
    the tasks apart (only the intention can); different positions are seen differently."""
    assert E.OBJECT_SIGMA == 0.0
    data = E.task_data(mt.BASIC_TASKS, seed=0, positions=["1", "3"])
    first = data["sense"][:, 0]
    for p in (0, 1):
        rows = np.flatnonzero(data["position"] == p)
        assert len(rows) == len(mt.BASIC_TASKS)
        assert np.array_equal(first[rows], np.repeat(first[rows[:1]], len(rows), axis=0))
    assert np.abs(first[data["position"] == 0, :2] - first[data["position"] == 1, :2]).max() > 0.05
    coding = E.make_coding(data["sense"], seed=1)
    net = E.make_network(coding, len(first), seed=2)
    ep = E.act(net, coding, data, np.arange(len(first)), T=1, record_states=False)
    np.testing.assert_allclose(ep.sensation[:, 0], first, atol=1e-12)


def test_the_replay_controls_do_the_taught_tasks_and_line_up_with_the_network():
    """replay_plan: the taught joints replayed as targets (no network) do their tasks, a plan
    that never leaves the first posture does none; own_predictions: the decoded one-step
    outputs of the forward pass at TRAIN_MIX, one step later, after the taught first step."""
    from seqbook import config

    data = E.task_data([4, 5], seed=0, positions=["2"])
    S = data["sense"]
    assert E.replay_plan(S, data["object_xy"], data["task"])["success"].all()
    still = np.repeat(S[:, :1], S.shape[1], axis=1)
    assert not E.replay_plan(still, data["object_xy"], data["task"])["success"].any()
    coding = E.make_coding(S, seed=1)
    net = E.make_network(coding, 2, seed=2)
    own = E.own_predictions(net, coding, S, [1, 0])
    assert own.shape == S.shape
    np.testing.assert_allclose(own[:, 0], coding.decode(coding.encode(S[:, :1]))[:, 0])
    with config.one_blas_thread():
        y = net.forward(coding.encode(S)[:, :-1], index=np.array([1, 0]), mix=E.TRAIN_MIX)["y"]
    np.testing.assert_allclose(own[:, 1:], coding.decode(y))
    assert not np.allclose(own, E.own_predictions(net, coding, S, [0, 1]))  # the intention counts


def test_a_network_that_ignores_its_intention_fails_the_tasks():
    """All intentions equal (one c0 for every task): at most one task's sequence can come out,
    so the world's judge cannot pass the five tasks."""
    data = E.task_data(mt.BASIC_TASKS, seed=0, positions=["2"])
    coding = E.make_coding(data["sense"], seed=1)
    net = E.make_network(coding, 5, seed=2)
    net.params["c0"][:] = 0.0
    ep = E.act(net, coding, data, np.arange(5), record_states=False)
    j = E.judge_episode(ep, data["task"])
    assert j["success"].sum() <= 1


def test_exercise_answers():
    from seqbook.exercises import ch10 as X
    from seqbook.exercises import check
    from seqbook.robots.humanoid.events import count_cycles

    d2 = ((X.PROTOTYPES_10_2 - X.X_10_2) ** 2).sum(-1)
    q = np.exp(-d2 / X.SIGMA_10_2)
    right = {
        "10.1": 13892,
        "10.2": q / q.sum(),
        "10.3": X.TAU_10_3,
        "10.4": (1 - 1 / 70) ** 50,
        "10.5": "a",
        "10.6": int(count_cycles(X.height_10_6(), X.LOW_10_6, X.HIGH_10_6)),
    }
    for ex, a in right.items():
        assert check(ex, a, quiet=True).ok, ex
    assert right["10.6"] == 4
    wrong = {"10.1": 22500, "10.2": [1 / 3] * 3, "10.3": 9.0, "10.4": 0.001, "10.5": "b",
             "10.6": 5}  # fmt: skip
    for ex, a in wrong.items():
        out = check(ex, a, quiet=True)
        assert not out.ok, ex
    assert not check("10.1", None, quiet=True).ok


def test_every_hint_points_to_a_section_of_the_chapter():
    import json
    from pathlib import Path

    from seqbook import exercises

    nb = json.loads(
        Path(__file__).parents[1].joinpath("chapters/10_multiple_timescales.ipynb").read_text()
    )
    heads = [
        line.lstrip("#").strip()
        for c in nb["cells"]
        if c["cell_type"] == "markdown"
        for line in "".join(c["source"]).splitlines()
        if line.startswith("#")
    ]
    ids = exercises.registered(10)
    assert len(ids) >= 5
    for ex_id in ids:
        sec = exercises.get(ex_id).section
        assert any(sec in h for h in heads), (ex_id, sec)


def test_variance_shares_tell_a_task_code_from_a_position_code():
    rng = np.random.default_rng(0)
    task, pos = np.repeat(np.arange(3), 5), np.tile(np.arange(5), 3)
    by_task = rng.normal(size=(3, 20))[task] + 0.01 * rng.normal(size=(15, 20))
    sh = E.variance_shares(by_task, task=task, position=pos)
    assert sh["task"] > 0.99 and sh["position"] < 0.2
    by_pos = rng.normal(size=(5, 20))[pos] + 0.01 * rng.normal(size=(15, 20))
    sh = E.variance_shares(by_pos, task=task, position=pos)
    assert sh["position"] > 0.99 and sh["task"] < 0.2
    per_run = rng.normal(size=(15, 20))  # neither: each run its own place
    sh = E.variance_shares(per_run, task=task, position=pos)
    assert sh["task"] < 0.5 and sh["position"] < 0.5


def test_slow_code_shares_read_the_onsets_of_the_named_primitive(quick):
    net, coding = quick.basic_model, quick.coding
    data = E.task_data(mt.BASIC_TASKS, seed=0, positions=["0", "4"])
    sh = E.slow_code_shares(net, coding, data, "release")
    assert sh["n"] == 6  # tasks 1-3 release, at two positions
    assert 0.0 <= sh["task"] <= 1.0 and 0.0 <= sh["position"] <= 1.0 and sh["spread"] > 0
    assert E.slow_code_shares(net, coding, data, "home")["n"] == 10  # every task ends at home
    assert quick.metrics["slow_code_release_shares"]["n"] == 6


def test_the_experiment_calls_no_private_member_of_another_object():
    """Only ``self._x``: the training noise goes through the engine's public ``potential_hook``
    (the module once replaced the engine's private ``_act``)."""
    import ast
    import inspect

    tree = ast.parse(inspect.getsource(E))
    private = [
        ast.unparse(n)
        for n in ast.walk(tree)
        if isinstance(n, ast.Attribute)
        and n.attr.startswith("_")
        and not n.attr.startswith("__")
        and not (isinstance(n.value, ast.Name) and n.value.id == "self")
    ]
    assert private == []


def test_training_noise_reaches_the_slow_potentials_only_while_it_is_on():
    data = E.task_data((4,), seed=0, positions=["0"])
    coding = E.make_coding(data["sense"], seed=1, lengths=data["lengths"])
    net = E.make_network(coding, 1, seed=2)
    X = coding.encode(data["sense"])[:, :-1]
    clean = net.forward(X, index=[0], mix=E.TRAIN_MIX)
    with E._SlowNoise(net, 0.5, np.random.default_rng(0)):
        noisy = net.forward(X, index=[0], mix=E.TRAIN_MIX)
    g = net.groups()
    du = np.abs(noisy["u"] - clean["u"])
    assert du[0, 0, g["slow"]].min() > 0 and du[0, 0, g["slow"]].max() > 0.1
    assert du[0, 0, g["fast"]].max() == 0 and du[0, 0, g["vision"]].max() == 0  # step 0: slow only
    assert du[0, 5:, g["fast"]].max() > 0  # ... and through the top-down weights later on
    again = net.forward(X, index=[0], mix=E.TRAIN_MIX)  # off again: bit for bit the clean pass
    assert np.array_equal(again["u"], clean["u"]) and "potential_hook" not in vars(net)
    with E._SlowNoise(net, 0.0, np.random.default_rng(0)):  # s.d. 0: nothing changes
        assert np.array_equal(net.forward(X, index=[0], mix=E.TRAIN_MIX)["u"], clean["u"])
    a, b = net.copy(), net.copy()
    ha = E.train(a, coding, data["sense"], 3, keep_best=False)
    hb = E.train(b, coding, data["sense"], 3, keep_best=False, slow_noise=0.5)
    assert ha[0] != hb[0] and not np.array_equal(a.params["W"], b.params["W"])
    c, d = net.copy(), net.copy()
    kw = dict(index=[0], trainable={"W": True}, keep_best=False, ramp=0.5, ramp_steps=1)
    hc = E.train_novel(c, coding, data["sense"], 2, **kw)
    hd = E.train_novel(d, coding, data["sense"], 2, slow_noise=0.5, **kw)
    assert hc[0] != hd[0] and "potential_hook" not in vars(d)
