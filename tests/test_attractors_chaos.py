"""The chapter-04 experiment at quick scale: metric names, finiteness, and what holds at quick."""

import math

import numpy as np
import pytest

from seqbook import experiments
from seqbook.experiments import attractors_chaos as AC


@pytest.fixture(scope="module")
def quick():
    return experiments.run("attractors_chaos", scale="quick", seed=0, progress=False)


def test_registered():
    names = experiments.EXPERIMENTS
    assert "attractors_chaos" in names
    assert experiments.get("attractors_chaos") is AC
    assert isinstance(AC.DESCRIPTION, str) and "\n" not in AC.DESCRIPTION


def test_metric_names_and_finiteness(quick):
    m = quick.metrics
    experiments.check_declared(AC, quick)
    assert len(AC.METRICS) == len(set(AC.METRICS)) == len(m)
    for k, v in m.items():
        assert isinstance(v, (bool, int, float)), (k, type(v))
        if isinstance(v, float):
            assert math.isfinite(v), k
    assert m["lyapunov_curves_finite"] and m["ctrnn_spectrum_finite"]
    assert m["subnet_exponents_finite"]
    for k, v in quick.arrays.items():
        if np.issubdtype(np.asarray(v).dtype, np.floating):
            assert np.all(np.isfinite(v)), k
    json_d = quick.to_json_dict()
    assert len(json_d["claims"]) == len(quick.claims) == len(AC.CLAIMS) == 13


