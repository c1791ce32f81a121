"""seqbook.nn.experts: the gated CTRNN experts and the two-level hierarchy (chapter 06)."""

from __future__ import annotations

import numpy as np
import pytest

import seqbook.nn as nn
from seqbook.nn.contract import RecurrentModel, satisfies_contract
from seqbook.nn.experts import (
    ExpertHierarchy,
    GatedExperts,
    decode_errors,
    encode_errors,
    gate_entropy,
    gates_from_errors,
    windowed_errors,
)


def experts(E=4, H=5, n=3, window=3, sigma2=0.01, seed=0):
    return GatedExperts(
        n, H, n, n_experts=E, window=window, sigma2=sigma2, rng=np.random.default_rng(seed)
    )


def data(B=2, T=9, n=3, seed=1):
    return np.random.default_rng(seed).uniform(0.2, 0.8, (B, T + 1, n))


def hierarchy(seed=0):
    low = GatedExperts(
        10, 4, 10, n_experts=3, window=2, sigma2=0.01, rng=np.random.default_rng(seed)
    )
    return ExpertHierarchy(low, n_higher=6, n_task=3, rng=np.random.default_rng(seed + 1))


# ----------------------------------------------------------------------------- gradients
@pytest.mark.parametrize("window", [1, 3, 20])
def test_lower_gradient_equals_finite_differences(window):
    m = experts(window=window)
    b = nn.next_step_batch(data())
    rep = nn.gradcheck(
        lambda p: m.loss_and_grad(b), m.params, np.random.default_rng(0), n_entries=12
    )
    assert nn.worst(rep) < 1e-6, nn.format_report(rep)


def test_lower_gradient_with_mask_and_step_weights():
    m = experts()
    x = data()
    b = nn.Batch(
        x[:, :-1],
        x[:, 1:],
        mask=np.array([[1] * 9, [1] * 6 + [0] * 3]),
        weights=np.random.default_rng(2).uniform(0, 2, (2, 9)),
    )
    rep = nn.gradcheck(
        lambda p: m.loss_and_grad(b), m.params, np.random.default_rng(0), n_entries=12
    )
    assert nn.worst(rep) < 1e-6, nn.format_report(rep)
    assert np.isclose(m.loss(b), m.loss_and_grad(b)[0], rtol=1e-12)


def test_gradient_is_gate_weighted_bptt():
    """With the gates held at their values, the gate-weighted MSE has the same gradient."""
    m = experts(window=1, sigma2=0.02)
    x = data()
    b = nn.next_step_batch(x)
    g0 = m.forward(x[:, :-1], targets=x[:, 1:])["gates"]  # (B, T, E)
    _, grads = m.loss_and_grad(b)

    def frozen(params):
        out = m.forward(x[:, :-1], gates=np.full_like(g0, 1 / m.E))
        e = ((out["y_experts"] - x[:, 1:, None]) ** 2).mean(-1)  # (B, T, E)
        return float((g0 * e).sum(-1).mean()), grads

    rep = nn.gradcheck(frozen, m.params, np.random.default_rng(3), n_entries=10)
    assert nn.worst(rep) < 1e-6, nn.format_report(rep)


def test_closed_loop_training_feeds_back_the_gated_prediction():
    """mix > 0 (feedback_grad="paper"): the loss reads the gated prediction as the next input;
    as β -> 0 it is the open-loop objective and gradient."""
    m = experts()
    x = data()
    b = nn.next_step_batch(x)
    l0, g0 = m.loss_and_grad(b)
    l1, g1 = m.loss_and_grad(b, mix=1e-12, feedback_grad="paper")
    assert abs(l0 - l1) < 1e-12 and all(np.allclose(g0[k], g1[k], atol=1e-12) for k in g0)
    beta = np.array([0.0, 1.0, 1.0])
    lb, _ = m.loss_and_grad(b, mix=beta, feedback_grad="paper")
    assert np.isclose(m.loss(b, mix=beta), lb) and not np.isclose(lb, l0)
    # the inputs it trained on: dims 1-2 are the gated prediction of the step before
    out = m.forward(x[:, :-1], gates=m.forward(x[:, :-1], targets=x[:, 1:])["gates"])
    assert out["y"].shape == (2, 9, 3)


