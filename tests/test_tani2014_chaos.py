"""Tani 2014 §III-D (chapter 11): the experiment at quick scale, its measurements on known
inputs, and claims that fail when an ingredient is broken."""

from __future__ import annotations

import copy

import numpy as np
import pytest

import seqbook.experiments as E
from seqbook.config import rng
from seqbook.experiments import Result
from seqbook.experiments import tani2014_chaos as C
from seqbook.tasks.markov import TUTORED


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("chaos_cache")


@pytest.fixture(scope="module")
def result(cache):
    return C.run("quick", seed=0, progress=False, cache_dir=cache)


@pytest.fixture(scope="module")
def small():
    """One quick network: data, coding and the trained float64 model."""
    cfg = C.settings("quick")
    demos, coding = C.tutoring_data("50", 7, cfg["n_sequences"], cfg["n_transitions"], 1.0)
    model = C.make_network(coding, cfg["n_sequences"], tau_slow=100.0, seed=1)
    from seqbook.nn import Adam, fit

    fit(model, C.training_batch(demos, coding), Adam(0.003), 5, loss_kwargs={"mix": 0.5})
    return demos, coding, C.as_float64(model)


def test_declared_and_registered(result):
    E.check_declared(C, result)
    assert C.DESCRIPTION
    for c in result.claims:
        assert c["source"].startswith(C.SOURCE) or c["source"] == E.OURS, c["id"]
    if "tani2014_chaos" in E.EXPERIMENTS:
        assert E.get("tani2014_chaos") is C


def test_every_analysis_ran(result):
    m, a = result.metrics, result.arrays
    cfg = C.settings("quick")
    assert m["n_networks"] == cfg["n_networks"]
    for c in C.CONDITIONS:
        assert len(m[f"repro_prob_{c}_networks"]) == cfg["n_networks"]
        assert a[f"counts_{c}"].shape == (cfg["n_networks"], 3, 3)
    for k in C.METRICS:
        if k.startswith(("subnet_", "mle_")):
            assert np.isfinite(m[k]), k
    for frac in ("aperiodic_fraction", "lesion_periodic", "stalled_fraction"):
        assert 0.0 <= m[frac] <= 1.0
    assert a["subnet_conditional_slow_samples"].shape == (cfg["n_networks"], cfg["mle_samples"])
    T = cfg["fig_steps"]
    assert a["fig_vision"].shape == (T, 2) and a["fig_fast"].shape == (T, 30)
    assert a["fig_slow"].shape == (T, 30) and a["fig_place"].shape == (T,)
    assert m["tutored_entropy_rate"] == pytest.approx(1.0)


def test_resumable_from_the_cache(result, cache):
    again = C.run("quick", seed=0, progress=False, cache_dir=cache)
    for k in C.METRICS:
        if k.startswith("seconds"):
            continue
        np.testing.assert_equal(again.metrics[k], result.metrics[k], err_msg=k)


def test_finished_networks_reads_a_partial_cache(result, cache, tmp_path):
    import shutil

    from seqbook.parallel import task_key

    rows = C.finished_networks(cache, "quick", 0)
    n = result.metrics["n_networks"]
    assert len(rows) == 5 * n  # three chains + two shortened tau_s, n networks each
    main = [r for r in rows if r["analyse"] == "full"]
    np.testing.assert_allclose(
        [r["p_right_centre"] for r in main], result.metrics["repro_prob_50_networks"]
    )
    np.testing.assert_allclose(
        [r["mle_conditional_slow"] for r in main], result.arrays["subnet_conditional_slow_networks"]
    )
    assert all(r["seconds"] >= r["train_seconds"] > 0 for r in rows)
    assert "mle_projection_slow" not in [k for r in rows if r["analyse"] == "tau" for k in r]
    part = tmp_path / "part"
    shutil.copytree(cache, part)
    first = C._tasks(C.settings("quick"), 0)[0]
    (part / f"{task_key(C.network_run, first)}.npz").unlink()
    got = C.finished_networks(part, "quick", 0)
    assert [r["index"] for r in got] == [r["index"] for r in rows][1:]
    with pytest.raises(ValueError, match="not an existing folder"):
        C.finished_networks(tmp_path / "nowhere", "quick", 0)


def test_transition_statistics_on_known_sequences():
    chain = TUTORED["p25"]
    s = chain.sample(3000, 4, rng=rng(0))
    st = C.transition_stats(list(s))
    assert st["p_right_centre"] == pytest.approx(0.25, abs=0.03)
    assert st["entropy_rate"] == pytest.approx(chain.entropy_rate(base=2), abs=0.02)
    assert not st["periodic"].any() and not st["stalled"].any()
    cycle = np.tile([0, 2, 1], 40)  # L R C L R C ...: periodic, P(R -> C) = 1
    st = C.transition_stats([cycle, np.array([0, 2])])
    assert st["periodic"].tolist() == [True, False] and st["stalled"].tolist() == [False, True]
    assert st["p_right_centre"] == 1.0 and st["entropy_rate"] == pytest.approx(0.0, abs=1e-12)
    assert C.count_entropy_rate(np.zeros((3, 3))) != C.count_entropy_rate(np.zeros((3, 3)))
    assert np.isnan(C.transition_stats([np.array([0, 1, 0])])["p_right_centre"])


def test_spearman():
    x = np.array([1.0, 2.0, 3.0, 4.0])
    assert C.spearman(x, x**3) == pytest.approx(1.0)
    assert C.spearman(x, -x) == pytest.approx(-1.0)
    assert C.spearman([1, 2, 2, 3], [1, 3, 2, 4]) == pytest.approx(0.9486832980505138)
    assert np.isnan(C.spearman([1, 2], [1, 2])) and np.isnan(C.spearman(x, np.ones(4)))


