"""Chapter 12's experiment (Droniou, Ivaldi & Sigaud 2014): metrics, claims and their judges."""

from __future__ import annotations

import numpy as np
import pytest

from seqbook.analysis.templates import TemplateClassifier
from seqbook.experiments import check_declared
from seqbook.experiments import droniou2014 as E
from seqbook.nn.gated import GatedNet
from seqbook.tasks import digits as dg


@pytest.fixture(scope="module")
def quick():
    return E.run("quick", seed=0, progress=False)


def test_run_returns_the_declared_metrics_and_claims(quick):
    check_declared(E, quick)
    m = quick.metrics
    assert 0.0 <= m["digit_recognition_rate"] <= 1.0
    for k in ("mean_shape_error", "memory_ablation_shape_error", "rotation_seen_error",
              "rotation_unseen_error", "lasa_shape_error"):  # fmt: skip
        assert np.isfinite(m[k]) and m[k] > 0
    a = quick.arrays
    assert a["fan_runs"].shape[:2] == (9, 10) and a["fan_seen"].sum() == 5
    assert sorted(quick.models) == ["ablation", "lasa", "repertoire", "rotation"]
    assert np.all(quick.models["ablation"].forward(a["demo_x"][:2, :20])["m"] == 0.0)
    assert quick.models["rotation"].n_a == 12 and quick.models["lasa"].n_x == 2


def test_the_book_network_has_table_one_sizes_except_the_factors():
    n_xi, n_fma, n_g, n_fg, n_xt = E.SETTINGS["paper"]["sizes"]
    assert (n_xi, n_fma, n_g, n_fg, n_xt) == (100, 1000, 100, 100, 100)
    assert E.SETTINGS["paper"]["n_per_digit"] == 76
    assert E.SETTINGS["book"]["sizes"][0] == 100
    # the measured fix of the under-fitted one-step map: book fine-tuning decays its rate
    # (the paper's scale keeps the paper's constant rate)
    assert E.SETTINGS["book"]["lr_end"] < E.SETTINGS["book"]["lr"]
    assert E.SETTINGS["paper"]["lr_end"] is None


def test_rotation_data_and_code():
    d, codes, angles = E.rotation_data(0)
    assert d.x.shape[0] == 50 and codes.shape == (50, 12)
    np.testing.assert_allclose(E.rotation_code(0.0), [1.0, 0.5])
    np.testing.assert_allclose(E.rotation_code(np.pi / 2), [0.5, 1.0])
    # row 20 + i is digit i unrotated; row i is the same sample turned by -π/2
    i = 3
    n = d.lengths[i]
    np.testing.assert_allclose(d.x[i, :n, 0], d.x[20 + i, :n, 1], atol=1e-12)
    assert angles[i] == -np.pi / 2 and np.argmax(codes[i, :10]) == i


def test_noisy_generation_follows_eq_17():
    """With a network of zero velocity the pen moves only by the command noise × delay."""
    net = GatedNet(3, 10, n_xi=4, n_fma=4, n_g=4, n_fg=4, n_xt=4, codes=np.eye(10))
    net.params["W_out"][:] = 0.0
    net.params["b_out"][:] = 0.0
    rng = np.random.default_rng(0)
    g = E.generate_noisy(net, np.eye(10), 400, rng)
    steps = np.diff(g, axis=1)
    # E|Δx| per axis = 0.001 * E[η] * E|ν| ≈ 0.001 * 10 * 0.0025 * sqrt(2/π)
    expect = 0.001 * 10 * 0.0025 * np.sqrt(2 / np.pi)
    assert np.abs(steps).mean() == pytest.approx(expect, rel=0.05)
    clean = E.generate_noisy(net, np.eye(10), 50, rng, delay_lambda=None)
    assert np.all(clean == 0.0)


def test_the_recognition_judge_fails_a_network_that_writes_the_wrong_digit():
    """Templates of the demonstrations recognise the demonstrations and refuse swapped ones."""
    d = dg.digit_demos(4, rng=np.random.default_rng(0))
    clf = TemplateClassifier(E.N_RESAMPLE, arc_dims=(0, 1)).fit(
        [p[:, :2] for p in d.paths()], d.labels
    )
    new = dg.digit_demos(2, rng=np.random.default_rng(9))
    assert clf.score([p[:, :2] for p in new.paths()], new.labels) >= 0.9
    assert clf.score([p[:, :2] for p in new.paths()], (new.labels + 1) % 10) < 0.2


def test_shape_error_is_in_cm_and_zero_for_the_template():
    d = dg.digit_demos(3, digits=[2, 5], rng=np.random.default_rng(0))
    cls = (d.labels == 5).astype(int)
    tmpl = E.mean_templates(d.paths(), cls, 2)
    err = E.shape_errors(d.paths(), tmpl[cls])
    assert np.all(err > 0.05) and np.all(err < 2.0)  # a few mm from the class mean
    one = E.mean_templates(d.paths()[:1], [0], 1)  # the template of a single path: itself
    assert E.shape_errors(d.paths()[:1], one)[0] < 1e-9
    shifted = [p + [0.01, 0.0, 0.0] for p in d.paths()]
    assert E.shape_errors(shifted, tmpl[cls]).mean() > 0.6  # a 1 cm offset counts ~1 cm


def test_claims_follow_their_criteria(quick):
    res = E.Result()
    res.metrics = dict(quick.metrics)
    res.metrics.update(mean_shape_error=1.0, memory_ablation_shape_error=1.1,
                       rotation_seen_error=1.0, rotation_unseen_error=2.5,
                       digit_recognition_rate=0.95, lasa_shape_error=0.5)  # fmt: skip
    E._add_claims(res)
    assert res.claim("digits_recognised")["holds"] is True
    assert res.claim("memory_needed")["holds"] is False  # 1.1 < 1.2 × 1.0
    assert res.claim("rotation_interpolates")["holds"] is False  # 2.5 > 2 × 1.0
    assert res.claim("lasa_learned")["holds"] is True


def test_broken_ingredients_break_the_headline_claims(quick):
    """A network that does not move fails recognition; an 'ablation' that keeps the same
    network (nothing removed) is not measurably worse."""
    d = dg.digit_demos(2, rng=np.random.default_rng(0))
    paths = d.paths()
    clf = TemplateClassifier(E.N_RESAMPLE, arc_dims=(0, 1)).fit([p[:, :2] for p in paths], d.labels)
    tmpl = E.mean_templates(paths, d.labels, 10)
    still = GatedNet(3, 10, n_xi=4, n_fma=4, n_g=4, n_fg=4, n_xt=4, codes=np.eye(10))
    still.params["W_out"][:] = 0.0  # commands no velocity: only the noise moves the pen
    rng = np.random.default_rng(0)
    s = E.score_repertoire(still, d, clf, tmpl, 2, rng)
    same = E.score_repertoire(still, d, clf, tmpl, 2, np.random.default_rng(0))
    res = E.Result()
    res.metrics = dict(quick.metrics)
    res.metrics.update(
        digit_recognition_rate=s["rate"],
        mean_shape_error=float(s["errors"].mean()),
        memory_ablation_shape_error=float(same["errors"].mean()),
    )
    E._add_claims(res)
    assert s["rate"] <= 0.3
    assert res.claim("digits_recognised")["holds"] is False
    assert res.claim("memory_needed")["holds"] is False