def test_array_shapes(quick):
    a, m = quick.arrays, quick.metrics
    assert a["ctrnn_orbit"].shape == (10000, 2, 4)
    assert a["ctrnn_spectrum"].shape == (4, 4)
    assert a["lyap_r"].shape == a["lyap_benettin"].shape == a["lyap_derivative"].shape == (240,)
    assert a["goal_traj"].shape == a["goal_traj_short"].shape == (80, 48)
    assert a["symbols_r4"].shape == (m["n_symbols"],)
    for meth in ("projection", "conditional"):
        for part in ("slow", "fast"):
            h = a[f"subnet_{meth}_{part}_history"]
            assert h.shape == (m["n_mle_steps"] // 10, m["n_mle_samples"])
            # the last running estimate is the reported exponent
            np.testing.assert_allclose(h[-1], a[f"subnet_{meth}_{part}_exponents"])


def test_facts_at_quick(quick):
    m = quick.metrics
    # pitchfork and branch choice (exact at every scale)
    assert m["pitchfork_is_branch_point"] and abs(m["pitchfork_w"] - 1) < 1e-6
    assert m["branch_by_context"] == 1.0 and m["branch_context_disagrees"] > 0.25
    # without the context the start's sign decides (the map is odd), and the context is at chance
    assert m["branch_by_x0_uncoupled"] == 1.0
    assert abs(m["branch_by_context_uncoupled"] - (1 - m["branch_context_disagrees"])) < 1e-12
    # period doubling: known points and Feigenbaum's delta
    assert abs(m["r1"] - 3) < 1e-6 and abs(m["r2"] - 1 - math.sqrt(6)) < 1e-6
    for k, ref in zip(("r3", "r4", "r5"), AC.R_KNOWN[2:]):
        assert abs(m[k] - ref) < 1e-6, k
    assert abs(m["feigenbaum_delta"] - 4.669) < 0.1
    # lambda(4) = ln 2; the two estimates agree along r
    assert abs(m["lyapunov_r4"] - math.log(2)) < 0.01 * math.log(2)
    assert m["lyapunov_agreement_median"] < 1e-4
    # CTRNN: chaotic flow with a zero exponent; QR and Benettin agree; volume contraction
    assert m["ctrnn_lambda1"] > 0.1 and abs(m["ctrnn_lambda2"]) < 0.02
    assert m["ctrnn_lambda3"] < 0 and m["ctrnn_lambda4"] < m["ctrnn_lambda3"]
    assert abs(m["ctrnn_lambda1"] - m["ctrnn_mle"]) < 0.02
    assert abs(m["ctrnn_spectrum_sum"] - m["ctrnn_mean_divergence"]) < 0.05
    # subnetwork: projection gives one global exponent, conditional tells the levels apart
    ps, pf = m["subnet_projection_slow_mean"], m["subnet_projection_fast_mean"]
    assert ps > 0 and pf > 0 and abs(ps - pf) < 0.05 * ps
    assert m["subnet_conditional_slow_mean"] > 0
    assert m["subnet_conditional_fast_mean"] < 0
    assert m["subnet_conditional_fast_fraction_positive"] == 0
    # symbolic dynamics: entropy rate ~ ln 2 at r = 4, ~ 0 on the period-4 orbit
    assert abs(m["entropy_rate_r4"] - math.log(2)) < 0.02
    assert abs(m["entropy_rate_r3_5"]) < 1e-6


def test_claims(quick):
    failing = [c["id"] for c in quick.claims if not c["holds"]]
    # the projection reading cannot give Tani's sign pattern on a two-way coupled network
    assert failing == ["subnet_projection_signs"]
    for c in quick.claims:
        assert set(c) == set(experiments.CLAIM_KEYS)
        assert c["source"] and c["criterion"]
    assert quick.claim("branch_by_context")["holds"]


# ------------------------------------------------------------- each headline claim can fail
def _claims_with(quick, **changes):
    """The claims decided from the quick metrics with some replaced (a broken ingredient)."""
    res = experiments.Result()
    res.metrics.update(quick.metrics)
    res.metrics.update(changes)
    AC._add_claims(res)
    return res


def test_pitchfork_claim_fails_when_the_symmetry_is_broken(quick):
    m, _ = AC.pitchfork(np.linspace(0.2, 2.0, 91), F=lambda x, w: np.tanh(w * x) + 0.05)
    assert not m["pitchfork_is_branch_point"]
    assert not _claims_with(quick, **m).claim("pitchfork_at_w1")["holds"]


def test_branch_claim_fails_without_the_context_or_with_a_fading_one(quick):
    rng = np.random.default_rng(0)
    x0, c0 = rng.uniform(-0.3, 0.3, 48), rng.choice([-1.0, 1.0], 48) * rng.uniform(0.3, 1, 48)
    w_t = np.linspace(0.5, 2.0, 80)
    for kw in ({"coupling": 0.0}, {"tau_c": AC.CONTEXT_TAU_SHORT}):
        traj = AC.goal_branching(x0, c0, w_t, **kw)
        frac = float(np.mean(np.sign(traj[-1]) == np.sign(c0)))
        assert not _claims_with(quick, branch_by_context=frac).claim("branch_by_context")["holds"]
    # nor can it hold when every start already has the context's sign (nothing to decide)
    c = _claims_with(quick, branch_context_disagrees=0.0).claim("branch_by_context")
    assert not c["holds"]
    # and the fading claim fails when the context outlasts the approach
    slow = AC.goal_branching(x0, c0, w_t, tau_c=AC.CONTEXT_TAU)
    frac = float(np.mean(np.sign(slow[-1]) == np.sign(c0)))
    claim = _claims_with(quick, branch_by_context_short_tau=frac).claim("fading_context_loses_goal")
    assert frac == 1.0 and not claim["holds"]


def test_feigenbaum_claim_fails_with_the_early_estimate(quick):
    r = np.asarray(AC.R_KNOWN)
    early = (r[1] - r[0]) / (r[2] - r[1])  # delta from r1, r2, r3: 4.75
    assert not _claims_with(quick, feigenbaum_delta=early).claim("feigenbaum_delta")["holds"]
    assert not _claims_with(quick, r4=AC.R_KNOWN[3] + 1e-5).claim("feigenbaum_delta")["holds"]


def test_lyapunov_and_entropy_claims_fail_off_r4(quick):
    from seqbook.dynamics import max_lyapunov
    from seqbook.dynamics import systems as S

    lam = float(max_lyapunov(S.logistic(3.9).step, [[0.3]], steps=20000, transient=100).mean())
    assert not _claims_with(quick, lyapunov_r4=lam).claim("lyapunov_r4_ln2")["holds"]
    h = quick.metrics["entropy_rate_r3_5"]  # the period-4 orbit carries no information
    assert not _claims_with(quick, entropy_rate_r4=h).claim("entropy_rate_pesin")["holds"]


def test_chaos_claim_fails_for_weaker_weights(quick):
    from seqbook.dynamics import systems as S

    rng = np.random.default_rng(1)
    cl = S.chaotic_ctrnn(dt=0.02, W=0.6 * S.CHAOTIC_W)
    spec = AC.lyapunov_spectrum(
        cl.step, cl.jacobian, rng.standard_normal((2, 4)), steps=20000, transient=2000, dt=0.02
    ).mean(axis=0)
    changes = {f"ctrnn_lambda{i + 1}": float(v) for i, v in enumerate(spec)}
    assert not _claims_with(quick, **changes).claim("ctrnn_chaos")["holds"]


def test_conditional_claim_fails_when_the_slow_core_is_not_chaotic(quick):
    from seqbook.dynamics import systems as S

    m, _ = AC.subnetwork_mle(4, 6000, seed=0, core=0.5 * S.CHAOTIC_W)
    assert m["subnet_conditional_slow_mean"] < 0
    assert not _claims_with(quick, **m).claim("subnet_conditional_signs")["holds"]


def test_goal_branching_refuses_bad_input():
    with pytest.raises(ValueError, match="same length"):
        AC.goal_branching(np.zeros(3), np.zeros(4), np.ones(5))
    with pytest.raises(ValueError, match="tau_c"):
        AC.goal_branching(np.zeros(3), np.zeros(3), np.ones(5), tau_c=0.5)


def test_same_seed_same_numbers(quick):
    again = AC.run("quick", seed=0, progress=False)
    assert again.metrics == quick.metrics


def test_bad_scale():
    with pytest.raises(ValueError, match="scale"):
        AC.run("huge", progress=False)


def test_period_doubling_points_bad_k():
    with pytest.raises(ValueError, match="k_max"):
        AC.period_doubling_points(1)


def test_kaplan_yorke_dimension_known_answers():
    # Lorenz attractor exponents (Sprott 2003): 0.9056, 0, -14.5723 -> 2.0621
    assert AC.kaplan_yorke_dimension([0.9056, 0.0, -14.5723]) == pytest.approx(2.0621, abs=1e-4)
    assert AC.kaplan_yorke_dimension([-0.1, -0.5]) == 0.0  # a stable fixed point
    assert AC.kaplan_yorke_dimension([0.0, -1.0]) == 1.0  # a limit cycle
    assert AC.kaplan_yorke_dimension([0.3, 0.1]) == 2.0  # expanding in every direction