def test_higher_gradient_equals_finite_differences():
    h = hierarchy()
    s = data(B=3, T=8, n=10)
    hb = h.higher_batch(s, [0, 1, 2])
    rep = nn.gradcheck(
        lambda p: h.higher.loss_and_grad(hb, mix=h.higher_mix()),
        h.higher.params,
        np.random.default_rng(0),
        n_entries=10,
    )
    assert nn.worst(rep) < 1e-6, nn.format_report(rep)
    # only the error code is a target (vision and task are inputs, not predicted)
    assert np.all(hb.weights[..., :3] == 1) and np.all(hb.weights[..., 3:] == 0)


def test_higher_batch_lead_shifts_the_target_ahead():
    h = hierarchy()
    s = data(B=3, T=8, n=10)
    now, ahead = h.higher_batch(s, [0, 1, 2]), h.higher_batch(s, [0, 1, 2], lead=2)
    code = now.targets[..., :3]
    # step t learns the (coded) windowed error of step t + 2; the last two repeat the last one
    np.testing.assert_array_equal(ahead.targets[:, :-2, :3], code[:, 2:])
    np.testing.assert_array_equal(ahead.targets[:, -2:, :3], code[:, -1:].repeat(2, axis=1))
    assert not np.allclose(ahead.targets, now.targets)
    # the fed-back input is the previous step's (led) target; vision and task are unchanged
    np.testing.assert_array_equal(ahead.inputs[:, 1:, :3], ahead.targets[:, :-1, :3])
    np.testing.assert_array_equal(ahead.inputs[..., 3:], now.inputs[..., 3:])
    too_far = h.higher_batch(s, [0, 1, 2], lead=50)  # beyond the end: the last step's error
    np.testing.assert_array_equal(too_far.targets[..., :3], code[:, -1:].repeat(8, axis=1))
    with pytest.raises(ValueError, match="lead"):
        h.higher_batch(s, [0, 1, 2], lead=-1)


# ----------------------------------------------------------------------------- one batched engine
def test_each_expert_is_a_ctrnn_and_ignores_the_others():
    m = experts(E=3, H=4)
    x = data()[:, :-1]
    out = m.forward(x, gates=np.full((2, 9, 3), 1 / 3))
    for i in range(3):
        c = nn.CTRNN(3, 4, 3, tau=m.tau_value, readout="sigmoid")
        for k in ("W", "W_in", "b", "W_out", "b_out"):
            c.params[k][...] = m.params[k][i]
        np.testing.assert_allclose(c.forward(x)["y"], out["y_experts"][:, :, i], atol=1e-12)
    m.params["W"][1] += 0.5  # another expert's weights change nothing for expert 0
    again = m.forward(x, gates=np.full((2, 9, 3), 1 / 3))
    np.testing.assert_array_equal(again["y_experts"][:, :, 0], out["y_experts"][:, :, 0])
    assert not np.allclose(again["y_experts"][:, :, 1], out["y_experts"][:, :, 1])


def test_gated_output_is_the_gate_weighted_sum():
    m = experts()
    x = data()
    out = m.forward(x[:, :-1], targets=x[:, 1:])
    np.testing.assert_allclose(
        out["y"], np.einsum("bte,bteo->bto", out["gates"], out["y_experts"]), atol=1e-12
    )
    np.testing.assert_allclose(out["gates"], gates_from_errors(out["windowed"], m.sigma2))
    np.testing.assert_allclose(
        out["windowed"][:, 5], out["errors"][:, 3:6].mean(axis=1), atol=1e-12
    )  # window 3


@pytest.mark.parametrize("kw", [{}, {"mix": 0.5}, {"mix": [1.0, 0.0, 0.3]}])
def test_step_equals_forward(kw):
    m = experts()
    x = data()[:, :-1]
    out = m.forward(x, **kw)
    state, ys = m.initial_state(B=2), []
    for t in range(x.shape[1]):
        y, state = m.step(x[:, t], state, **kw)
        ys.append(y)
    np.testing.assert_allclose(np.stack(ys, 1), out["y"], atol=1e-12)
    np.testing.assert_allclose(state.u, out["u"][:, -1], atol=1e-12)


