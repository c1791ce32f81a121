"""The Araújo & Barreto (2002) experiment at quick scale, and its PUMA 560 data."""

from __future__ import annotations

import numpy as np
import pytest

import seqbook.experiments as E
from seqbook.robots import puma560 as pm
from seqbook.tasks import araujo, arm

METRICS = (
    "open_neurons_used", "open_recall_mse", "fig8_recall_mse", "fig8_mse_5_of_49_dead",
    "fig8_mse_first_winners_dead", "fig8_mse_second_winners_dead", "fig8_crossing_resolved",
    "noise_mse_table", "ik_mapping_joint_error", "train_seconds", "bptt_rnn_seconds",
    "bptt_rnn_final_mse", "bptt_rnn_midway_recall_mse", "selforg_midway_recall_mse",
)  # fmt: skip


@pytest.fixture(scope="module")
def result():
    return E.run("araujo2002", "quick", seed=0, progress=False)


def test_registered():
    assert "araujo2002" in E.EXPERIMENTS
    assert E.get("araujo2002").DESCRIPTION


def test_metric_names_and_key_facts(result):
    m = result.metrics
    for name in METRICS:
        assert name in m, name
    assert m["open_neurons_used"] == 28
    assert m["open_recall_mse"] < 1e-20
    assert m["fig8_crossing_resolved"] is True
    faults = [m["fig8_recall_mse"], m["fig8_mse_5_of_49_dead"], m["fig8_mse_first_winners_dead"],
              m["fig8_mse_second_winners_dead"]]  # fmt: skip
    assert np.all(np.diff(faults) > 0), faults
    assert faults[-1] < 1e-3  # the third winners still recall the eight (within ~3 cm RMS)
    assert m["selforg_midway_recall_mse"] < 1e-20
    assert m["bptt_rnn_midway_recall_mse"] > 1e-4
    assert m["ik_mapping_joint_error"] < 1e-20
    assert m["bptt_rnn_final_mse"] <= 1.05 * m["bptt_rnn_target_mse"]
    t = m["noise_mse_table"]
    mse = np.asarray(t["mse"])
    assert mse.shape == (3, 5, len(t["sigma2"]))
    assert np.all(np.isfinite(mse)) and np.all(mse >= 0)
    assert np.asarray(t["curve_mean"]).shape == (3, 5)
    assert [c["holds"] for c in result.claims][:3] == [True, True, True]
    assert result.to_json_dict()["metrics"]["open_neurons_used"] == 28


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
