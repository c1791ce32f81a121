"""The chapter-04 experiment at quick scale: metric names, finiteness, and what holds at quick."""

import math

import numpy as np
import pytest

from seqbook import experiments
from seqbook.experiments import attractors_chaos as AC

EXPECTED_METRICS = {
    "pitchfork_w",
    "pitchfork_is_branch_point",
    "branch_by_initial_sign",
    "r1",
    "r2",
    "r3",
    "r4",
    "r5",
    "feigenbaum_delta",
    "lyapunov_r4",
    "lyapunov_r4_std",
    "lyapunov_agreement_median",
    "lyapunov_agreement_max",
    "lyapunov_curves_finite",
    "ctrnn_lambda1",
    "ctrnn_lambda2",
    "ctrnn_lambda3",
    "ctrnn_lambda4",
    "ctrnn_mle",
    "ctrnn_mle_std",
    "ctrnn_mle_half_dt",
    "ctrnn_spectrum_sum",
    "ctrnn_mean_divergence",
    "ctrnn_kaplan_yorke",
    "ctrnn_spectrum_finite",
    "subnet_exponents_finite",
    "entropy_rate_r4",
    "entropy_rate_r3_5",
    "ctrnn_cell_transitions",
    "n_lyapunov_steps",
    "n_spectrum_steps",
    "n_mle_samples",
    "n_mle_steps",
    "n_symbols",
} | {
    f"subnet_{m}_{p}_{s}"
    for m in ("projection", "conditional")
    for p in ("slow", "fast")
    for s in ("mean", "fraction_positive")
}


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
    assert set(m) == EXPECTED_METRICS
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
    assert len(json_d["claims"]) == len(quick.claims) == 11


def test_array_shapes(quick):
    a, m = quick.arrays, quick.metrics
    assert a["ctrnn_orbit"].shape == (10000, 2, 4)
    assert a["ctrnn_spectrum"].shape == (4, 4)
    assert a["lyap_r"].shape == a["lyap_benettin"].shape == a["lyap_derivative"].shape == (240,)
    assert a["goal_traj"].shape == (80, 24)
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
    assert m["branch_by_initial_sign"] == 1.0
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
    holds = {c["claim"]: c["holds"] for c in quick.claims}
    failing = [k for k, v in holds.items() if not v]
    # the projection reading cannot give Tani's sign pattern on a two-way coupled network
    assert len(failing) == 1 and "projection reading" in failing[0]
    for c in quick.claims:
        assert set(c) == {"claim", "paper", "ours", "holds"}


def test_same_seed_same_numbers(quick):
    again = AC.run("quick", seed=0, progress=False)
    assert again.metrics == quick.metrics


def test_bad_scale():
    with pytest.raises(ValueError, match="scale"):
        AC.run("huge", progress=False)


def test_period_doubling_points_bad_k():
    with pytest.raises(ValueError, match="k_max"):
        AC.period_doubling_points(1)
