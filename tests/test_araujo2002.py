"""The Araújo & Barreto (2002) experiment at quick scale, and its PUMA 560 data."""

from __future__ import annotations

import numpy as np
import pytest

import seqbook.experiments as E
from seqbook import config
from seqbook.experiments import Result
from seqbook.experiments import araujo2002 as A
from seqbook.robots import puma560 as pm
from seqbook.selforg import continuation, recall, trajectory_mse
from seqbook.tasks import araujo, arm


@pytest.fixture(scope="module")
def result():
    return E.run("araujo2002", "quick", seed=0, progress=False)


def test_registered():
    assert "araujo2002" in E.EXPERIMENTS
    assert E.get("araujo2002").DESCRIPTION


def test_run_returns_exactly_the_declared_metrics_and_claims(result):
    E.check_declared(A, result)
    for c in result.claims:
        assert c["source"].startswith("Araújo & Barreto 2002, §"), c["id"]


def test_key_facts(result):
    m = result.metrics
    assert m["open_neurons_used"] == 28
    assert m["open_recall_mse"] < 1e-20
    assert m["fig8_crossing_resolved"] is True
    faults = [m["fig8_recall_mse"], m["fig8_mse_5_of_49_dead"], m["fig8_mse_first_winners_dead"],
              m["fig8_mse_second_winners_dead"]]  # fmt: skip
    assert np.all(np.diff(faults) > 0), faults
    assert faults[-1] < 1e-3  # the third winners still recall the eight (within ~3 cm RMS)
    assert np.all(np.diff(m["fault_joint_mse"]) > 0) and np.all(np.diff(m["fault_torque_mse"]) > 0)
    assert m["fault_order_seed_fraction"]["context"] >= 0.8
    assert m["ik_mapping_joint_error"] < 1e-20
    assert m["bptt_rnn_final_mse"] <= 1.05 * m["bptt_rnn_target_mse"]
    for cid in ("open_neurons", "open_exact", "incremental", "crossing", "depth0_fails",
                "fault_order", "fault_joints_torques", "ik_mapping", "midway"):  # fmt: skip
        assert result.claim(cid)["holds"], result.claim(cid)
    assert result.to_json_dict()["metrics"]["open_neurons_used"] == 28


def test_midway_same_window_for_both_networks(result):
    m = result.metrics
    # the network continues the stored trajectories exactly from state 4 with states 1-3 as past
    np.testing.assert_allclose(
        result.arrays["selforg_midway"][:, 1:, :3], result.arrays["open_desired"][:, 5:, :3],
        atol=1e-12,
    )  # fmt: skip
    assert m["selforg_midway_recall_mse"] < 1e-20
    # the RNN, given the same window, still misses by more than 1 cm RMS; the window helps it
    assert m["bptt_rnn_midway_recall_mse"] > 1e-4
    assert m["bptt_rnn_midway_recall_mse"] < m["bptt_rnn_midway_no_window_mse"]
    mid = result.arrays["bptt_midway"]
    want = result.arrays["open_desired"][:, 5:, :3]
    assert np.mean(np.sum((mid[..., :3] - want) ** 2, -1)) == pytest.approx(
        m["bptt_rnn_midway_recall_mse"], rel=1e-12
    )


def test_noise_table_is_the_recall_it_says(result):
    m = result.metrics
    t = m["noise_mse_table"]
    mse = np.asarray(t["mse"])
    assert mse.shape == (3, 5, len(t["sigma2"])) and t["sigma2"][0] == 0.0
    # at σ² = 0 the entry is the noise-free recall of one lap (with the same network)
    seeds = config.spawn_seeds(0, 15)
    for i, n in enumerate(t["n_states"]):
        for k, K in enumerate(t["K"]):
            x = araujo.figure_eight(n).states()
            net = A.make_net(K * n + 10, K, seeds[i * 5 + k])
            net.learn(x, closed=True)
            r = recall(net, x[0], n - 1, plant=A.puma_plant, **A.NOISE_RECALL)
            want = trajectory_mse(r.states[1:, :3], continuation(x, 0, n - 1, True)[:, :3])
            assert mse[i, k, 0] == pytest.approx(want, rel=1e-9, abs=1e-30)
    # noise raises the error of high K by orders of magnitude; the slopes say the same
    assert mse[1, 2:, -1].mean() > 100 * mse[1, 2:, 0].mean()
    sl = m["noise_slope_by_K"]
    assert set(sl) == {1, 2, 3, 4, 5}
    slope, _ = A.line_fit(t["sigma2"], mse[1, 4])
    assert sl[5] == pytest.approx(slope) and sl[5] > 0
    assert list(m["fig10_k_pattern"]) == [25, 49, 97]
    np.testing.assert_allclose(m["fig10_k_pattern"][97], mse[2].mean(axis=1))