def test_closed_loop_map_follows_gated_generation_and_its_jacobian():
    m = experts()
    g = np.eye(4)[2]
    out = m.forward(data()[:, :-1], gates=np.broadcast_to(g, (2, 9, 4)), mix=1.0)
    cl = m.closed_loop_map(g)
    np.testing.assert_allclose(cl.step(out["u"][:, 3]), out["u"][:, 4], atol=1e-12)
    u = out["u"][:, 5]
    J = cl.jacobian(u)
    eye = np.eye(cl.n) * 1e-6
    Jn = np.stack([(cl.step(u + eye[k]) - cl.step(u - eye[k])) / 2e-6 for k in range(cl.n)], -1)
    np.testing.assert_allclose(J, Jn, atol=1e-7)
    assert "expert2" in cl.groups


# ----------------------------------------------------------------------------- the contract
def test_the_lower_level_follows_the_model_contract(tmp_path):
    m = experts()
    assert isinstance(m, RecurrentModel) and satisfies_contract(m) == []
    again = GatedExperts.load(m.save(tmp_path / "experts"))
    x = data()[:, :-1]
    np.testing.assert_array_equal(again.forward(x)["y"], m.forward(x)["y"])
    with pytest.raises(ValueError, match="model_class"):
        nn.CTRNN.load(tmp_path / "experts.npz")
    text = repr(m)
    assert text.startswith("GatedExperts(") and "W (4, 5, 5)" in text and "tau:" in text
    state = m.initial_state(B=2)
    _, state = m.step(x[:, 0], state)
    assert m.get_units(state, "expert1").shape == (2, 5)
    m.set_units(state, "expert1", 0.0, what="u")
    assert np.all(state.a[:, 5:10] == 0)
    cut = m.lesioned([("expert0", "expert0")])
    assert np.all(cut.params["W"][0] == 0) and np.array_equal(cut.params["W"][1], m.params["W"][1])
    with pytest.raises(ValueError, match="no connections"):
        m.lesioned([("expert0", "expert1")])  # experts are not connected to each other
    assert m.add_sequences(1).tolist() == [1]
    with pytest.raises(ValueError, match="no learned initial state"):
        m.infer_initial_state(data(), iterations=2)


def test_bad_input_is_refused_with_a_clear_message():
    m = experts()
    b = nn.next_step_batch(data())
    with pytest.raises(ValueError, match="exact gradient only open loop"):
        m.loss_and_grad(b, mix=0.3)
    with pytest.raises(ValueError, match="feedback_grad"):
        m.loss_and_grad(b, mix=0.3, feedback_grad="truncated")
    with pytest.raises(ValueError, match=r"shape \(B, T, 3\)"):
        m.loss_and_grad(nn.next_step_batch(data(n=4)))
    with pytest.raises(ValueError, match="sum to 1"):
        m.forward(data()[:, :-1], gates=np.ones((2, 9, 4)))
    with pytest.raises(ValueError, match="tau"):
        GatedExperts(3, 4, 3, tau=0.5)
    with pytest.raises(ValueError, match="sigma2"):
        GatedExperts(3, 4, 3, sigma2=0.0)
    with pytest.raises(ValueError, match="weighs steps"):
        x = data()
        m.loss_and_grad(nn.Batch(x[:, :-1], x[:, 1:], weights=np.ones((2, 9, 3))))
    with pytest.raises(ValueError, match="targets"):
        m.forward(data()[:, :-1], mix=0.5, targets=data()[:, 1:])


# ----------------------------------------------------------------------------- gates
def test_gates_sharpen_as_sigma2_falls():
    err = np.random.default_rng(0).uniform(0, 0.01, (50, 8))
    ents = [gate_entropy(gates_from_errors(err, s2)) for s2 in (1e-4, 1e-3, 1e-2)]
    assert ents[0] < ents[1] < ents[2] <= 1.0
    g = gates_from_errors(err, 1e-3)
    np.testing.assert_allclose(g.sum(-1), 1.0)
    assert np.all(g.argmax(-1) == err.argmin(-1))


