"""The Araújo & Barreto (2002) experiment at quick scale, and its PUMA 560 data."""

from __future__ import annotations

import numpy as np
import pytest

import seqbook.experiments as E
from seqbook.robots import puma560 as pm
from seqbook.tasks import araujo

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
    assert len(op) == 3
    for j, o in enumerate(op):
        assert o.states.shape == (10, 15)
        np.testing.assert_array_equal(o.states[-1], op[0].states[-1])
        # states are consistent with the arm: p = fkine(θ), τ = gravity load
        np.testing.assert_allclose(o.p, pm.fkine(o.q)[:, :3, 3], atol=1e-12)
        np.testing.assert_allclose(o.tau, pm.gravload(o.q), atol=1e-10)
        np.testing.assert_allclose(o.p[0], araujo.OPEN_VIA[j][0], atol=1e-9)
    np.testing.assert_allclose(op[0].p[-1], araujo.OPEN_TARGET, atol=1e-9)


@pytest.mark.parametrize("n", [25, 49, 97])
def test_figure_eight_has_one_repeated_state(n):
    f = araujo.figure_eight(n)
    assert f.states.shape == (n, 15) and f.closed
    np.testing.assert_array_equal(f.states[-1], f.states[0])
    pairs = araujo.repeated_states(f.states, tol=1e-8)
    assert pairs == [((n - 1) // 4, 3 * (n - 1) // 4)]
    i, j = pairs[0]
    # the crossing is the centre of the eight
    np.testing.assert_allclose(f.p[i], araujo.FIG8_CENTER, atol=1e-12)
    # with dynamic torques the two passes differ in torque: no repeated state
    fd = araujo.figure_eight(n, torque="dynamic")
    assert araujo.repeated_states(fd.states, tol=1e-6) == []
    assert np.abs(fd.tau[i] - fd.tau[j]).max() > 1e-3


def test_bad_input():
    with pytest.raises(ValueError, match="torque"):
        araujo.figure_eight(49, torque="static")
    with pytest.raises(ValueError, match="n_states"):
        araujo.figure_eight(3)
    with pytest.raises(ValueError, match="reachable"):
        araujo.solve_path(np.array([[3.0, 0.0, 0.5]]))
    with pytest.raises(ValueError, match="scale"):
        E.run("araujo2002", "huge", progress=False)