def test_lesion_counts_a_stall_apart(result):
    m = result.metrics
    assert 0 <= m["lesion_periodic"] + m["lesion_stalled_fraction"] <= 1 + 1e-12


def test_imagery_is_the_closed_loop_and_the_lesion_holds(small):
    demos, coding, model = small
    u0 = np.asarray(model.initial_state(index=[0, 1]).u)
    img = C.imagery(model, coding, u0, 30, record_units=True)
    cl = model.closed_loop_map()
    u = u0.copy()
    for _ in range(30):
        u = cl.step(u)
    vis = model.groups()["vision"]
    q = np.exp(u[:, vis] - u[:, vis].max(1, keepdims=True))
    np.testing.assert_allclose(
        img["vision"][:, -1], coding.vision.decode(q / q.sum(1, keepdims=True))
    )
    # started with the sensed first input it is the model's own closed-loop generation
    x0 = coding.encode(demos.sense[:2, 0])
    gen = model.generate(x0, 30, index=[0, 1])
    img_x0 = C.imagery(model, coding, u0, 30, x0=x0)
    q = gen["y"][:, :, vis]
    np.testing.assert_allclose(img_x0["vision"], coding.vision.decode(q), atol=1e-10)
    les = C.imagery(model, coding, u0, 30, hold_slow_at=10, record_units=True)
    assert np.ptp(les["slow"][:, 10:], axis=1).max() == 0.0  # held constant
    assert np.ptp(img["slow"][:, 10:], axis=1).max() > 0.0  # the intact one moves
    np.testing.assert_array_equal(les["vision"][:, :10], img["vision"][:, :10])


def test_float64_copy_is_the_same_network(small):
    _, _, model = small
    assert model.dtype == np.float64
    m32 = C.make_network(small[1], model.n_seq, tau_slow=100.0, seed=1)
    for k in m32.params:
        m32.params[k][...] = model.params[k]
    u0 = np.asarray(model.initial_state(index=[0]).u)
    np.testing.assert_allclose(
        model.closed_loop_map().step(u0),
        m32.closed_loop_map().step(u0.astype(np.float32)),
        atol=1e-5,
    )


def _broken(result: Result, **changes) -> Result:
    res = Result(metrics=dict(copy.deepcopy(result.metrics), **changes))
    C._add_claims(res)
    return res


def test_claims_fail_when_an_ingredient_is_broken(result):
    good = dict(
        repro_prob_50=0.48,
        repro_prob_25=0.27,
        repro_prob_12=0.14,
        aperiodic_fraction=0.95,
        subnet_conditional_slow_mean=0.001,
        subnet_conditional_fast_mean=-0.008,
        subnet_conditional_slow_fraction_positive=0.9,
        subnet_conditional_fast_fraction_positive=0.0,
        subnet_projection_slow_mean=0.0011,
        subnet_projection_fast_mean=0.0010,
        mle_slow_tau50=-0.0001,
        mle_slow_tau20=-0.005,
        lesion_periodic=0.95,
        lesion_stalled_fraction=0.05,
        symbolic_entropy_rate=0.97,
        chaos_entropy_correlation=0.8,
        n_networks_correlated=9,
    )
    ok = _broken(result, **good)
    assert ok.all_hold, [c["id"] for c in ok.claims if not c["holds"]]
    cases = {
        "repro_50": dict(repro_prob_50=0.9),  # a network that always goes right -> centre
        "repro_12": dict(repro_prob_12=0.5),  # the tutored 12.5 % ignored
        "repro_order": dict(repro_prob_25=0.10),
        "aperiodic": dict(aperiodic_fraction=0.2),  # a limit cycle
        "conditional_separates": dict(subnet_conditional_fast_mean=0.002),
        "slow_chaotic": dict(subnet_conditional_slow_fraction_positive=0.2),
        "fast_stable": dict(subnet_conditional_fast_fraction_positive=0.5),
        "projection_same": dict(subnet_projection_fast_mean=-0.008),
        "tau_lowers_mle": dict(mle_slow_tau20=0.0),
        "tau_mle_negative": dict(mle_slow_tau50=0.0005),
        "lesion_periodic": dict(lesion_periodic=0.3),  # chaos survives the lesion
        "lesion_stops_switching": dict(lesion_periodic=0.3, lesion_stalled_fraction=0.2),
        "chaos_goes_with_switching": dict(chaos_entropy_correlation=-0.1),
        "entropy_rate": dict(symbolic_entropy_rate=0.1),  # a nearly deterministic sequence
    }
    for cid, change in cases.items():
        bad = _broken(result, **dict(good, **change))
        assert not bad.claim(cid)["holds"], cid


def test_bad_input(small):
    with pytest.raises(ValueError, match="condition must be one of"):
        C.tutoring_data("33", 0, 2, 2, 1.0)
    with pytest.raises(ValueError, match="analyse must be"):
        C.network_run(condition="50", tau_slow=100.0, seed=0, data_seed=0, analyse="all",
                      **{k: C.settings("quick")[k] for k in (
                          "n_sequences", "n_transitions", "speed", "epochs", "lr", "mix",
                          "som_epochs", "imagery_transitions", "mle_samples", "mle_steps",
                          "mle_transient", "fig_steps")})  # fmt: skip
    with pytest.raises(ValueError, match=r"u0 must have shape \(B, 160\)"):
        C.imagery(small[2], small[1], np.zeros((2, 5)), 10)
    with pytest.raises(ValueError, match="x0 must have shape"):
        C.imagery(small[2], small[1], np.zeros((2, 160)), 10, x0=np.zeros((2, 3)))
    with pytest.raises(TypeError, match="trained_model"):
        C.trained_model(Result())
    with pytest.raises(ValueError, match="unknown scale"):
        C.settings("huge")