def test_windowed_errors_and_the_error_code():
    e = np.arange(12, dtype=float).reshape(6, 1, 2)
    w = windowed_errors(e, 2)
    np.testing.assert_allclose(w[0], e[0])
    np.testing.assert_allclose(w[3], (e[2] + e[3]) / 2)
    x = np.array([0.0, 1e-4, 0.01, 0.5])
    np.testing.assert_allclose(decode_errors(encode_errors(x)), x, atol=1e-12)
    assert np.all(np.diff(encode_errors(x)) < 0)


def test_competition_segments_two_primitives():
    """Two experts, a sequence that alternates between two movements: each gets one."""
    t = np.arange(160)
    seg = (t // 40) % 2  # 0: a slow sine, 1: a fast one
    x = 0.5 + 0.3 * np.where(
        seg[:, None] == 0,
        np.sin(2 * np.pi * t[:, None] / 40 + [0, 1]),
        np.sin(2 * np.pi * t[:, None] / 10 + [0, 2]),
    )
    m = GatedExperts(2, 8, 2, n_experts=2, window=5, sigma2=1e-3, rng=np.random.default_rng(1))
    b = nn.next_step_batch(x[None])
    hist = nn.fit(m, b, nn.Adam(0.02), 400)
    assert hist[-1] < 0.2 * hist[0]
    g = m.forward(x[None, :-1], targets=x[None, 1:])["gates"][0].argmax(-1)
    lab = seg[1:]
    agree = max(np.mean(g == lab), np.mean(g != lab))
    assert agree > 0.8


# ----------------------------------------------------------------------------- the hierarchy
def test_hierarchy_steps_with_top_down_gates_and_round_trips(tmp_path):
    h = hierarchy()
    x = data(B=2, T=6, n=10)
    state = h.initial_state(index=[0, 2])
    for t in range(4):
        y, state = h.step(x[:, t], state, mix=np.r_[1.0, 1.0, np.zeros(8)])
    assert y.shape == (2, 10) and state.gates.shape == (2, 3)
    # the gates are the softmax of the decoded higher-level code
    np.testing.assert_allclose(state.gates, gates_from_errors(decode_errors(state.code), 0.01))
    again = ExpertHierarchy.load(h.save(tmp_path / "h"))
    assert set(again.params) == set(h.params)
    s2 = again.initial_state(index=[0, 2])
    y2 = None
    for t in range(4):
        y2, s2 = again.step(x[:, t], s2, mix=np.r_[1.0, 1.0, np.zeros(8)])
    np.testing.assert_array_equal(y2, y)
    assert "lower:" in repr(h) and "higher:" in repr(h)
    assert h.get_units(state, "higher").shape == (2, 6)


def test_hierarchy_closed_loop_map_and_errors():
    h = hierarchy()
    x0 = data(B=2, T=2, n=10)[:, 0]
    state, us = h.initial_state(index=[1, 1]), []
    for t in range(4):
        _, state = h.step(x0 if t == 0 else None, state, mix=1.0)
        us.append(np.concatenate([state.u_low, state.u_high], 1))
    cl = h.closed_loop_map(1)
    np.testing.assert_allclose(cl.step(us[1]), us[2], atol=1e-12)
    # the analytic Jacobian of both levels against central differences, at a visited state
    # and at a random one (gates far from uniform)
    for u in (us[3], np.random.default_rng(2).standard_normal((2, cl.n))):
        J = cl.jacobian(u)
        eye = np.eye(cl.n) * 1e-6
        Jn = np.stack([(cl.step(u + eye[k]) - cl.step(u - eye[k])) / 2e-6 for k in range(cl.n)], -1)
        np.testing.assert_allclose(J, Jn, atol=1e-7)
        assert np.abs(J[:, : h.E * h.lower.H, h.E * h.lower.H :]).max() > 1e-4  # top-down block
    with pytest.raises(ValueError, match="task index"):
        h.initial_state(index=[3])
    with pytest.raises(ValueError, match="give the task"):
        h.initial_state(B=2)
    with pytest.raises(ValueError, match="x is needed"):
        h.step(None, h.initial_state(index=[0]))
    with pytest.raises(TypeError, match="GatedExperts"):
        ExpertHierarchy(nn.CTRNN(10, 4, 10))