def test_line_fit():
    s, r2 = A.line_fit([0.0, 1.0, 2.0], [1.0, 3.0, 5.0])
    assert s == pytest.approx(2.0) and r2 == pytest.approx(1.0)
    s, r2 = A.line_fit([0.0, 1.0, 2.0], [1.0, 1.0, 1.0])
    assert s == 0.0 and np.isnan(r2)


# ------------------------------------------------------------------ broken ingredients
def test_depth_zero_breaks_the_crossing():
    assert A.crossing_check(0)["resolved"]
    broken = A.crossing_check(0, depth=0)
    assert not broken["resolved"] and broken["mse"] > 1e-3


def test_k1_breaks_the_fault_ordering():
    good = A.fault_seed(0, rules=("context",))["context"]["p"]
    assert np.all(np.diff(good) > 0)
    bad = A.fault_seed(0, K=1, rules=("context",))["context"]["p"]
    assert not np.all(np.diff(bad) > 0), bad  # no second winners: nothing takes over


def test_radius_zero_is_the_sensory_rule_and_breaks_the_fault_ordering(result):
    sweep = result.metrics["context_radius_sweep"]
    assert sweep["0.0"] == pytest.approx(result.metrics["fig8_faults_sensory_recognition"])
    assert not np.all(np.diff(sweep["0.0"]) > 0)
    assert np.all(np.diff(sweep["0.1"]) > 0)


def test_no_exclusion_breaks_incremental_learning():
    good = A.incremental_learning(0)
    assert max(good["after"]) < 1e-20 and good["weights_change"] == 0.0
    # without the stored neurons' responsibilities the new trajectory takes them over
    with pytest.warns(RuntimeWarning, match=r"items overwrote neurons"):
        bad = A.incremental_learning(0, forget_responsibility=True)
    assert max(bad["before"]) < 1e-20
    assert bad["weights_change"] > 0.01 and max(bad["after"]) > 1e-6


def test_noise_off_breaks_the_noise_claims(monkeypatch):
    monkeypatch.setattr(A, "noisy_sensor", lambda s2, span, rng: lambda x: x)
    res = Result()
    cfg = dict(A.settings("quick"), trials=2)
    A._noise_part(res, cfg, 0, False, {"jobs": 1, "scheduler": None, "cache_dir": None})
    m = res.metrics
    assert all(v == 0.0 for v in m["noise_slope_by_K"].values())
    assert not A.k_pattern_holds(m["noise_slope_by_K"])
    assert not A.k_pattern_holds(m["noise_slope_by_states_and_K"][25])
    assert all(np.isnan(v) for v in m["noise_linearity_r2_by_K"].values())


def test_open_trajectories_share_final_state():
    op = araujo.open_trajectories()
    assert [o.name for o in op] == ["open 1", "open 2", "open 3"]
    for j, o in enumerate(op):
        assert isinstance(o, arm.ArmTrajectory) and not o.closed
        assert o.states().shape == (10, 15)
        np.testing.assert_array_equal(o.states()[-1], op[0].states()[-1])
        # states are consistent with the arm: p = fkine(θ), τ = gravity load
        np.testing.assert_allclose(o.p, pm.fkine(o.q)[:, :3, 3], atol=1e-12)
        np.testing.assert_allclose(o.tau, pm.gravload(o.q), atol=1e-10)
        np.testing.assert_allclose(o.p[0], araujo.OPEN_VIA[j][0], atol=1e-9)
        # the hand keeps the orientation of qn, and the path is continuous (one IK branch)
        R = pm.fkine(o.q)[:, :3, :3]
        np.testing.assert_allclose(R, np.broadcast_to(araujo.HAND_R, R.shape), atol=1e-10)
        assert np.abs(np.diff(o.q, axis=0)).max() < 0.5
    np.testing.assert_allclose(op[0].p[-1], araujo.OPEN_TARGET, atol=1e-9)
    # dynamic torques: the full inverse dynamics at the same postures, rest at both ends
    dyn = araujo.open_trajectories(torque="dynamic")
    for o, d in zip(op, dyn):
        np.testing.assert_array_equal(d.q, o.q)
        np.testing.assert_allclose(d.tau, pm.rne(d.q, d.qd, d.qdd), atol=1e-12)
        np.testing.assert_allclose(d.qd[[0, -1]], 0.0, atol=1e-9)
        assert np.abs(d.tau - o.tau).max() > 1.0


@pytest.mark.parametrize("n", [25, 49, 97])
def test_figure_eight_has_one_repeated_state(n):
    f = araujo.figure_eight(n)
    assert f.states().shape == (n, 15) and f.closed
    np.testing.assert_array_equal(f.states()[-1], f.states()[0])
    pairs = araujo.repeated_states(f.states(), tol=1e-8)
    assert pairs == [((n - 1) // 4, 3 * (n - 1) // 4)]
    assert list(pairs[0]) == arm.lissajous_crossing_steps(n, araujo.FIG8_PHASE0).tolist()
    i, j = pairs[0]
    # the crossing is the centre of the eight
    np.testing.assert_allclose(f.p[i], araujo.FIG8_CENTER, atol=1e-12)
    # with dynamic torques the two passes differ in torque: no repeated state
    fd = araujo.figure_eight(n, torque="dynamic")
    assert araujo.repeated_states(fd.states(), tol=1e-6) == []
    assert np.abs(fd.tau[i] - fd.tau[j]).max() > 1e-3


def test_figure_eight_lies_in_the_vertical_plane():
    f = araujo.figure_eight(49)
    c, A, B = araujo.FIG8_CENTER, araujo.FIG8_A, araujo.FIG8_B
    np.testing.assert_allclose(f.p[:, 0], c[0], atol=1e-10)  # the plane x = 0.55
    np.testing.assert_allclose(f.p[:, 1].max() - f.p[:, 1].min(), 2 * A, atol=1e-10)
    dy, dz = f.p[:, 1] - c[1], f.p[:, 2] - c[2]
    # y − c = A sin φ, z − c = B sin 2φ: on the curve z² = 4 (B/A)² y² (1 − y²/A²)
    np.testing.assert_allclose(dz**2, 4 * (B / A) ** 2 * dy**2 * (1 - dy**2 / A**2), atol=1e-10)
    # starts at the tip of a lobe (φ0 = π/2), a quarter lap from the crossing
    np.testing.assert_allclose(f.p[0], c + [0.0, A, 0.0], atol=1e-10)
    np.testing.assert_allclose(f.t[[0, -1]], [0.0, 4.0])


def test_bad_input():
    with pytest.raises(ValueError, match="torque"):
        araujo.figure_eight(49, torque="static")
    with pytest.raises(ValueError, match="torque"):
        araujo.open_trajectories(torque="static")
    with pytest.raises(ValueError, match="n_states"):
        araujo.figure_eight(3)
    with pytest.raises(ValueError, match="n_states"):
        araujo.open_trajectories(1)
    with pytest.raises(ValueError, match="reachable"):
        arm.ik_path(np.array([[3.0, 0.0, 0.5]]), R=araujo.HAND_R)
    with pytest.raises(ValueError, match="scale"):
        E.run("araujo2002", "huge", progress=False)


def test_sweeps_give_the_same_numbers_on_two_workers():
    tasks = [{"n_states": 25, "K": K, "sigma2": [0.0, 1e-3], "trials": 2, "seed": s}
             for K, s in ((2, 11), (4, 12))]  # fmt: skip
    from seqbook.parallel import sweep

    one = sweep(A.noise_curve, tasks, n_jobs=1)
    two = sweep(A.noise_curve, tasks, n_jobs=2)
    assert one == two
    assert one[0] == A.noise_curve(**tasks[0])
